// Browser test of `hexabot view --robot`, run by crates/hexabot-cli/tests/view_browser.rs.
//
// Starts `hexabot view --robot --port 0 --replay WALK_DIR` (a `hexabot walk` output made
// by the Rust test), loads the page in headless Debian chromium (playwright-core), moves
// the body-pose sliders and checks the joint sliders against `hexabot robot pose --json`
// and the feet readout against the standing feet of `hexabot robot show --json` (the feet
// stay planted), that the replay paused and said so, the support checkbox follows what is
// drawn and the body carries its forward arrow; drives a pose out of reach and checks the page names the failing legs;
// scrubs to a sample with swinging legs and checks they are drawn in the swing colour;
// plays the walk to its end at 1× and checks the feet and margin readout against the
// walk's last CSV row; saves screenshots and checks they are not blank; then opens the
// `--export`ed file from disk and plays it to its end.
//
// Environment: HEXABOT_BIN, WALK_DIR, OUT_DIR, EXPORT_FILE, CHROMIUM (optional).
// Prints one line `ROBOT_BROWSER_RESULT {json}`; exits 1 with a message on any failure.
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import {
  env, fail, checkClose, startServer, launch, newPage, loadApp, scrub, pngStats, viewStats, playExport,
  playToEnd, runTest, MIN_VARIANCE,
} from './driver.mjs';

// The page shows numbers the server computed; JSON carries f64 exactly, so the joint
// sliders equal `hexabot robot pose --json` exactly, and the planted feet equal the
// standing feet to the IK round trip on ~300 mm: 1e-9 mm.
const POSE_FOOT_TOL_MM = 1e-9;
// The replay's feet are FK of the CSV's angles (printed with 9 decimals: 5e-10 rad moves
// a foot 1.5e-7 mm) vs the CSV's feet (6 decimals, 5e-7 mm): 2e-6 mm.
const CSV_FOOT_TOL_MM = 2e-6;
// The joint sliders move in steps of 0.001 rad, so they hold the angles to half a step.
const SLIDER_STEP = 0.001;
// Swing-orange pixels (r > 170, 80 < g < 170, b < 80) and stance-blue ones (b > 120,
// r < 110, 70 < g < 160, b − r > 50); bounds as pngStats takes them.
const COLOURS = {
  orange: [[1, 0, 0, 170], [0, 1, 0, 80], [0, -1, 0, -170], [0, 0, -1, -80]],
  blue: [[0, 0, 1, 120], [-1, 0, 0, -110], [0, 1, 0, 70], [0, -1, 0, -160], [-1, 0, 1, 50]],
  // The forward arrow's yellow (0xf1c40f lit): r > 180, g > 140, b < 90, r − b > 120.
  yellow: [[1, 0, 0, 180], [0, 1, 0, 140], [0, 0, -1, -90], [1, 0, -1, 120]],
};
// The arrow on the body spans a few hundred pixels of the 3D view; 30 is well above
// antialiasing of other colours into yellow.
const MIN_ARROW_PIXELS = 30;

const bin = env('HEXABOT_BIN');
const walkDir = env('WALK_DIR');
const outDir = env('OUT_DIR');
const exportFile = env('EXPORT_FILE');

// The walk's samples.csv: headers without units, rows as numbers.
function readCsv(path) {
  const lines = readFileSync(path, 'utf8').trim().split('\n');
  const headers = lines[0].split(',').map((h) => h.split(' [')[0].trim());
  const rows = lines.slice(1).map((l) => l.split(',').map(Number));
  return { col: (name) => { const c = headers.indexOf(name); if (c < 0) fail('no column ' + name); return c; }, rows };
}
const LEGS = ['lf', 'lm', 'lr', 'rf', 'rm', 'rr'];

