//! The view's HTTP server: a fixed table of GET routes over data prepared at startup.
//!
//! Routes: `/` (the page), `/assets/boot.js`, `/assets/app.js`, `/assets/common.js`,
//! `/assets/robot.js`, `/assets/view.css`, `/assets/three.module.min.js`, `/api/model`,
//! `/api/replay`, and for a leg
//! `/api/fk?q=Q1,Q2,…`, for the robot (`--robot`) `/api/robot/fk?q=…[&translate=…&rpy=…]`
//! and `/api/robot/pose?translate=X,Y,Z&rpy=R,P,Y` (the other subject's routes answer 404);
//! with `--live` also `GET /api/live`, `GET /api/live/stream`, `POST /api/live/command?…`
//! and `POST /api/live/stop` (`live.rs`; the POST routes need the `X-Hexabot: live`
//! header, 403 without it).
//! Everything else is refused: 404 for an unknown path (including any `..` form, since
//! paths are matched exactly and never touch the file system), 405 for a method other than
//! GET, 414 for a request target longer than [`MAX_TARGET`], 400 with a JSON error for
//! bad parameters. When listening on loopback, a request whose `Host` header names another
//! host is refused with 403, so a web page elsewhere cannot reach the server through DNS
//! rebinding. The transport (`http.rs`) bounds what any client can cost the others.

use super::api;
use super::http::{self, Reply, JSON};
use super::live::{self, Live};
use super::page;
use super::replay::Replay;
use super::robot::{self as robot_api, RobotReplay};
use crate::failure::Failure;
use crate::joints;
use crate::leg_file::LoadedLeg;
use crate::robot_file::LoadedRobot;
use anyhow::Result;
use std::borrow::Cow;
use std::io::Write;
use std::net::IpAddr;
use std::sync::Arc;

/// Longest request target (path and query) accepted, bytes. `/api/fk` with a few joints
/// needs under 200; 2 KiB leaves room for long legs while refusing floods (414).
pub const MAX_TARGET: usize = 2048;

impl Reply {
    fn bytes(content_type: &'static str, body: &'static [u8]) -> Self {
        Reply {
            status: 200,
            content_type,
            body: Cow::Borrowed(body),
            stream: None,
            allow: None,
        }
    }
    fn json(status: u16, body: String) -> Self {
        Reply {
            status,
            content_type: JSON,
            body: Cow::Owned(body.into_bytes()),
            stream: None,
            allow: None,
        }
    }
    fn error(status: u16, kind: &'static str, message: impl Into<String>) -> Self {
        http::error_reply(status, kind, &message.into())
    }
}

/// What is shown: one leg, or the whole robot.
pub enum Subject {
    /// A leg (`--leg`, the default).
    Leg(LoadedLeg),
    /// The six-legged robot (`--robot`; boxed: six leg models).
    Robot(Box<LoadedRobot>),
}

/// What the server serves, prepared once at startup.
pub struct App {
    subject: Subject,
    model_json: String,
    replay_json: Option<String>,
    live: Option<Arc<Live>>,
}

impl App {
    /// Prepare the model and the replay's JSON (FK of every sample, by the library).
    pub fn new(leg: LoadedLeg, replay: Option<Replay>) -> Result<Self> {
        let q0 = match &replay {
            Some(r) => r.q[0].clone(),
            None => api::default_q(&leg),
        };
        let model_json = api::model_json(&leg, &q0, replay.is_some()).to_string();
        let replay_json = match &replay {
            Some(r) => Some(api::replay_json(&leg, r)?.to_string()),
            None => None,
        };
        Ok(App {
            subject: Subject::Leg(leg),
            model_json,
            replay_json,
            live: None,
        })
    }

