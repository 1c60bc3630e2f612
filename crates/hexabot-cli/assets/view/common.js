// What the leg's page (app.js) and the robot's page (robot.js) share, as an ES module
// with no imports: three.js comes in as an argument. A served page imports it in boot.js;
// an exported file inlines it and imports it through a Blob URL, as it does three.js.
// Draws and formats only; computes nothing kinematic.

/// The element with id `id`.
export const $ = (id) => document.getElementById(id);

/// A new `tag` element with `attrs` set as attributes and `children` appended: strings
/// as text nodes, never parsed as HTML (names from a leg or robot file are text).
export function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
  for (const c of children) e.append(c);
  return e;
}

/// Fixed decimals; a value that rounds to zero prints as 0 (not -0.000); '–' for none.
export const fmt = (v, d) => (v === null || v === undefined ? '–' : (Math.abs(v) < 0.5 * Math.pow(10, -d) ? 0 : Number(v)).toFixed(d));

/// The JSON of a fetch answer; a non-2xx answer throws its error message, with the
/// error's `kind` and `legs` (the body-pose refusal) attached.
export async function okJson(r) {
  const j = await r.json();
  if (!r.ok) {
    const err = new Error(j.error ? j.error.message : 'HTTP ' + r.status);
    err.legs = j.error && j.error.legs ? j.error.legs : [];
    err.kind = j.error ? j.error.kind : null;
    throw err;
  }
  return j;
}

/// Start a page: `api` becomes window.hexabot, the model (and the replay, when the
/// model says there is one) come from `backend`, then `body(model, replay)` builds the
/// page. An error is shown on the page and kept in api.error (the tests read it).
export async function startPage(api, backend, body) {
  window.hexabot = api;
  try {
    const model = await backend.model();
    const replay = model.replay ? await backend.replay() : null;
    await body(model, replay);
  } catch (e) {
    api.error = String(e && e.message ? e.message : e);
    $('error').textContent = 'error: ' + api.error;
    throw e;
  }
}

/// Title, source line and footer of a page about `what` (e.g. 'robot: ').
export function header(model, replay, title, what) {
  $('title').textContent = title;
  $('source').textContent = what + model.source + (replay ? ' · replay: ' + replay.source + ' (' +
    (replay.samples_in_file > replay.t.length ? replay.t.length + ' of ' : '') + replay.samples_in_file + ' samples)' : '');
  $('footer').textContent = 'three.js ' + model.three_version + ' (vendored) · lengths in ' + model.length_unit + ', angles in rad';
}

/// The 3D scene in `host` (z up), sized from `reach` (length unit): renderer, scene,
/// camera (far plane `far` × reach), lights (the sun `sunHeight` × reach high). Draws only
/// after invalidate(): an idle page costs no CPU. run(player, onResize, beforeDraw)
/// starts the render loop.
export function makeScene(THREE, host, reach, { far, sunHeight }) {
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: false });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  host.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xeef1f5);
  const camera = new THREE.PerspectiveCamera(45, 1, reach * 0.01, reach * far);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(reach, -reach, sunHeight * reach);
  scene.add(sun);
  let dirty = true;
  const invalidate = () => { dirty = true; };
  // The render loop: advance the replay by wall time × speed, draw when needed.
  function run(player, onResize, beforeDraw) {
    function resize() {
      const w = host.clientWidth, h = host.clientHeight;
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(1, h);
      camera.updateProjectionMatrix();
      onResize();
      invalidate();
    }
    window.addEventListener('resize', resize);
    resize();
    function frame(now) {
      player.advance(now);
      if (dirty) {
        if (beforeDraw) beforeDraw();
        renderer.render(scene, camera);
        dirty = false;
      }
      requestAnimationFrame(frame);
    }
    renderer.render(scene, camera);
    requestAnimationFrame(frame);
  }
  return { renderer, scene, camera, invalidate, run };
}