await runTest('ROBOT_BROWSER_RESULT', outDir, async (result, own) => {
  const csv = readCsv(join(walkDir, 'samples.csv'));
  const server = (own.server = await startServer(bin, ['view', '--robot', '--port', '0', '--replay', walkDir]));
  const { browser, context } = await launch();
  own.browser = browser;
  const problems = [];
  // The out-of-reach pose answers 422 on purpose; chromium logs every non-2xx fetch.
  const page = await newPage(context, problems, 'served', /status of 422/);

  const load = await loadApp(page, server.url);
  result.load_ms_wall = load.wallMs;
  result.load_ms_page = load.pageMs;
  result.samples = load.n;
  if (load.n !== csv.rows.length) fail(`page has ${load.n} samples, the CSV ${csv.rows.length}`);
  const toggles = () => page.evaluate(() => ({
    supportChecked: document.getElementById('show_support').checked,
    supportDisabled: document.getElementById('show_support').disabled,
    note: document.getElementById('replaynote').textContent,
    tlabel: document.getElementById('tlabel').textContent,
  }));
  // A replay draws no support polygon: its checkbox says so (unticked, disabled).
  const atLoad = await toggles();
  if (atLoad.supportChecked || !atLoad.supportDisabled) fail('replay: the support checkbox is ' + JSON.stringify(atLoad));

  // Body pose: z up 10 mm (keyboard on the slider, like a user), pitch 0.1 rad; wait for
  // the page's answer to the last request.
  async function setPose(name, value) {
    await page.evaluate(([n, v]) => {
      const el = document.getElementById('pose_' + n);
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, [name, value]);
  }
  async function settlePose(count) {
    await page.waitForFunction((c) => window.hexabot.poseCount >= c && window.hexabot.idle(), count, { timeout: 15000 });
    return page.evaluate(() => ({
      count: window.hexabot.poseCount,
      pose: ['x', 'y', 'z', 'roll', 'pitch', 'yaw'].map((n) => Number(document.getElementById('pose_' + n).value)),
      q: JSON.parse(document.getElementById('feet').dataset.q),
      sliderQ: ['lf', 'lm', 'lr', 'rf', 'rm', 'rr'].flatMap((l) => [1, 2, 3].map((j) => Number(document.getElementById(l + '_q' + j).value))),
      feet: JSON.parse(document.getElementById('feet').dataset.feet),
      margin: JSON.parse(document.getElementById('margin').dataset.margin),
      errors: [...document.querySelectorAll('#pose_errors li')].map((li) => li.dataset.leg),
      errorText: document.getElementById('pose_errors').textContent,
    }));
  }
  const c0 = await page.evaluate(() => window.hexabot.poseCount);
  await page.focus('#pose_z');
  for (let i = 0; i < 10; i++) await page.keyboard.press('ArrowRight'); // step 0.2 mm each
  await setPose('pitch', 0.1);
  const live = await settlePose(c0 + 1);
  // Moving a body-pose slider paused the replay and the page says so; the support
  // polygon (drawn for this live pose) is ticked again.
  const paused = await toggles();
  if (!/Replay paused at t = /.test(paused.note) || !/paused/.test(paused.tlabel)) fail('slider during a replay: ' + JSON.stringify(paused));
  if (!paused.supportChecked || paused.supportDisabled) fail('live pose: the support checkbox is ' + JSON.stringify(paused));
  if (await page.evaluate(() => window.hexabot.replay.playing)) fail('the replay still plays after a slider moved');
  result.slider_note = paused.note;
  const [x, y, z, roll, pitch, yaw] = live.pose;
  const cli = JSON.parse(execFileSync(bin, ['robot', 'pose', '--json', '--translate', [x, y, z].join(','), '--rpy', [roll, pitch, yaw].join(',')], { encoding: 'utf8' }));
  checkClose('joint angles shown vs hexabot robot pose --json', live.q, LEGS.flatMap((l) => cli.q[l]), 0);
  checkClose('joint sliders vs hexabot robot pose --json', live.sliderQ, LEGS.flatMap((l) => cli.q[l]), SLIDER_STEP / 2 + 1e-12);
  const show = JSON.parse(execFileSync(bin, ['robot', 'show', '--json'], { encoding: 'utf8' }));
  checkClose('planted feet vs standing feet of hexabot robot show --json', live.feet.flat(), show.legs.flatMap((l) => l.standing_foot_in_world), POSE_FOOT_TOL_MM);
  if (!(live.margin > 0)) fail('margin with six feet down: ' + live.margin);
  result.pose = live.pose;
  result.pose_margin = live.margin;
  await page.waitForTimeout(100);
  const poseShot = await viewStats(page, join(outDir, 'robot-pose.png'), COLOURS);
  if (!(poseShot.yellow > MIN_ARROW_PIXELS)) fail('no forward arrow on the body: ' + poseShot.yellow + ' yellow pixels');
  result.forward_arrow_pixels = poseShot.yellow;
  if (!(poseShot.variance > MIN_VARIANCE)) fail('body-pose view looks blank: variance ' + poseShot.variance);

  // Out of reach: 100 mm to the left stretches the right middle leg past L2 + L3.
  await setPose('y', 100);
  const bad = await settlePose(live.count + 1);
  if (!bad.errors.includes('rm')) fail('out-of-reach pose: the page names ' + JSON.stringify(bad.errors) + ', expected rm among them; text: ' + bad.errorText);
  if (!/out of reach/.test(bad.errorText)) fail('out-of-reach pose: no reason shown: ' + bad.errorText);
  result.unreachable_legs = bad.errors;
  await page.screenshot({ path: join(outDir, 'robot-unreachable.png') });
  await page.click('#pose_reset');

  // Scrub to a sample where legs swing: they are drawn orange, the stance legs blue.
  const contactCols = LEGS.map((l) => csv.col(l + '_contact'));
  const k = csv.rows.findIndex((r, i) => i > csv.rows.length / 3 && contactCols.filter((c) => r[c] === 0).length === 3);
  if (k < 0) fail('no sample with three legs in swing in the walk');
  await scrub(page, k);
  await page.waitForTimeout(150);
  const back = await toggles();
  if (back.note !== '' || back.supportChecked || !back.supportDisabled) fail('back in the replay: ' + JSON.stringify(back));
  const mid = await viewStats(page, join(outDir, 'robot-swing.png'), COLOURS);
  if (mid.orange < 100 || mid.blue < 100) fail(`swing/stance colours at sample ${k}: ${mid.orange} orange, ${mid.blue} blue pixels`);
  result.swing_sample = k;
  result.swing_orange_pixels = mid.orange;
  result.stance_blue_pixels = mid.blue;

  // Play the walk from its start to its end at 1×.
  await scrub(page, 0);
  await playToEnd(page, server.child.pid, result);
  const rp = await page.evaluate(() => ({
    feet: JSON.parse(document.getElementById('feet').dataset.feet),
    margin: JSON.parse(document.getElementById('margin').dataset.margin),
    text: document.querySelector('#feet tbody tr td.v').textContent,
  }));
  const last = csv.rows[csv.rows.length - 1];
  const csvFeet = LEGS.flatMap((l) => ['x', 'y', 'z'].map((a) => last[csv.col(`${l}_foot_${a}`)]));
  checkClose('last replay feet vs the walk CSV', rp.feet.flat(), csvFeet, CSV_FOOT_TOL_MM);
  if (rp.margin !== last[csv.col('margin')]) fail(`last margin ${rp.margin} vs CSV ${last[csv.col('margin')]}`);
  if (rp.text !== csvFeet[0].toFixed(3)) fail(`readout text ${rp.text} vs CSV ${csvFeet[0].toFixed(3)}`);
  await page.click('#show_frames');
  await page.waitForTimeout(100);
  const shot = await pngStats(page, await page.screenshot({ path: join(outDir, 'robot-view.png') }));
  const c3d = await viewStats(page, join(outDir, 'robot-view-3d.png'));
  result.screenshot_variance = shot.variance;
  result.canvas_variance = c3d.variance;
  if (!(shot.variance > MIN_VARIANCE)) fail('screenshot looks blank: variance ' + shot.variance);
  if (!(c3d.variance > MIN_VARIANCE)) fail('3D canvas looks blank: variance ' + c3d.variance);

  // The exported file, from disk, plays to its end with the same last feet.
  const { page: ex, wallMs: exportMs } = await playExport(context, exportFile, problems);
  result.export_load_ms_wall = exportMs;
  const exFeet = await ex.evaluate(() => JSON.parse(document.getElementById('feet').dataset.feet));
  checkClose('export: last feet vs the walk CSV', exFeet.flat(), csvFeet, CSV_FOOT_TOL_MM);
  const ev = await pngStats(ex, await ex.screenshot({ path: join(outDir, 'robot-export.png') }));
  result.export_screenshot_variance = ev.variance;
  if (!(ev.variance > MIN_VARIANCE)) fail('export screenshot looks blank: variance ' + ev.variance);

  if (problems.length) fail(problems.join('\n'));
});