    /// Prepare the robot's model and its walk replay's JSON (FK of every sample).
    pub fn new_robot(robot: LoadedRobot, replay: Option<RobotReplay>) -> Result<Self> {
        let model_json = robot_api::model_json(&robot, replay.is_some()).to_string();
        let replay_json = match &replay {
            Some(r) => Some(robot_api::replay_json(&robot, r)?.to_string()),
            None => None,
        };
        Ok(App {
            subject: Subject::Robot(Box::new(robot)),
            model_json,
            replay_json,
            live: None,
        })
    }

    /// The robot driven live: its model, and the live engine started on its own thread.
    pub fn new_live(robot: LoadedRobot) -> Result<Self> {
        let mut model = robot_api::model_json(&robot, false);
        model["live"] = serde_json::Value::Bool(true);
        let live = Live::start(Arc::new(robot.clone()))?;
        Ok(App {
            subject: Subject::Robot(Box::new(robot)),
            model_json: model.to_string(),
            replay_json: None,
            live: Some(live),
        })
    }

    /// Answer one request, the live routes included (they need the request's headers).
    pub fn route_request(&self, request: &http::Request) -> Reply {
        let target = request.target.as_str();
        let path = target.split_once('?').map_or(target, |(p, _)| p);
        if !path.starts_with("/api/live") || target.len() > MAX_TARGET {
            return self.route(&request.method, target);
        }
        let Some(live) = &self.live else {
            return Reply::error(
                404,
                "no_live",
                format!("{path}: this view is not live; start with --robot --live"),
            );
        };
        let query = target.split_once('?').map(|(_, q)| q);
        let method = request.method.as_str();
        let expect = match path {
            "/api/live" | "/api/live/stream" => "GET",
            "/api/live/command" | "/api/live/stop" => "POST",
            _ => return Reply::error(404, "not_found", format!("no route {path}")),
        };
        if method != expect {
            return Reply {
                allow: Some(expect),
                ..Reply::error(
                    405,
                    "method_not_allowed",
                    format!("{method} {path}: only {expect} is served"),
                )
            };
        }
        if expect == "POST" && request.x_hexabot.as_deref() != Some("live") {
            return Reply::error(
                403,
                "forbidden",
                format!("{path} changes the robot's command: it needs the header 'X-Hexabot: live'"),
            );
        }
        if path != "/api/live/command" && query.is_some_and(|q| !q.is_empty()) {
            return Reply::error(400, "bad_request", format!("{path} takes no query parameters"));
        }
        match path {
            "/api/live" => Reply::json(200, live.info_json().to_string()),
            "/api/live/stream" => match live.subscribe() {
                Some(subscription) => Reply {
                    status: 200,
                    content_type: "text/event-stream; charset=utf-8",
                    body: Cow::Borrowed(b""),
                    stream: Some(subscription),
                    allow: None,
                },
                None => Reply::error(
                    503,
                    "busy",
                    format!(
                        "{} live streams are open, the limit; close one and retry",
                        super::feed::MAX_STREAMS
                    ),
                ),
            },
            "/api/live/stop" => Reply::json(200, live.stop().to_string()),
            _ => {
                let usage = "/api/live/command takes forward_mm_s, lateral_mm_s, yaw_deg_s, height_mm, roll_deg, pitch_deg (numbers) and gait (tripod, ripple, wave, tetrapod)";
                match parse_query(query.unwrap_or(""), &live::PARAMETERS, usage) {
                    Ok(params) => answer(live.command(&params)),
                    Err(r) => r,
                }
            }
        }
    }

    /// `leg 'NAME'` or `robot 'NAME'`, for the banner.
    pub fn describe(&self) -> String {
        match &self.subject {
            Subject::Leg(l) => format!("leg '{}'", l.model.name()),
            Subject::Robot(r) => format!("robot '{}'", r.model.name()),
        }
    }

