//! The page and its assets, embedded in the binary, and the self-contained export.
//!
//! `assets/view/index.html` (a leg; `robot.html` with `robot.js` for `--robot`) links the
//! shared `view.css` and loads `boot.js` (a module that imports the vendored three.js and `common.js`, the ES module
//! both pages share, and starts `app.js` against the server's API). The export inlines the
//! same `app.js`, three.js and `common.js` (as `text/plain` blocks the page imports through
//! Blob URLs), the style sheet and the replay's JSON (with `<` escaped, so no data can close a script
//! element), under a Content-Security-Policy that lets only its own two scripts run (`csp.rs`).

use super::api;
use super::csp;
use super::replay::Replay;
use super::robot::RobotReplay;
use crate::failure::Failure;
use crate::leg_file::LoadedLeg;
use crate::robot_file::LoadedRobot;
use anyhow::Result;
use std::path::Path;

/// The page served at `/`.
pub const INDEX_HTML: &str = include_str!("../../../assets/view/index.html");
/// The robot's page served at `/` with `--robot`.
pub const ROBOT_HTML: &str = include_str!("../../../assets/view/robot.html");
/// The robot page's code: body, six legs, sliders, body pose, feet, margin, replay.
pub const ROBOT_JS: &str = include_str!("../../../assets/view/robot.js");
/// The module that loads three.js and starts the app against the server.
pub const BOOT_JS: &str = include_str!("../../../assets/view/boot.js");
/// The page's code: scene, sliders, readout, replay, plot (draws only; computes nothing).
pub const APP_JS: &str = include_str!("../../../assets/view/app.js");
/// The style both pages share (each adds its own).
pub const VIEW_CSS: &str = include_str!("../../../assets/view/view.css");
/// What both pages share (an ES module): scene, orbit camera, grid, sliders, transport,
/// plot, formatting.
pub const COMMON_JS: &str = include_str!("../../../assets/view/common.js");
/// three.js, vendored from the npm package (`assets/three/README.md`).
pub const THREE_JS: &str = include_str!("../../../assets/three/three.module.min.js");

/// Markers around the script block of `index.html` that the export replaces.
const SCRIPTS_BEGIN: &str = "<!-- hexabot:scripts -->";
const SCRIPTS_END: &str = "<!-- /hexabot:scripts -->";
/// Markers around the style sheet link that the export replaces by the sheet.
const STYLE_BEGIN: &str = "<!-- hexabot:style -->";
const STYLE_END: &str = "<!-- /hexabot:style -->";
/// The head's first element; the export's Content-Security-Policy follows it.
const CHARSET: &str = "<meta charset=\"utf-8\">";

/// `page` with the part between `begin` and `end` (markers included) replaced by `with`.
fn replace_marked(page: &str, begin: &str, end: &str, with: &str) -> Result<String> {
    let (Some(b), Some(e)) = (page.find(begin), page.find(end)) else {
        anyhow::bail!("the page lacks the {begin} … {end} markers");
    };
    Ok(format!("{}{with}{}", &page[..b], &page[e + end.len()..]))
}

/// JSON safe inside a `<script>` element: every `<` escaped (still valid JSON).
fn script_safe_json(v: &serde_json::Value) -> String {
    v.to_string().replace('<', "\\u003c")
}

/// One self-contained HTML file replaying `replay` on `leg`: three.js, the app and the
/// data (FK of every sample precomputed by the library) inlined; no network needed.
pub fn export_html(leg: &LoadedLeg, replay: &Replay) -> Result<String> {
    let model = api::model_json(leg, &replay.q[0], true);
    let data = api::replay_json(leg, replay)?;
    self_contained(INDEX_HTML, APP_JS, &serde_json::json!({"model": model, "replay": data}))
}

/// One self-contained HTML file replaying a walk of `robot` (FK of every sample
/// precomputed by the library), like [`export_html`].
pub fn export_robot_html(robot: &LoadedRobot, replay: &RobotReplay) -> Result<String> {
    let model = super::robot::model_json(robot, true);
    let data = super::robot::replay_json(robot, replay)?;
    self_contained(
        ROBOT_HTML,
        ROBOT_JS,
        &serde_json::json!({"model": model, "replay": data}),
    )
}

/// `page` with its style sheet and script block replaced by the sheet, three.js,
/// `common.js`, `app` and `embed`, all inlined.
fn self_contained(page: &str, app: &str, embed: &serde_json::Value) -> Result<String> {
    for (what, text) in [
        ("three.js", THREE_JS),
        ("common.js", COMMON_JS),
        ("the page's script", app),
    ] {
        if text.to_ascii_lowercase().contains("</script") {
            anyhow::bail!("{what} contains '</script' and cannot be inlined");
        }
    }
    let boot = "\n\
         const text = (id) => document.getElementById(id).textContent;\n\
         const load = (id) => import(URL.createObjectURL(new Blob([text(id)], { type: 'text/javascript' })));\n\
         const THREE = await load('hexabot-three');\n\
         const view = await load('hexabot-common');\n\
         window.hexabotStart(THREE, view, JSON.parse(text('hexabot-data')));\n";
    let scripts = format!(
        "<script id=\"hexabot-three\" type=\"text/plain\">{THREE_JS}</script>\n\
         <script id=\"hexabot-common\" type=\"text/plain\">{COMMON_JS}</script>\n\
         <script id=\"hexabot-data\" type=\"application/json\">{}</script>\n\
         <script>{app}</script>\n\
         <script type=\"module\">{boot}</script>",
        script_safe_json(embed)
    );
    if VIEW_CSS.to_ascii_lowercase().contains("</style") {
        anyhow::bail!("view.css contains '</style' and cannot be inlined");
    }
    // The policy, first in the head: only the two scripts above may run.
    let Some(charset) = page.find(CHARSET) else {
        anyhow::bail!("the page lacks its {CHARSET}");
    };
    let at = charset + CHARSET.len();
    let page = format!(
        "{}\n{}{}",
        &page[..at],
        csp::meta_for_scripts(&[app, boot]),
        &page[at..]
    );
    let page = replace_marked(&page, STYLE_BEGIN, STYLE_END, &format!("<style>\n{VIEW_CSS}</style>"))?;
    replace_marked(&page, SCRIPTS_BEGIN, SCRIPTS_END, &scripts)
}

/// Write the export atomically (`output::write_atomic`: temporary sibling, then rename),
/// refusing a missing directory as bad input.
pub fn write_atomically(path: &Path, text: &str) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if !dir.is_dir() {
        crate::bad_input!(
            "--export {}: directory {} does not exist",
            path.display(),
            dir.display()
        );
    }
    if path.is_dir() {
        crate::bad_input!(
            "--export {}: is a directory; give a file name such as replay.html",
            path.display()
        );
    }
    crate::output::write_atomic(path, text.as_bytes())
        .map_err(|e| Failure::bad_input(format!("--export {}: {e:#}", path.display())).into())
}