/// A pose as a Matrix4: 12 numbers of `p` at offset `o`, origin then rotation rows.
export const poseMatrix = (THREE, p, o) => new THREE.Matrix4().set(
  p[o + 3], p[o + 4], p[o + 5], p[o + 0],
  p[o + 6], p[o + 7], p[o + 8], p[o + 1],
  p[o + 9], p[o + 10], p[o + 11], p[o + 2],
  0, 0, 0, 1);

/// An axes helper drawn over everything (a DH x axis runs along the next link and would
/// be hidden), posed by its matrix, hidden until the "DH frames" toggle.
export function overlayAxes(THREE, scene, size) {
  const ax = new THREE.AxesHelper(size);
  ax.material.depthTest = false; ax.renderOrder = 2;
  ax.matrixAutoUpdate = false; ax.visible = false;
  scene.add(ax);
  return ax;
}

/// A ground grid in the x–y plane, `cells` cells across, each of a round size (1, 2 or
/// 5 × 10^k in the length unit) of at least `rawCell`. Returns the grid and the cell.
export function groundGrid(THREE, scene, rawCell, cells) {
  const p = Math.pow(10, Math.floor(Math.log10(rawCell)));
  const cell = [1, 2, 5, 10].map((m) => m * p).find((c) => c >= rawCell);
  const n = typeof cells === 'function' ? cells(cell) : cells;
  const grid = new THREE.GridHelper(cell * n, n, 0x99a3b0, 0xc9d0d8);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid);
  return { grid, cell };
}

/// A small orbit control about `target` (z up), starting at azimuth `theta` and
/// elevation `phi` (rad): drag to orbit, right/shift-drag to pan, wheel to zoom. Returns
/// apply() for when the target moves.
export function orbit(THREE, camera, dom, target, radius, changed, theta, phi) {
  const s = { theta, phi, radius };
  function apply() {
    const c = Math.cos(s.phi);
    camera.position.set(
      target.x + s.radius * c * Math.cos(s.theta),
      target.y + s.radius * c * Math.sin(s.theta),
      target.z + s.radius * Math.sin(s.phi));
    camera.lookAt(target);
    changed();
  }
  let drag = null;
  dom.addEventListener('contextmenu', (e) => e.preventDefault());
  dom.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
    dom.setPointerCapture(e.pointerId);
  });
  dom.addEventListener('pointerup', () => { drag = null; });
  dom.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const k = s.radius / dom.clientHeight;
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
      target.addScaledVector(right, -dx * k).addScaledVector(up, dy * k);
    } else {
      s.theta -= dx * 0.008;
      s.phi = Math.max(-1.5, Math.min(1.5, s.phi + dy * 0.008));
    }
    apply();
  });
  dom.addEventListener('wheel', (e) => {
    e.preventDefault();
    s.radius *= Math.exp(e.deltaY * 0.001);
    apply();
  }, { passive: false });
  apply();
  return apply;
}

/// A joint slider in `parent`: `jn` from /api/model ({name, range, range_from_limits,
/// unit, q0, kind}), input id `id`, label `label`. A step of 0.001 rad (0.1 % of the range
/// for a prismatic joint), and ends on whole steps inside the range, so that 0 and other
/// round values are reachable exactly. Returns {input, show(v)}.
export function jointSlider(parent, jn, id, label) {
  const box = document.createElement('div');
  box.className = 'joint';
  const step = jn.kind === 'prismatic' ? Number(((jn.range[1] - jn.range[0]) / 1000).toPrecision(1)) : 0.001;
  const lo = Number((Math.ceil(jn.range[0] / step - 1e-9) * step).toFixed(6));
  const hi = Number((Math.floor(jn.range[1] / step + 1e-9) * step).toFixed(6));
  box.append(
    el('label', {}, el('span', {}, label), el('span', { class: 'val' })),
    el('input', { type: 'range', min: lo, max: hi, step, value: jn.q0, id }),
    el('div', { class: 'lim' }, el('span', {}, fmt(jn.range[0], 3)),
      el('span', {}, jn.range_from_limits ? 'limits' : 'no limits in file'), el('span', {}, fmt(jn.range[1], 3))));
  parent.appendChild(box);
  const input = box.querySelector('input');
  const val = box.querySelector('.val');
  const show = (v) => {
    val.textContent = jn.unit === 'rad' ? fmt(v, 3) + ' rad (' + fmt((v * 180) / Math.PI, 1) + '°)' : fmt(v, jn.unit === 'm' ? 4 : 1) + ' ' + jn.unit;
  };
  show(jn.q0);
  return { input, show };
}