    /// Answer one request. `target` is the raw request target (path and query).
    pub fn route(&self, method: &str, target: &str) -> Reply {
        if target.len() > MAX_TARGET {
            return Reply::error(
                414,
                "uri_too_long",
                format!("request target of {} bytes; at most {MAX_TARGET}", target.len()),
            );
        }
        let (path, query) = match target.split_once('?') {
            Some((p, q)) => (p, Some(q)),
            None => (target, None),
        };
        let known = matches!(
            path,
            "/" | "/index.html"
                | "/assets/boot.js"
                | "/assets/app.js"
                | "/assets/common.js"
                | "/assets/view.css"
                | "/assets/robot.js"
                | "/assets/three.module.min.js"
                | "/api/model"
                | "/api/fk"
                | "/api/robot/fk"
                | "/api/robot/pose"
                | "/api/replay"
                | "/favicon.ico"
        );
        if !known {
            return Reply::error(404, "not_found", format!("no route {path}"));
        }
        if method != "GET" {
            return Reply {
                allow: Some("GET"),
                ..Reply::error(
                    405,
                    "method_not_allowed",
                    format!("{method} {path}: only GET is served"),
                )
            };
        }
        let takes_query = matches!(path, "/api/fk" | "/api/robot/fk" | "/api/robot/pose");
        if !takes_query && query.is_some_and(|q| !q.is_empty()) {
            return Reply::error(400, "bad_request", format!("{path} takes no query parameters"));
        }
        match path {
            "/" | "/index.html" => match self.subject {
                Subject::Leg(_) => Reply::bytes("text/html; charset=utf-8", page::INDEX_HTML.as_bytes()),
                Subject::Robot(_) => Reply::bytes("text/html; charset=utf-8", page::ROBOT_HTML.as_bytes()),
            },
            "/assets/boot.js" => Reply::bytes("text/javascript; charset=utf-8", page::BOOT_JS.as_bytes()),
            "/assets/app.js" => Reply::bytes("text/javascript; charset=utf-8", page::APP_JS.as_bytes()),
            "/assets/common.js" => Reply::bytes("text/javascript; charset=utf-8", page::COMMON_JS.as_bytes()),
            "/assets/view.css" => Reply::bytes("text/css; charset=utf-8", page::VIEW_CSS.as_bytes()),
            "/assets/robot.js" => Reply::bytes("text/javascript; charset=utf-8", page::ROBOT_JS.as_bytes()),
            "/assets/three.module.min.js" => Reply::bytes("text/javascript; charset=utf-8", page::THREE_JS.as_bytes()),
            "/favicon.ico" => Reply {
                status: 204,
                content_type: "image/x-icon",
                body: Cow::Borrowed(b""),
                stream: None,
                allow: None,
            },
            "/api/model" => Reply::json(200, self.model_json.clone()),
            "/api/replay" => match &self.replay_json {
                Some(s) => Reply::json(200, s.clone()),
                None => Reply::error(404, "no_replay", "no replay loaded; start with --replay DIR"),
            },
            _ => {
                let query = query.unwrap_or("");
                match (&self.subject, path) {
                    (Subject::Leg(leg), "/api/fk") => Self::fk(leg, query),
                    (Subject::Robot(robot), "/api/robot/fk") => Self::robot_fk(robot, query),
                    (Subject::Robot(robot), "/api/robot/pose") => Self::robot_pose(robot, query),
                    (Subject::Leg(_), _) => Reply::error(
                        404,
                        "no_robot",
                        format!("{path}: this view shows a leg; start with --robot for the robot's routes"),
                    ),
                    (Subject::Robot(_), _) => Reply::error(
                        404,
                        "no_leg",
                        format!("{path}: this view shows the robot; use /api/robot/fk or /api/robot/pose"),
                    ),
                }
            }
        }
    }

