// What the browser tests of `hexabot view` share (view_test.mjs, robot_view_test.mjs,
// dynamics_view_test.mjs): the environment, `hexabot view` on a free port, headless
// Debian chromium through playwright-core, pixel statistics of screenshots decoded by the
// browser itself, the browser's CPU time from /proc, the exported file played from disk,
// and the test's frame (one result line, screenshots and result.json in OUT_DIR).
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { writeFileSync, readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

// A blank (uniform) screenshot has luminance variance 0; the drawn leg, grid and panel
// give hundreds. 20 (8-bit luminance squared) is well above PNG/antialias noise.
export const MIN_VARIANCE = 20;

export function fail(msg) {
  throw new Error(msg);
}

/// The environment variable `k`, which the Rust test sets.
export const env = (k) => process.env[k] || fail(`environment variable ${k} is not set`);

/// Each `got[i]` within `tol` of `want[i]`.
export function checkClose(what, got, want, tol) {
  if (got.length !== want.length) fail(`${what}: ${got.length} values, expected ${want.length}`);
  for (let i = 0; i < want.length; i++) {
    if (!(Math.abs(got[i] - want[i]) <= tol)) fail(`${what}: value ${i} is ${got[i]}, expected ${want[i]} (tolerance ${tol})`);
  }
}

/// Start `hexabot ARGS…` (a `view --port 0 …`) and resolve with the address it prints.
export function startServer(bin, args) {
  return new Promise((resolve, reject) => {
    const child = spawn(bin, args, { stdio: ['ignore', 'pipe', 'inherit'] });
    let buf = '';
    const timer = setTimeout(() => reject(new Error('hexabot view printed no address within 60 s')), 60000);
    child.stdout.on('data', (d) => {
      buf += d;
      const m = buf.match(/http:\/\/[0-9.]+:[0-9]+\//);
      if (m) { clearTimeout(timer); resolve({ child, url: m[0] }); }
    });
    child.on('exit', (code) => reject(new Error('hexabot view exited early with ' + code)));
  });
}

// Software WebGL, no GPU, no network of chromium's own.
const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--disable-dev-shm-usage',
  ...(process.env.CHROMIUM_EXTRA_FLAGS || '').split(' ').filter(Boolean)];

/// Headless chromium (CHROMIUM, else Debian's /usr/bin/chromium) and a 1280×800 context.
export async function launch() {
  const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
  const browser = await chromium.launch({ executablePath, args: FLAGS, headless: true });
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  return { browser, context };
}

/// A new page whose errors (page errors, console errors not matching `ignore`) are
/// collected into `problems`.
export async function newPage(context, problems, what, ignore = null) {
  const page = await context.newPage();
  page.on('pageerror', (e) => problems.push(what + ' page error: ' + e.message));
  page.on('console', (m) => {
    if (m.type() === 'error' && !(ignore && ignore.test(m.text()))) problems.push(what + ' console error: ' + m.text());
  });
  return page;
}

/// Go to `url` and wait for the app's ready flag (model, replay, first frame); fails on
/// the app's error. Returns the wall time and the app's own load time, ms, and the
/// replay's sample count.
export async function loadApp(page, url) {
  const t0 = Date.now();
  await page.goto(url);
  await page.waitForFunction(() => window.hexabot && (window.hexabot.ready || window.hexabot.error), null, { timeout: 30000 });
  const wallMs = Date.now() - t0;
  const a = await page.evaluate(() => ({ error: window.hexabot.error, loadMs: window.hexabot.loadMs, n: window.hexabot.replay.n }));
  if (a.error) fail('page error at load: ' + a.error);
  return { wallMs, pageMs: a.loadMs, n: a.n };
}

/// Open the exported file from disk (no server) in a new page and play it to its end at
/// 10×. Returns the page and its load time (wall, ms).
export async function playExport(context, file, problems) {
  const ex = await newPage(context, problems, 'export');
  const { wallMs } = await loadApp(ex, pathToFileURL(file).href);
  await ex.selectOption('#speed', '10');
  await ex.click('#play');
  await ex.waitForFunction(() => window.hexabot.replay.ended, null, { timeout: 60000 });
  return { page: ex, wallMs };
}

/// Move the timeline to sample k as a user's drag does.
export async function scrub(page, k) {
  await page.evaluate((kk) => {
    const el = document.getElementById('timeline');
    el.value = String(kk);
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, k);
}

/// In the page: decode the PNGs (base64) and return the first one's luminance variance and
/// class counts (see pngStats), and, given a second PNG, how many pixels differ from it
/// by more than `tol` in some channel (-1 when the sizes differ).
function pixelsInPage([pngs, cls, tol]) {
  const decode = async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    return { px: g.getImageData(0, 0, c.width, c.height).data, width: c.width, height: c.height };
  };
  return Promise.all(pngs.map(decode)).then(([a, b]) => {
    const px = a.px;
    const names = Object.keys(cls);
    const counts = Object.fromEntries(names.map((k) => [k, 0]));
    let n = 0, s = 0, s2 = 0, differ = 0;
    for (let i = 0; i < px.length; i += 4) {
      const [r, gr, bl] = [px[i], px[i + 1], px[i + 2]];
      const y = 0.2126 * r + 0.7152 * gr + 0.0722 * bl;
      n++; s += y; s2 += y * y;
      for (const k of names) if (cls[k].every(([kr, kg, kb, min]) => kr * r + kg * gr + kb * bl > min)) counts[k]++;
      if (b && [0, 1, 2].some((j) => Math.abs(px[i + j] - b.px[i + j]) > tol)) differ++;
    }
    const mean = s / n;
    const diff = b ? (b.px.length === px.length ? differ : -1) : null;
    return { variance: s2 / n - mean * mean, width: a.width, height: a.height, diff, ...counts };
  });
}

/// Luminance variance of a PNG and, for each named class of colours, how many pixels
/// are in it; decoded by the browser itself (no image library needed). A class is a list
/// of linear bounds [kr, kg, kb, min], all of which a pixel meets: kr·r + kg·g + kb·b > min
/// (8-bit channels; data, not code, since the served page's CSP forbids eval).
export async function pngStats(page, png, classes = {}) {
  return page.evaluate(pixelsInPage, [[png.toString('base64')], classes, 0]);
}

/// Stats of the 3D view alone, as the screen shows it (saved to `path`).
export async function viewStats(page, path, classes = {}) {
  return pngStats(page, await page.locator('#view').screenshot({ path }), classes);
}

/// How many pixels of two same-sized PNGs differ by more than `tol` in some channel.
export async function pngDiff(page, pngA, pngB, tol) {
  const r = await page.evaluate(pixelsInPage, [[pngA.toString('base64'), pngB.toString('base64')], {}, tol]);
  return r.diff;
}

// CPU time (user + system, ms) of a process and all its descendants, from /proc: the
// browser's cost per replayed frame, which a loaded machine does not change much.
const CLK_TCK = 100; // Linux USER_HZ on every common configuration
function cpuTreeMs(rootPid, onlyRoot = false) {
  const procs = [];
  for (const name of readdirSync('/proc')) {
    if (!/^[0-9]+$/.test(name)) continue;
    try {
      const stat = readFileSync('/proc/' + name + '/stat', 'utf8');
      const f = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      procs.push({ pid: Number(name), ppid: Number(f[1]), ticks: Number(f[11]) + Number(f[12]) });
    } catch (e) { /* the process ended meanwhile */ }
  }
  const inTree = new Set([rootPid]);
  let grew = !onlyRoot;
  while (grew) {
    grew = false;
    for (const p of procs) if (!inTree.has(p.pid) && inTree.has(p.ppid)) { inTree.add(p.pid); grew = true; }
  }
  return (1000 / CLK_TCK) * procs.filter((p) => inTree.has(p.pid)).reduce((a, p) => a + p.ticks, 0);
}

/// CPU time of chromium's processes, ms: everything under this node process but itself
/// and the server.
export const chromiumCpuMs = (serverPid) => cpuTreeMs(process.pid) - cpuTreeMs(process.pid, true) - cpuTreeMs(serverPid);

/// The 1-minute load average, for the figures.
const loadavg1 = () => Number(readFileSync('/proc/loadavg', 'utf8').split(' ')[0]);

/// Play the replay to its end at the chosen speed, counting animation frames and
/// chromium's CPU time (the figures go into `result`), and check the timeline ends on the
/// last sample. Returns window.hexabot.replay.
export async function playToEnd(page, serverPid, result) {
  const cpu0 = chromiumCpuMs(serverPid);
  await page.click('#play');
  await page.waitForFunction(() => window.hexabot.replay.ended, null, { timeout: 120000 });
  const cpu1 = chromiumCpuMs(serverPid);
  const rp = await page.evaluate(() => ({ ...window.hexabot.replay, timeline: Number(document.getElementById('timeline').value) }));
  result.replay_fps = rp.fps;
  result.replay_frames = rp.frames;
  result.replay_wall_ms = rp.wallMs;
  result.replay_cpu_ms_per_frame = (cpu1 - cpu0) / Math.max(1, rp.frames);
  result.loadavg_1min = loadavg1();
  if (rp.timeline !== rp.n - 1) fail(`timeline at ${rp.timeline} after the end, expected ${rp.n - 1}`);
  return rp;
}

/// The frame of a test: `body(result, own)` fills `result` and puts the server and
/// browser it starts in `own` (closed at the end, whatever happens). On success prints
/// `TAG {json}` and writes OUT_DIR/result.json; on failure prints the reason and exits 1.
export async function runTest(tag, outDir, body) {
  const result = { ok: false };
  const own = { server: null, browser: null };
  try {
    await body(result, own);
    result.ok = true;
    writeFileSync(join(outDir, 'result.json'), JSON.stringify(result, null, 2));
    console.log(tag + ' ' + JSON.stringify(result));
  } catch (e) {
    console.error(tag + ' FAILED: ' + (e && e.message ? e.message : String(e)));
    process.exitCode = 1;
  } finally {
    if (own.browser) await own.browser.close().catch(() => {});
    if (own.server) own.server.child.kill();
  }
}
