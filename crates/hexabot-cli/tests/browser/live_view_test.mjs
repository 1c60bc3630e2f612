// Browser test of `hexabot view --robot --live`, run by crates/hexabot-cli/tests/view_browser.rs.
//
// Starts `hexabot view --robot --live --port 0`, loads the page in headless Debian
// chromium (playwright-core) and drives the robot with the keyboard as a user does:
// W walks it forward (+x in the world at heading 0, the body's y unchanged), A to the
// left (+y), Q turns it counter-clockwise (the heading grows), R raises the body, 3
// changes the gait to wave (once six feet are down), space stops it (the ramped speed
// back to zero). Measures, in the page, the delay from each key press to the first
// streamed pose that differs from the one before the key, and the stream's update rate
// (recorded against their goals, ≤ 50 ms and ≥ 50 /s, in the result); checks that no
// command was refused; saves a screenshot and checks it is not blank.
//
// Environment: HEXABOT_BIN, OUT_DIR, CHROMIUM (optional).
// Prints one line `LIVE_BROWSER_RESULT {json}`; exits 1 with a message on any failure.
import { join } from 'node:path';
import { readFileSync } from 'node:fs';
import { env, fail, startServer, launch, newPage, viewStats, runTest, MIN_VARIANCE } from './driver.mjs';

// The stream rate asked for, updates/s (the engine ticks at 100/s), and the delay from a
// key to the first changed pose, ms.
const MIN_RATE = 50;
const GOAL_DELAY_MS = 50;
// Longest a key is held, ms, waiting for the body to move (at 50 mm/s, 10 mm take 0.45 s
// with the ramp; a starved engine runs slower).
const HOLD_MAX_MS = 15000;
// A move "the right way": the body travels at least this far along the key's direction,
// mm, and drifts less than a tenth of that across it.
const MIN_TRAVEL_MM = 10;

const bin = env('HEXABOT_BIN');
const outDir = env('OUT_DIR');