    /// `/api/fk?q=Q1,Q2,…` (rad for revolute joints, the leg's length unit for prismatic).
    fn fk(leg: &LoadedLeg, query: &str) -> Reply {
        let params = match parse_query(query, &["q"], "/api/fk takes only q=Q1,Q2,… (rad)") {
            Ok(p) => p,
            Err(r) => return r,
        };
        let Some(q_text) = &params[0] else {
            return Reply::error(400, "bad_input", "missing q=Q1,Q2,… (rad)");
        };
        let parsed = joints::parse_list(q_text, "q")
            .and_then(|typed| joints::typed_to_si(leg, &typed, false, "q"))
            .and_then(|q| api::fk_json(leg, &q));
        answer(parsed)
    }

    /// `/api/robot/fk?q=Q1,…,Q18[&translate=X,Y,Z&rpy=R,P,Y][&settle=1]`: q in rad
    /// (`LegId` order, q1 q2 q3 per leg), the body at `translate` (length unit) and
    /// roll/pitch/yaw (rad) from standing (default: standing); with `settle=1` the body
    /// rests on the ground instead (`hexapod::settle`, keeping translate's x, y and the yaw).
    fn robot_fk(robot: &LoadedRobot, query: &str) -> Reply {
        let usage =
            "/api/robot/fk takes q=Q1,…,Q18 (rad) and optionally translate=X,Y,Z (length unit), rpy=R,P,Y (rad) and settle=0|1";
        let params = match parse_query(query, &["q", "translate", "rpy", "settle"], usage) {
            Ok(p) => p,
            Err(r) => return r,
        };
        let Some(q_text) = &params[0] else {
            return Reply::error(400, "bad_input", "missing q=Q1,…,Q18 (rad)");
        };
        let parsed = (|| {
            let q = joints::parse_list(q_text, "q")?;
            let translate = triple(params[1].as_deref(), "translate")?;
            let rpy = triple(params[2].as_deref(), "rpy")?;
            let settle = match params[3].as_deref() {
                None | Some("0") => false,
                Some("1") => true,
                Some(other) => crate::bad_input!("settle={other}: expected 0 or 1"),
            };
            let state = robot_api::check_q(robot, &q, robot_api::world_from_body(robot, translate, rpy))?;
            if settle {
                return robot_api::settled_json(robot, state, translate, rpy);
            }
            robot_api::state_json(robot, &state)
        })();
        answer(parsed)
    }

    /// `/api/robot/pose?translate=X,Y,Z&rpy=R,P,Y`: the library's body-pose IK with the
    /// feet planted; 422 with every failing leg's reason when some legs cannot.
    fn robot_pose(robot: &LoadedRobot, query: &str) -> Reply {
        let usage = "/api/robot/pose takes translate=X,Y,Z (length unit) and rpy=R,P,Y (rad)";
        let params = match parse_query(query, &["translate", "rpy"], usage) {
            Ok(p) => p,
            Err(r) => return r,
        };
        let parsed = (|| {
            let translate = triple(params[0].as_deref(), "translate")?;
            let rpy = triple(params[1].as_deref(), "rpy")?;
            robot_api::pose_json(robot, translate, rpy)
        })();
        match parsed {
            Err(e) if e.downcast_ref::<Failure>().is_some_and(|f| f.kind == "unreachable") => {
                let f = e.downcast::<Failure>().expect("checked");
                Reply::json(422, f.to_json().to_string())
            }
            other => answer(other),
        }
    }
}

/// Three comma-separated numbers (`None`: zeros).
fn triple(text: Option<&str>, name: &str) -> Result<[f64; 3]> {
    let Some(text) = text else {
        return Ok([0.0; 3]);
    };
    let v = joints::parse_numbers(text, name, "three comma-separated numbers")?;
    match v[..] {
        [a, b, c] => Ok([a, b, c]),
        _ => crate::bad_input!("{name}: expected 3 comma-separated values, got {}", v.len()),
    }
}

/// A computed answer: 200, or 400 with the failure's JSON (500 for anything else).
fn answer(r: Result<serde_json::Value>) -> Reply {
    match r {
        Ok(v) => Reply::json(200, v.to_string()),
        Err(e) => match e.downcast::<Failure>() {
            Ok(f) => Reply::json(400, f.to_json().to_string()),
            Err(other) => Reply::error(500, "error", format!("{other:#}")),
        },
    }
}