/// Live requests: the latest wins, one in flight at a time; a failure is shown on the
/// page. Returns {request(job), idle()}.
export function latestOnly() {
  let inflight = false, pending = null;
  async function request(job) {
    if (inflight) { pending = job; return; }
    inflight = true;
    try {
      await job();
      $('error').textContent = '';
    } catch (e) {
      $('error').textContent = 'error: ' + e.message;
    } finally {
      inflight = false;
      if (pending) { const p = pending; pending = null; request(p); }
    }
  }
  return { request, idle: () => !inflight && !pending };
}

/// The replay's transport: play/pause, speed and timeline of the page, and `api.replay`
/// (n, index, playing, ended, frames, wallMs, fps: the tests read them). `showSample(k,
/// now)` draws sample k (`now` while playing, so the page may skip its text);
/// `onReplay()` runs when the replay takes the view back (play, a move of the timeline).
/// Without a replay, a player that never plays.
export function player(replay, api, showSample, onReplay) {
  const stats = (api.replay = { n: 0, index: 0, playing: false, ended: false, frames: 0, wallMs: 0, fps: null });
  if (!replay) return { play() {}, pause() {}, advance() {}, stats };
  const t = replay.t, n = t.length;
  stats.n = n;
  $('replaybox').hidden = false;
  $('timeline').max = String(n - 1);
  if (replay.summary) {
    $('summarybox').hidden = false;
    $('summary').textContent = JSON.stringify(replay.summary, null, 2);
  }
  let playing = false, playT = 0, lastWall = 0;
  function indexAt(s) { // last sample with t_k <= s (binary search; t is non-decreasing)
    let lo = 0, hi = n - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (t[mid] <= s) lo = mid; else hi = mid - 1; }
    return lo;
  }
  function play() {
    onReplay();
    if (stats.index >= n - 1) stats.index = 0;
    playT = t[stats.index];
    playing = true; stats.playing = true; stats.ended = false;
    stats.frames = 0; stats.wallMs = 0; lastWall = performance.now(); stats.startWall = lastWall;
    $('play').textContent = 'Pause';
  }
  function pause() {
    if (!playing) return;
    playing = false; stats.playing = false;
    $('play').textContent = 'Play';
  }
  // One animation frame at `now` (ms): move by wall time × speed; the last sample ends it.
  function advance(now) {
    if (!playing) return;
    playT += ((now - lastWall) / 1000) * Number($('speed').value);
    lastWall = now;
    stats.frames += 1;
    if (playT >= t[n - 1]) {
      showSample(n - 1);
      playing = false;
      stats.playing = false;
      stats.ended = true;
      stats.wallMs = now - stats.startWall;
      stats.fps = (1000 * stats.frames) / Math.max(1, stats.wallMs);
      $('play').textContent = 'Play';
    } else {
      const k = indexAt(playT);
      if (k !== stats.index) showSample(k, now);
    }
  }
  $('play').addEventListener('click', () => (playing ? pause() : play()));
  $('timeline').addEventListener('input', () => { pause(); onReplay(); showSample(Number($('timeline').value)); });
  return { play, pause, advance, stats };
}

/// The time label and timeline of sample k.
export function showTime(replay, k) {
  $('timeline').value = String(k);
  $('tlabel').textContent = 't = ' + fmt(replay.t[k], 3) + ' / ' + fmt(replay.t[replay.t.length - 1], 3) + ' s';
}

