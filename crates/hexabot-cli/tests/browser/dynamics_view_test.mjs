// Browser test of `hexabot view` on a multibody replay (a `simulate` output with a
// `[dynamics]` table), run by crates/hexabot-cli/tests/view_browser.rs.
//
// Starts `hexabot view --port 0 --replay DIR` on the Rust test's fixture (reference q,
// simulated q_dyn, torques, foot error; all from hand-written closed forms), scrubs to a
// sample and checks that the main leg's readout is the simulated foot, the ghost's is the
// reference foot, and the torques and foot error are shown with their units; checks the
// ghost is drawn (the view changes when it is hidden); plays to the end; checks that live
// sliders leave the multibody readout; then plays the `--export`ed file from disk.
//
// Environment: HEXABOT_BIN, REPLAY_DIR, OUT_DIR, EXPORT_FILE, EXPECTED (JSON: for `mid`
// and `end`, the sample `k`, `q_dyn` rad, `foot_dyn` and `foot_ref` mm, `tau` N·m,
// `foot_error` mm), CHROMIUM (optional). Prints one line `DYNAMICS_BROWSER_RESULT {json}`.
import { join } from 'node:path';
import {
  env, fail, checkClose, startServer, launch, newPage, loadApp, scrub, pngStats, viewStats, pngDiff, playExport,
  runTest, MIN_VARIANCE,
} from './driver.mjs';

// Feet are FK of the CSV's angles, rounded to 1e-9 mm (api.rs), vs the closed form in
// double precision on ~300 mm: 1e-6 mm as in view_test.mjs.
const FOOT_TOL_MM = 1e-6;
// The sliders move in steps of 0.001 rad, so they hold the angles to half a step.
const SLIDER_STEP = 0.001;
// Hiding a ~40 mm-away translucent leg changes hundreds of pixels of the 3D view; 8
// levels per channel is above the software renderer's noise between two identical frames.
const GHOST_MIN_PIXELS = 200;
const PIXEL_TOL = 8;

const bin = env('HEXABOT_BIN');
const replayDir = env('REPLAY_DIR');
const outDir = env('OUT_DIR');
const exportFile = env('EXPORT_FILE');
const expected = JSON.parse(env('EXPECTED'));

// What the page shows about the multibody run now.
async function shown(page) {
  return page.evaluate(() => {
    const el = (id) => document.getElementById(id);
    return {
      foot: JSON.parse(el('foot_x').dataset.foot),
      ref: el('ref_foot').dataset.foot ? JSON.parse(el('ref_foot').dataset.foot) : null,
      q: [1, 2, 3].map((k) => Number(el('q' + k).value)),
      tau: [1, 2, 3].map((k) => el('tau' + k).textContent),
      footError: el('foot_error').textContent,
      hudHidden: el('dynread').hidden || el('ghostbox').hidden,
      index: window.hexabot.replay.index,
    };
  });
}

// The page at sample `want.k` shows the simulated leg, the reference and the run's numbers.
function checkSample(what, s, want) {
  if (s.hudHidden) fail(what + ': the multibody readout is hidden');
  if (s.index !== want.k) fail(`${what}: at sample ${s.index}, expected ${want.k}`);
  checkClose(what + ': foot (the simulated leg) vs closed form of q_dyn', s.foot, want.foot_dyn, FOOT_TOL_MM);
  checkClose(what + ': reference foot (the ghost) vs closed form of q', s.ref, want.foot_ref, FOOT_TOL_MM);
  checkClose(what + ': sliders vs q_dyn', s.q, want.q_dyn, SLIDER_STEP / 2 + 1e-12);
  want.tau.forEach((v, j) => {
    const text = v.toFixed(4) + ' N·m';
    if (s.tau[j] !== text) fail(`${what}: τ${j + 1} shows '${s.tau[j]}', expected '${text}'`);
  });
  const err = want.foot_error.toFixed(3) + ' mm';
  if (s.footError !== err) fail(`${what}: foot error shows '${s.footError}', expected '${err}'`);
}

await runTest('DYNAMICS_BROWSER_RESULT', outDir, async (result, own) => {
  own.server = await startServer(bin, ['view', '--port', '0', '--replay', replayDir]);
  const { browser, context } = await launch();
  own.browser = browser;
  const problems = [];
  const page = await newPage(context, problems, 'served');
  const load = await loadApp(page, own.server.url);
  result.load_ms_wall = load.wallMs;
  result.samples = load.n;

  // Scrub to the middle: the readout follows the simulated leg, the ghost the reference.
  await scrub(page, expected.mid.k);
  await page.waitForTimeout(150);
  checkSample('mid', await shown(page), expected.mid);
  const withGhost = await page.locator('#view').screenshot({ path: join(outDir, 'dynamics-ghost.png') });
  const st = await pngStats(page, withGhost);
  if (!(st.variance > MIN_VARIANCE)) fail('3D view looks blank: variance ' + st.variance);
  await page.click('#show_ghost');
  await page.waitForTimeout(150);
  const noGhost = await page.locator('#view').screenshot({ path: join(outDir, 'dynamics-no-ghost.png') });
  const changed = await pngDiff(page, withGhost, noGhost, PIXEL_TOL);
  if (!(changed >= GHOST_MIN_PIXELS)) fail(`hiding the ghost changed ${changed} pixels, expected at least ${GHOST_MIN_PIXELS}`);
  result.ghost_pixels = changed;
  await page.click('#show_ghost');

  // Play from the start to the end.
  await scrub(page, 0);
  await page.selectOption('#speed', '4');
  await page.click('#play');
  await page.waitForFunction(() => window.hexabot.replay.ended, null, { timeout: 60000 });
  checkSample('end', await shown(page), expected.end);
  await page.screenshot({ path: join(outDir, 'dynamics-view.png') });

  // A live slider leaves the replay: no reference, no torques.
  const n0 = await page.evaluate(() => window.hexabot.fkCount);
  await page.evaluate(() => {
    const el = document.getElementById('q2');
    el.value = '0.5';
    el.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await page.waitForFunction((c) => window.hexabot.fkCount > c, n0, { timeout: 15000 });
  await page.waitForTimeout(100);
  const live = await shown(page);
  if (live.tau.some((t) => t !== '–') || live.footError !== '–' || live.ref !== null) {
    fail('live sliders still show the replay\'s torques or reference: ' + JSON.stringify(live));
  }

  // The exported file, from disk, plays to its end with the same readout.
  const ex = await playExport(context, exportFile, problems);
  result.export_load_ms_wall = ex.wallMs;
  checkSample('export end', await shown(ex.page), expected.end);
  const ev = await viewStats(ex.page, join(outDir, 'dynamics-export.png'));
  if (!(ev.variance > MIN_VARIANCE)) fail('export view looks blank: variance ' + ev.variance);

  if (problems.length) fail(problems.join('\n'));
});