/// Split `a=1&b=2` into the values of `names` (percent-decoded, in that order); an
/// unknown, repeated or malformed parameter is a 400 naming it.
fn parse_query(query: &str, names: &[&str], usage: &str) -> std::result::Result<Vec<Option<String>>, Reply> {
    let mut out: Vec<Option<String>> = vec![None; names.len()];
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        let Some(i) = names.iter().position(|n| *n == k) else {
            return Err(Reply::error(
                400,
                "bad_input",
                format!("unknown parameter '{pair}'; {usage}"),
            ));
        };
        if out[i].is_some() {
            return Err(Reply::error(400, "bad_input", format!("{k} given twice")));
        }
        match percent_decode(v) {
            Some(v) => out[i] = Some(v),
            None => {
                return Err(Reply::error(
                    400,
                    "bad_input",
                    format!("{k}: malformed percent-encoding"),
                ))
            }
        }
    }
    Ok(out)
}

/// Decode `%XX` escapes (and `+` as a space); `None` for a malformed escape or non-UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'%' => {
                let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 3;
            }
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// Is `host` (a `Host` header: name or address, optional port) a loopback name?
fn is_loopback_host(host: &str) -> bool {
    let name = match host.strip_prefix('[') {
        Some(rest) => rest.split(']').next().unwrap_or(""),
        None => host.rsplit_once(':').map_or(host, |(n, _)| n),
    };
    name.eq_ignore_ascii_case("localhost") || name.parse::<IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// Listen on `bind:port` (port 0: any free port), print the address, answer forever
/// (returns only with an error: the process then exits non-zero with its message).
pub fn serve(app: App, bind: IpAddr, port: u16) -> Result<()> {
    let listener = std::net::TcpListener::bind((bind, port))
        .map_err(|e| Failure::bad_input(format!("--bind {bind} --port {port}: cannot listen: {e}")))?;
    let addr = listener.local_addr()?;
    let mut out = std::io::stdout();
    writeln!(
        out,
        "hexabot view: {} at http://{addr}/ (Ctrl-C to stop)",
        app.describe()
    )?;
    if !bind.is_loopback() {
        writeln!(out, "hexabot view: listening on {bind}, reachable from the network")?;
    }
    out.flush()?;
    let handler = move |request: &http::Request| match &request.host {
        Some(h) if bind.is_loopback() && !is_loopback_host(h) => Reply::error(
            403,
            "forbidden_host",
            format!("Host '{h}' is not this machine's loopback address; open http://{addr}/"),
        ),
        _ => app.route_request(request),
    };
    let e = http::serve(listener, Arc::new(handler), http::LIMITS);
    Err(anyhow::anyhow!("the server stopped: {e}"))
}

#[cfg(test)]
mod tests {
    use super::{is_loopback_host, percent_decode};

    #[test]
    fn loopback_hosts_are_recognised_and_others_are_not() {
        for h in ["127.0.0.1:7878", "localhost:7878", "LOCALHOST", "[::1]:80", "127.0.0.2"] {
            assert!(is_loopback_host(h), "{h}");
        }
        for h in [
            "evil.example:7878",
            "192.168.1.2:7878",
            "[2001:db8::1]:80",
            "localhost.evil.example",
            "",
        ] {
            assert!(!is_loopback_host(h), "{h}");
        }
    }

    #[test]
    fn percent_decoding_handles_commas_and_refuses_malformed_escapes() {
        assert_eq!(percent_decode("0.1%2C-0.2%2c0.3").as_deref(), Some("0.1,-0.2,0.3"));
        assert_eq!(percent_decode("%zz"), None);
        assert_eq!(percent_decode("%2"), None);
    }
}