/// The plotted series of the replay under the timeline, with a cursor at the shown time.
/// `opts`: `note` (after the series' name), `tick(v)` (axis labels), `fromZero` (the
/// axis includes 0), `under(g, geo, tx)` (drawn before the curve). Returns {resize,
/// cursor(t)}; without a replay, both do nothing.
export function plot(replay, opts) {
  const canvas = $('plot');
  if (!replay) return { cursor() {}, resize() {} };
  const ser = replay.series;
  const vals = ser.values;
  const t = replay.t;
  const t0 = t[0], t1 = t[t.length - 1];
  const geo = { x0: 60, x1: 0, y0: 0, y1: 14 };
  let cur = t0;
  const tx = (s) => geo.x0 + ((s - t0) / Math.max(1e-12, t1 - t0)) * (geo.x1 - geo.x0);
  const mark = $('plotcursor');
  function cursor(s) {
    cur = s;
    mark.style.transform = 'translateX(' + tx(s).toFixed(1) + 'px)';
  }
  function draw() {
    const w = canvas.clientWidth, h = canvas.clientHeight, dpr = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(w * dpr)); canvas.height = Math.max(1, Math.round(h * dpr));
    const g = canvas.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    geo.x1 = w - 10; geo.y0 = h - 18;
    g.fillStyle = '#fff'; g.fillRect(0, 0, w, h);
    let lo = Infinity, hi = -Infinity;
    for (const v of vals) if (v !== null && v > -1e300) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!(hi > lo)) { lo = (Number.isFinite(lo) ? lo : 0) - 1; hi = (Number.isFinite(hi) ? hi : 0) + 1; }
    if (opts.fromZero) lo = Math.min(lo, 0);
    const ty = (v) => geo.y0 - ((Math.max(lo, v) - lo) / (hi - lo)) * (geo.y0 - geo.y1);
    g.strokeStyle = '#ccd'; g.lineWidth = 1;
    g.strokeRect(geo.x0, geo.y1, geo.x1 - geo.x0, geo.y0 - geo.y1);
    if (lo < 0 && hi > 0) { g.beginPath(); g.moveTo(geo.x0, ty(0)); g.lineTo(geo.x1, ty(0)); g.stroke(); }
    if (opts.under) opts.under(g, geo, tx);
    g.strokeStyle = '#2c6fbb'; g.lineWidth = 1.5; g.beginPath();
    let started = false;
    const stride = Math.max(1, Math.floor(vals.length / (2 * Math.max(1, geo.x1 - geo.x0))));
    for (let k = 0; k < vals.length; k += stride) {
      if (vals[k] === null) { started = false; continue; }
      if (!started) { g.moveTo(tx(t[k]), ty(vals[k])); started = true; } else g.lineTo(tx(t[k]), ty(vals[k]));
    }
    g.stroke();
    g.fillStyle = '#445'; g.font = '10px system-ui, sans-serif';
    g.fillText(ser.name + (ser.unit ? ' [' + ser.unit + ']' : '') + '  (' + ser.from + ')' + (opts.note || ''), geo.x0 + 4, 10);
    g.fillText(opts.tick(hi), 2, geo.y1 + 8);
    g.fillText(opts.tick(lo), 2, geo.y0);
    g.fillText('t [s]  ' + fmt(t0, 2), geo.x0, h - 4);
    g.fillText(fmt(t1, 2), geo.x1 - 24, h - 4);
    mark.style.top = geo.y1 + 'px';
    mark.style.height = geo.y0 - geo.y1 + 'px';
    cursor(cur);
  }
  return { resize: draw, cursor };
}

/// A line through every stride-th point `at(k)` ([x, y, z]) of n samples and the last
/// (~1500 points: smooth, cheap to draw), added to the scene.
export function traceLine(THREE, scene, n, at, color) {
  const stride = Math.max(1, Math.floor(n / 1500));
  const pts = [];
  for (let k = 0; k < n; k += stride) pts.push(new THREE.Vector3(...at(k)));
  pts.push(new THREE.Vector3(...at(n - 1)));
  const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color }));
  scene.add(line);
  return line;
}

/// Mark the page ready for the tests and the console: the scene and the transport on
/// window.hexabot, the load time, body[data-ready].
export function markReady(api, scene, transport) {
  api.scene = scene; // for inspection from the browser's console and tests
  api.play = transport.play;
  api.pause = transport.pause;
  api.loadMs = performance.now();
  api.ready = true;
  document.body.dataset.ready = '1';
}
