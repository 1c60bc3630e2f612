// Browser test of `hexabot view`, run by crates/hexabot-cli/tests/view_browser.rs.
//
// Starts `hexabot view --port 0 --replay DIR`, loads the page in headless Debian chromium
// (playwright-core, no browser download), moves joint sliders and checks the readout
// against `hexabot fk --json` for the same angles, drives the knee onto its singular locus,
// plays the replay to its end at 1× (measuring frames per second with the page's
// requestAnimationFrame counter) and checks the last sample's foot, saves screenshots and
// checks they are not blank, then opens the `--export`ed HTML file from disk and plays it.
//
// Environment: HEXABOT_BIN, REPLAY_DIR, OUT_DIR, EXPORT_FILE, EXPECTED_END_FOOT (JSON
// [x, y, z] in mm, from the Rust test's hand-written closed form), CHROMIUM (optional).
// Prints one line `BROWSER_RESULT {json}`; exits 1 with a message on any failure.
import { execFileSync } from 'node:child_process';
import { writeFileSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import {
  env, fail, checkClose, startServer, launch, newPage, loadApp, pngStats, viewStats, playExport,
  chromiumCpuMs, playToEnd, runTest, MIN_VARIANCE,
} from './driver.mjs';

// The page shows numbers the server computed; JSON carries f64 exactly, so the readout
// must equal `hexabot fk --json` to rounding of the last digit: 1e-9 mm.
const FK_TOL_MM = 1e-9;
// The replay's last foot from FK of the CSV's joint values vs the test's closed form:
// both double precision on lengths of ~300 mm; 1e-6 mm leaves room for the CSV's
// shortest round-trip printing and the replay's 1e-9 mm rounding.
const END_FOOT_TOL_MM = 1e-6;

const bin = env('HEXABOT_BIN');
const replayDir = env('REPLAY_DIR');
const outDir = env('OUT_DIR');
const exportFile = env('EXPORT_FILE');
const expectedEnd = JSON.parse(env('EXPECTED_END_FOOT'));
// Clearly red pixels (the leg on a singular locus): r > 150, g < 90, b < 90.
const RED = [[1, 0, 0, 150], [0, -1, 0, -90], [0, 0, -1, -90]];

function fkCli(q) {
  const out = execFileSync(bin, ['fk', '--json', '--q', q.map(String).join(',')], { encoding: 'utf8' });
  return JSON.parse(out).foot;
}

await runTest('BROWSER_RESULT', outDir, async (result, own) => {
  const server = (own.server = await startServer(bin, ['view', '--port', '0', '--replay', replayDir]));
  result.url = server.url;
  const { browser, context } = await launch();
  own.browser = browser;
  const problems = [];
  const page = await newPage(context, problems, 'served');

  // Load, timed from navigation to the app's ready flag (model, replay, first frame).
  const load = await loadApp(page, server.url);
  result.load_ms_wall = load.wallMs;
  result.load_ms_page = load.pageMs;
  result.samples = load.n;

  // Move joint sliders like a user (keyboard on q2), and set q3 directly, then compare the
  // readout with `hexabot fk --json` for exactly the values the sliders hold.
  async function settle() {
    await page.waitForFunction(() => {
      const q = [1, 2, 3].map((k) => Number(document.getElementById('q' + k).value));
      const shown = document.getElementById('foot_x').dataset.q;
      return shown && JSON.stringify(JSON.parse(shown)) === JSON.stringify(q);
    }, null, { timeout: 15000 });
    return page.evaluate(() => ({
      q: [1, 2, 3].map((k) => Number(document.getElementById('q' + k).value)),
      foot: JSON.parse(document.getElementById('foot_x').dataset.foot),
      text: ['foot_x', 'foot_y', 'foot_z'].map((id) => document.getElementById(id).textContent),
      loci: document.getElementById('loci').textContent,
      nearness: window.hexabot.lastFk.nearness,
    }));
  }
  await page.focus('#q2');
  for (let i = 0; i < 40; i++) await page.keyboard.press('ArrowRight');
  await page.evaluate(() => {
    const el = document.getElementById('q3');
    el.value = '-1.234';
    el.dispatchEvent(new Event('input', { bubbles: true }));
  });
  const live = await settle();
  const cli = fkCli(live.q);
  checkClose('slider readout vs hexabot fk --json', live.foot, cli, FK_TOL_MM);
  for (let i = 0; i < 3; i++) {
    const want = cli[i].toFixed(3) + ' mm';
    if (live.text[i] !== want) fail(`readout text ${live.text[i]} != ${want}`);
  }
  result.slider_q = live.q;
  result.slider_foot = live.foot;

  // The knee stretched (q3 = 0) is singular: the readout names the locus, the leg turns red.
  await page.evaluate(() => {
    const el = document.getElementById('q3');
    el.value = '0';
    el.dispatchEvent(new Event('input', { bubbles: true }));
  });
  const sing = await settle();
  if (!sing.loci.includes('knee_straight_or_folded')) fail('q3 = 0 readout loci: ' + sing.loci);
  if (sing.nearness !== 1) fail('q3 = 0 nearness ' + sing.nearness + ', expected 1');
  await page.waitForTimeout(100);
  const red = await viewStats(page, join(outDir, 'view-singular.png'), { redPixels: RED });
  if (red.redPixels < 200) fail('leg not coloured red on the singular locus: ' + red.redPixels + ' red pixels');
  result.singular_red_pixels = red.redPixels;

  // Replay to the end at 1×, counting animation frames and the browser's CPU time.
  const rp = await playToEnd(page, server.child.pid, result);
  const endFoot = await page.evaluate(() => JSON.parse(document.getElementById('foot_x').dataset.foot));
  checkClose('last replay foot vs closed form', endFoot, expectedEnd, END_FOOT_TOL_MM);
  await page.click('#show_frames');
  await page.waitForTimeout(100);
  const shot = await page.screenshot({ path: join(outDir, 'view.png') });
  const v = await pngStats(page, shot);
  const c = await viewStats(page, join(outDir, 'view-3d.png'));
  result.screenshot = join(outDir, 'view.png');
  result.screenshot_variance = v.variance;
  result.canvas_variance = c.variance;
  if (!(v.variance > MIN_VARIANCE)) fail('screenshot looks blank: luminance variance ' + v.variance);
  if (!(c.variance > MIN_VARIANCE)) fail('3D canvas looks blank: luminance variance ' + c.variance);

  // A peer in the same run, for a noisy shared machine: a minimal three.js page (one lit
  // box turning, redrawn every frame) on a canvas the size of the view, for as long as
  // the replay took.
  const size = await page.evaluate(() => {
    const c = document.querySelector('#view canvas');
    return { w: c.width, h: c.height };
  });
  const three = readFileSync(new URL('../../assets/three/three.module.min.js', import.meta.url), 'utf8');
  const baselineFile = join(outDir, 'baseline.html');
  writeFileSync(baselineFile, `<!doctype html><body style="margin:0">
<script id="t" type="text/plain">${three}</script><script type="module">
const THREE = await import(URL.createObjectURL(new Blob([document.getElementById('t').textContent], { type: 'text/javascript' })));
const r = new THREE.WebGLRenderer({ antialias: false }); r.setSize(${size.w}, ${size.h}); document.body.appendChild(r.domElement);
const s = new THREE.Scene(); s.background = new THREE.Color(0xeef1f5);
const cam = new THREE.PerspectiveCamera(45, ${size.w} / ${size.h}, 1, 1000); cam.position.set(0, 0, 5);
const m = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshLambertMaterial({ color: 0x4a7bb7 })); s.add(m);
s.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2));
window.frames_ = 0;
function f(t) { m.rotation.y = t / 1000; r.render(s, cam); window.frames_++; requestAnimationFrame(f); }
requestAnimationFrame(f);
</script>`);
  const bp = await context.newPage();
  await bp.goto(pathToFileURL(baselineFile).href);
  await bp.waitForFunction(() => window.frames_ > 5, null, { timeout: 30000 });
  const bn0 = await bp.evaluate(() => window.frames_), bc0 = chromiumCpuMs(server.child.pid), bt0 = Date.now();
  await bp.waitForTimeout(Math.max(1000, rp.wallMs));
  const bn1 = await bp.evaluate(() => window.frames_), bc1 = chromiumCpuMs(server.child.pid), bt1 = Date.now();
  await bp.close();
  result.baseline_fps = (1000 * (bn1 - bn0)) / (bt1 - bt0);
  result.baseline_cpu_ms_per_frame = (bc1 - bc0) / Math.max(1, bn1 - bn0);

  // The exported file, opened from disk (no server), plays to its end too.
  const { page: ex, wallMs: exportMs } = await playExport(context, exportFile, problems);
  result.export_load_ms_wall = exportMs;
  const exFoot = await ex.evaluate(() => JSON.parse(document.getElementById('foot_x').dataset.foot));
  checkClose('export: last replay foot vs closed form', exFoot, expectedEnd, END_FOOT_TOL_MM);
  const exShot = await ex.screenshot({ path: join(outDir, 'export.png') });
  const ev = await pngStats(ex, exShot);
  result.export_screenshot_variance = ev.variance;
  if (!(ev.variance > MIN_VARIANCE)) fail('export screenshot looks blank: variance ' + ev.variance);

  if (problems.length) fail(problems.join('\n'));
});