await runTest('LIVE_BROWSER_RESULT', outDir, async (result, own) => {
  const server = (own.server = await startServer(bin, ['view', '--robot', '--live', '--port', '0']));
  const { browser, context } = await launch();
  own.browser = browser;
  const problems = [];
  const page = await newPage(context, problems, 'live');
  const t0 = Date.now();
  await page.goto(server.url);
  await page.waitForFunction(() => window.hexabot && (window.hexabot.ready || window.hexabot.error), null, { timeout: 30000 });
  const err = await page.evaluate(() => window.hexabot.error);
  if (err) fail('page error at load: ' + err);
  result.load_ms_wall = Date.now() - t0;
  await page.click('#view'); // focus the page, as a user clicking into it

  const frame = () => page.evaluate(() => {
    const f = window.hexabot.live.lastFrame;
    return { xy: f.body_xy_mm, yaw: f.body_yaw_deg, ramped: f.ramped, gait: f.gait, outcome: f.outcome, refusal: f.refusal, seq: f.seq, contact: f.contact };
  });
  // Hold `key` until the body has moved `far` along `along` (0: x mm, 1: y mm, 2: heading
  // deg) or HOLD_MAX_MS passed, then release it and wait until the ramped velocity is back
  // to zero. (On a starved machine the engine's time runs slower than the wall clock: it
  // never takes a step longer than its tick.)
  async function drive(key, along, far) {
    const before = await frame();
    await page.keyboard.down(key);
    const value = (f, i) => (i < 2 ? f.xy[i] : f.yaw);
    await page.waitForFunction(([i, start, far]) => {
      const f = window.hexabot.live.lastFrame;
      return (i < 2 ? f.body_xy_mm[i] : f.body_yaw_deg) - start >= far;
    }, [along, value(before, along), far], { timeout: HOLD_MAX_MS }).catch(() => {});
    const during = await frame();
    await page.keyboard.up(key);
    await page.waitForFunction(() => {
      const r = window.hexabot.live.lastFrame.ramped;
      return r.forward_mm_s === 0 && r.lateral_mm_s === 0 && r.yaw_deg_s === 0;
    }, null, { timeout: 10000 });
    return { before, during, after: await frame() };
  }

  // The stream's rate while standing: frames received over 2 s, after a second to settle.
  await page.waitForTimeout(1000);
  const count = () => page.evaluate(() => [window.hexabot.live.frames, performance.now()]);
  const [n0, p0] = await count();
  await page.waitForTimeout(2000);
  const [n1, p1] = await count();
  const rate0 = (1000 * (n1 - n0)) / (p1 - p0);
  const w = await drive('KeyW', 0, 2 * MIN_TRAVEL_MM);
  const dx = w.after.xy[0] - w.before.xy[0], dy = w.after.xy[1] - w.before.xy[1];
  if (!(dx > MIN_TRAVEL_MM && Math.abs(dy) < dx / 10)) fail(`W moved the body by (${dx}, ${dy}) mm, expected forward (+x)`);
  if (!(w.during.ramped.forward_mm_s > 0)) fail('W: ramped forward speed ' + w.during.ramped.forward_mm_s);
  result.w_travel_mm = [dx, dy];
  const a = await drive('KeyA', 1, 2 * MIN_TRAVEL_MM);
  const ax = a.after.xy[0] - a.before.xy[0], ay = a.after.xy[1] - a.before.xy[1];
  if (!(ay > MIN_TRAVEL_MM && Math.abs(ax) < ay / 10)) fail(`A moved the body by (${ax}, ${ay}) mm, expected to the left (+y)`);
  result.a_travel_mm = [ax, ay];
  const q = await drive('KeyQ', 2, 5);
  const turn = q.after.yaw - q.before.yaw;
  if (!(turn > 1)) fail(`Q turned the body by ${turn}°, expected counter-clockwise (> 1°)`);
  result.q_turn_deg = turn;

  // R raises the body by one step, 3 asks for the wave gait.
  await page.keyboard.press('KeyR');
  await page.waitForFunction(() => window.hexabot.live.lastFrame.ramped.height_mm > 0, null, { timeout: 5000 });
  await page.keyboard.press('Digit3');
  await page.waitForFunction(() => window.hexabot.live.lastFrame.gait === 'wave', null, { timeout: 10000 });
  result.gait_changed = 'wave';

  // Walk forward, then space stops it: the ramped speed reaches zero.
  await page.keyboard.down('KeyW');
  await page.waitForTimeout(600);
  await page.keyboard.press('Space');
  await page.keyboard.up('KeyW');
  const tStop = Date.now();
  await page.waitForFunction(() => window.hexabot.live.lastFrame.ramped.forward_mm_s === 0, null, { timeout: 5000 });
  result.stop_ms_wall = Date.now() - tStop;

  const live = await page.evaluate(() => ({ latencies: window.hexabot.live.latencies, rate: window.hexabot.live.rate, frames: window.hexabot.live.frames, refused: window.hexabot.live.refused }));
  if (live.refused) fail('a command was refused: ' + live.refused);
  if (live.latencies.length < 3) fail('delays measured for ' + live.latencies.length + ' keys, expected one per motion key');
  result.key_to_pose_ms = live.latencies.map((v) => Math.round(v * 10) / 10);
  result.key_to_pose_ms_max = Math.max(...live.latencies);
  result.updates_per_s_standing = rate0;
  result.updates_per_s_walking = live.rate;
  result.frames = live.frames;
  // The figures are recorded against their goals, not asserted: the machine is shared and
  // a loaded one slows the browser and the server alike (view_browser.rs prints them).
  result.goal_updates_per_s = MIN_RATE;
  result.goal_key_to_pose_ms = GOAL_DELAY_MS;
  result.goals_met = rate0 >= MIN_RATE && live.rate >= MIN_RATE && result.key_to_pose_ms_max <= GOAL_DELAY_MS;
  result.loadavg_1min = Number(readFileSync('/proc/loadavg', 'utf8').split(' ')[0]);
  if (!(rate0 > 0 && live.rate > 0)) fail(`no updates: ${rate0} /s standing, ${live.rate} /s walking`);
  const shown = await page.evaluate(() => ({ outcome: document.getElementById('live_outcome').textContent, command: document.getElementById('lc_gait').textContent }));
  if (!shown.outcome || shown.command !== 'wave') fail('the live panel shows ' + JSON.stringify(shown));
  const shot = await viewStats(page, join(outDir, 'robot-live.png'));
  result.canvas_variance = shot.variance;
  if (!(shot.variance > MIN_VARIANCE)) fail('live view looks blank: variance ' + shot.variance);
  await page.screenshot({ path: join(outDir, 'robot-live-page.png') });
  if (problems.length) fail(problems.join('\n'));
});
