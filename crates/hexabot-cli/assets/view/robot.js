// hexabot view --robot: draws the six-legged robot that hexabot's library computed.
// Nothing kinematic is computed here: every pose (the body, each leg's base and DH
// frames in the world), the feet, the support polygon and the stability margin come from
// the server's JSON API (/api/model, /api/robot/fk, /api/robot/pose, /api/replay) or, in
// an exported file, from data the library precomputed. Lengths are in the robot file's
// length_unit, angles in rad, time in s; the world has z up and the ground at z = 0.
(function () {
  'use strict';

  async function okJson(r) {
    const j = await r.json();
    if (!r.ok) {
      const err = new Error(j.error ? j.error.message : 'HTTP ' + r.status);
      err.legs = j.error && j.error.legs ? j.error.legs : [];
      err.kind = j.error ? j.error.kind : null;
      throw err;
    }
    return j;
  }
  const list = (v) => v.map((x) => String(x)).join(',');

  // The served page: live FK and body-pose IK through the API.
  function serverBackend() {
    return {
      live: true,
      model: () => fetch('/api/model').then(okJson),
      replay: () => fetch('/api/replay').then(okJson),
      fk: (q, translate, rpy) => fetch('/api/robot/fk?q=' + list(q) + '&translate=' + list(translate) + '&rpy=' + list(rpy)).then(okJson),
      pose: (translate, rpy) => fetch('/api/robot/pose?translate=' + list(translate) + '&rpy=' + list(rpy)).then(okJson),
    };
  }

  // An exported file: the replay only, precomputed.
  function embeddedBackend(data) {
    return { live: false, model: async () => data.model, replay: async () => data.replay, fk: null, pose: null };
  }

  const $ = (id) => document.getElementById(id);
  // Fixed decimals; a value that rounds to zero prints as 0 (not -0.000).
  const fmt = (v, d) => (v === null || v === undefined ? '–' : (Math.abs(v) < 0.5 * Math.pow(10, -d) ? 0 : Number(v)).toFixed(d));

  // A small orbit control about a target (z up): drag to orbit, right/shift-drag to pan,
  // wheel to zoom. Returns apply() for when the target moves.
  function orbit(THREE, camera, dom, target, radius, changed) {
    const s = { theta: -2.3, phi: 0.5, radius };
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

  async function start(THREE, backend) {
    const api = (window.hexabot = { ready: false, error: null, fkCount: 0, poseCount: 0, lastState: null, lastPoseError: null });
    try {
      await run(THREE, backend, api);
    } catch (e) {
      api.error = String(e && e.message ? e.message : e);
      $('error').textContent = 'error: ' + api.error;
      throw e;
    }
  }

  async function run(THREE, backend, api) {
    const model = await backend.model();
    const replay = model.replay ? await backend.replay() : null;
    const lu = model.length_unit;
    const reach = model.reach;
    const legs = model.legs;
    const nLegs = legs.length;
    const lenDigits = lu === 'm' ? 6 : 3;

    $('title').textContent = 'hexabot view: robot ' + model.name;
    $('source').textContent = 'robot: ' + model.source + (replay ? ' · replay: ' + replay.source + ' (' +
      (replay.samples_in_file > replay.t.length ? replay.t.length + ' of ' : '') + replay.samples_in_file + ' samples)' : '');
    $('footer').textContent = 'three.js ' + model.three_version + ' (vendored) · lengths in ' + lu + ', angles in rad';

    // Scene, camera, lights.
    const host = $('view');
    const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: false });
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    host.appendChild(renderer.domElement);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xeef1f5);
    const camera = new THREE.PerspectiveCamera(45, 1, reach * 0.01, reach * 80);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(reach, -reach, 3 * reach);
    scene.add(sun);

    // A pose: 12 numbers at offset o, origin then rotation rows.
    const matrixOf = (p, o) => new THREE.Matrix4().set(
      p[o + 3], p[o + 4], p[o + 5], p[o + 0],
      p[o + 6], p[o + 7], p[o + 8], p[o + 1],
      p[o + 9], p[o + 10], p[o + 11], p[o + 2],
      0, 0, 0, 1);

    // The body: its outline (body frame x–y plane) as a thin slab, posed by the server's
    // world_from_body.
    const shape = new THREE.Shape(model.body.outline.map(([x, y]) => new THREE.Vector2(x, y)));
    const slab = reach * 0.03;
    const bodyGeo = new THREE.ExtrudeGeometry(shape, { depth: slab, bevelEnabled: false });
    bodyGeo.translate(0, 0, -slab / 2);
    const body = new THREE.Mesh(bodyGeo, new THREE.MeshLambertMaterial({ color: 0x5d6d7e }));
    body.matrixAutoUpdate = false;
    scene.add(body);
    const bodyAxes = new THREE.AxesHelper(reach * 0.2);
    bodyAxes.material.depthTest = false; bodyAxes.renderOrder = 2; bodyAxes.matrixAutoUpdate = false; bodyAxes.visible = false;
    scene.add(bodyAxes);

    // Each leg: a link between successive frame origins (the base first), a joint at
    // each revolute frame (a short cylinder along its z axis), the foot, DH axes. Links
    // and joints of all six legs are instanced meshes (three draw calls, not ~50: the
    // software renderer pays per call), coloured per instance by stance or swing.
    const stanceColor = new THREE.Color(0x4a7bb7), swingColor = new THREE.Color(0xe67e22);
    const jointColor = new THREE.Color(0x333a44), footColor = new THREE.Color(0x222222);
    const rLink = reach * 0.009;
    const unitCyl = new THREE.CylinderGeometry(1, 1, 1, 12);
    const jointGeo = new THREE.CylinderGeometry(rLink * 1.9, rLink * 1.9, rLink * 3.2, 16);
    jointGeo.rotateX(Math.PI / 2); // along the frame's z axis (the joint axis)
    const ballGeo = new THREE.SphereGeometry(rLink * 1.8, 12, 8);
    let nLinks = 0, nRev = 0, nBall = 0;
    const legParts = legs.map((leg) => {
      const nF = leg.frames.length; // DH frames; poses come as base + nF
      const parts = { nF, link0: nLinks, kinds: [], axes: [] };
      nLinks += nF;
      for (let i = 0; i < nF; i++) {
        const rev = leg.frames[i].joint === 'revolute';
        parts.kinds.push(rev ? ['rev', nRev++] : ['ball', nBall++, i === nF - 1 ? 1 : 0.6]);
        const ax = new THREE.AxesHelper(reach * 0.06);
        ax.material.depthTest = false; ax.renderOrder = 2; ax.matrixAutoUpdate = false; ax.visible = false;
        scene.add(ax); parts.axes.push(ax);
      }
      const baseAx = new THREE.AxesHelper(reach * 0.08);
      baseAx.material.depthTest = false; baseAx.renderOrder = 2; baseAx.matrixAutoUpdate = false; baseAx.visible = false;
      scene.add(baseAx); parts.axes.push(baseAx);
      parts.baseAx = baseAx;
      return parts;
    });
    const instanced = (geo, n) => {
      const m = new THREE.InstancedMesh(geo, new THREE.MeshLambertMaterial({ color: 0xffffff }), Math.max(1, n));
      m.count = n;
      m.frustumCulled = false; // instances span the scene, not the base geometry's bounds
      scene.add(m);
      return m;
    };
    const linkMesh = instanced(unitCyl, nLinks), revMesh = instanced(jointGeo, nRev), ballMesh = instanced(ballGeo, nBall);
    for (let i = 0; i < nRev; i++) revMesh.setColorAt(i, jointColor);
    legParts.forEach((L) => L.kinds.forEach((k, i) => { if (k[0] === 'ball') ballMesh.setColorAt(k[1], i === L.nF - 1 ? footColor : jointColor); }));
    const yAxis = new THREE.Vector3(0, 1, 0), a = new THREE.Vector3(), b = new THREE.Vector3(), d = new THREE.Vector3();
    const mid = new THREE.Vector3(), quat = new THREE.Quaternion(), scl = new THREE.Vector3(), tmp = new THREE.Matrix4(), zero = new THREE.Matrix4().makeScale(0, 0, 0);

    let dirty = true;
    const invalidate = () => { dirty = true; };

    // Draw leg k from its poses p (flat, base first) starting at offset off; call
    // legsDone() after the last leg.
    function drawLeg(k, p, off, stance) {
      const L = legParts[k];
      a.set(p[off], p[off + 1], p[off + 2]);
      L.baseAx.matrix.copy(matrixOf(p, off));
      for (let i = 0; i < L.nF; i++) {
        const o = off + 12 * (i + 1);
        b.set(p[o], p[o + 1], p[o + 2]);
        d.subVectors(b, a);
        const len = d.length();
        if (len > reach * 1e-6) {
          mid.addVectors(a, b).multiplyScalar(0.5);
          quat.setFromUnitVectors(yAxis, d.divideScalar(len));
          scl.set(rLink, len, rLink);
          linkMesh.setMatrixAt(L.link0 + i, tmp.compose(mid, quat, scl));
        } else {
          linkMesh.setMatrixAt(L.link0 + i, zero);
        }
        linkMesh.setColorAt(L.link0 + i, stance ? stanceColor : swingColor);
        const m = matrixOf(p, o);
        const kind = L.kinds[i];
        if (kind[0] === 'rev') revMesh.setMatrixAt(kind[1], m);
        else ballMesh.setMatrixAt(kind[1], kind[2] === 1 ? m : m.clone().multiply(new THREE.Matrix4().makeScale(kind[2], kind[2], kind[2])));
        L.axes[i].matrix.copy(m);
        a.copy(b);
      }
    }
    function legsDone() {
      for (const m of [linkMesh, revMesh, ballMesh]) {
        m.instanceMatrix.needsUpdate = true;
        if (m.instanceColor) m.instanceColor.needsUpdate = true;
      }
    }
    function drawBody(p) {
      const m = matrixOf(p, 0);
      body.matrix.copy(m);
      bodyAxes.matrix.copy(m);
    }

    // Support polygon (live) on the ground and the CoM's projection.
    const supportGeo = new THREE.BufferGeometry();
    const support = new THREE.LineLoop(supportGeo, new THREE.LineBasicMaterial({ color: 0x27ae60 }));
    scene.add(support);
    const com = new THREE.Mesh(new THREE.SphereGeometry(rLink * 1.5, 12, 8), new THREE.MeshBasicMaterial({ color: 0x27ae60 }));
    scene.add(com);
    const lift = reach * 1e-3; // drawn just above the ground so the grid does not hide it
    function drawSupport(vertices, c) {
      supportGeo.setFromPoints(vertices.map(([x, y]) => new THREE.Vector3(x, y, lift)));
      com.position.set(c[0], c[1], lift);
      com.visible = true; support.visible = true;
    }

    // Readout: feet table and margin.
    const tbody = $('feet').querySelector('tbody');
    const footCells = legs.map((leg) => {
      const tr = document.createElement('tr');
      tr.innerHTML = '<td>' + leg.id + '</td><td class="v"></td><td class="v"></td><td class="v"></td><td class="v"></td>';
      tbody.appendChild(tr);
      return [...tr.querySelectorAll('td.v')];
    });
    function readout(feet, stance, stanceWord, margin, bodyPose) {
      feet.forEach((f, k) => {
        for (let i = 0; i < 3; i++) footCells[k][i].textContent = fmt(f[i], lenDigits);
        footCells[k][3].textContent = stance[k] ? stanceWord[0] : stanceWord[1];
        footCells[k][3].className = 'v ' + (stance[k] ? 'stance' : 'swing');
      });
      $('feet').dataset.feet = JSON.stringify(feet);
      $('margin').textContent = margin === null || margin === undefined ? 'no support' : fmt(margin, 3) + ' ' + lu;
      $('margin').dataset.margin = JSON.stringify(margin);
      $('bodyread').textContent = '(' + [0, 1, 2].map((i) => fmt(bodyPose[i], 1)).join(', ') + ') ' + lu;
    }

    // Ground grid at z = 0 covering the robot (and the whole walk of a replay).
    let ext = reach;
    let center = [0, 0];
    if (replay) {
      let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
      for (const p of replay.body) { x0 = Math.min(x0, p[0]); x1 = Math.max(x1, p[0]); y0 = Math.min(y0, p[1]); y1 = Math.max(y1, p[1]); }
      center = [(x0 + x1) / 2, (y0 + y1) / 2];
      ext = reach + Math.max(x1 - x0, y1 - y0) / 2;
    }
    const cell = (() => {
      const raw = reach / 8, p = Math.pow(10, Math.floor(Math.log10(raw)));
      return [1, 2, 5, 10].map((m) => m * p).find((c) => c >= raw);
    })();
    const cells = 2 * Math.ceil((1.3 * ext) / cell);
    const grid = new THREE.GridHelper(cell * cells, cells, 0x99a3b0, 0xc9d0d8);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(Math.round(center[0] / cell) * cell, Math.round(center[1] / cell) * cell, 0);
    scene.add(grid);

    // Body-pose sliders: translation from standing (length unit) and roll, pitch, yaw.
    const tr = model.body.height; // ± the standing height: far enough to reach the legs' limits
    const poseDefs = [
      ['x', -tr, tr, lu], ['y', -tr, tr, lu], ['z', -tr, tr, lu],
      ['roll', -0.5, 0.5, 'rad'], ['pitch', -0.5, 0.5, 'rad'], ['yaw', -0.5, 0.5, 'rad'],
    ];
    const poseSliders = poseDefs.map(([name, lo, hi, unit]) => {
      const box = document.createElement('div');
      box.className = 'joint';
      const step = unit === 'rad' ? 0.001 : Number((tr / 500).toPrecision(1));
      box.innerHTML = '<label><span>' + name + '</span><span class="val"></span></label>' +
        '<input type="range" min="' + lo + '" max="' + hi + '" step="' + step + '" value="0" id="pose_' + name + '">';
      $('posesliders').appendChild(box);
      const input = box.querySelector('input'), val = box.querySelector('.val');
      const show = (v) => { val.textContent = unit === 'rad' ? fmt(v, 3) + ' rad (' + fmt((v * 180) / Math.PI, 1) + '°)' : fmt(v, 1) + ' ' + unit; };
      show(0);
      return { input, show };
    });
    const poseValues = () => poseSliders.map((s) => Number(s.input.value));

    // Joint sliders, grouped per leg (q1 q2 q3 each, within the leg's limits).
    const sliders = [];
    legs.forEach((leg, k) => {
      const det = document.createElement('details');
      det.className = 'leg';
      det.innerHTML = '<summary>' + leg.id + ' · ' + leg.describe + '</summary>';
      leg.joints.forEach((jn, j) => {
        const box = document.createElement('div');
        box.className = 'joint';
        const step = 0.001;
        const lo = Number((Math.ceil(jn.range[0] / step - 1e-9) * step).toFixed(6));
        const hi = Number((Math.floor(jn.range[1] / step + 1e-9) * step).toFixed(6));
        box.innerHTML = '<label><span>q' + (j + 1) + ' ' + jn.name + '</span><span class="val"></span></label>' +
          '<input type="range" min="' + lo + '" max="' + hi + '" step="' + step + '" value="' + jn.q0 + '" id="' + leg.id + '_q' + (j + 1) + '">' +
          '<div class="lim"><span>' + fmt(jn.range[0], 3) + '</span><span>' + (jn.range_from_limits ? 'limits' : 'no limits in file') + '</span><span>' + fmt(jn.range[1], 3) + '</span></div>';
        det.appendChild(box);
        const input = box.querySelector('input'), val = box.querySelector('.val');
        const show = (v) => { val.textContent = fmt(v, 3) + ' rad (' + fmt((v * 180) / Math.PI, 1) + '°)'; };
        show(jn.q0);
        sliders.push({ input, show, leg: k });
      });
      $('sliders').appendChild(det);
    });
    const qValues = () => sliders.map((s) => Number(s.input.value));
    const setQ = (q) => q.forEach((v, i) => { sliders[i].input.value = String(v); sliders[i].show(v); });

    // Show one state from the API.
    let followTarget = null;
    function showState(st) {
      invalidate();
      drawBody(st.body);
      st.legs.forEach((leg, k) => drawLeg(k, leg.frames.flat(), 0, leg.on_ground));
      legsDone();
      drawSupport(st.support, st.com);
      readout(st.legs.map((l) => l.foot), st.legs.map((l) => l.on_ground), ['ground', 'air'], st.margin, st.body);
      $('feet').dataset.q = JSON.stringify(st.legs.flatMap((l) => l.q));
      followTarget = st.body;
    }

    // Live requests: the latest wins; one in flight at a time.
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
    const poseT = () => poseValues().slice(0, 3), poseR = () => poseValues().slice(3);
    async function fkJob() {
      const st = await backend.fk(qValues(), poseT(), poseR());
      api.fkCount += 1; api.lastState = st;
      if (mode === 'live') showState(st);
    }
    async function poseJob() {
      const t = poseT(), r = poseR();
      try {
        const st = await backend.pose(t, r);
        api.poseCount += 1; api.lastState = st; api.lastPoseError = null;
        $('pose_errors').textContent = '';
        if (mode === 'live') { setQ(st.legs.flatMap((l) => l.q)); showState(st); }
      } catch (e) {
        if (e.kind !== 'unreachable') throw e;
        api.poseCount += 1; api.lastPoseError = { message: e.message, legs: e.legs };
        const box = $('pose_errors');
        box.innerHTML = '';
        const head = document.createElement('div');
        head.textContent = 'The body cannot take this pose (the drawing keeps the last pose that worked):';
        box.appendChild(head);
        const ul = document.createElement('ul');
        for (const l of api.lastPoseError.legs) {
          const li = document.createElement('li');
          li.textContent = l.leg + ' (' + l.kind + '): ' + l.message;
          li.dataset.leg = l.leg;
          ul.appendChild(li);
        }
        box.appendChild(ul);
      }
    }
    api.idle = () => !inflight && !pending;
    let mode = replay ? 'replay' : 'live';
    poseSliders.forEach((s) => s.input.addEventListener('input', () => {
      s.show(Number(s.input.value));
      if (!backend.live) return;
      pause(); mode = 'live';
      request(poseJob);
    }));
    sliders.forEach((s) => s.input.addEventListener('input', () => {
      s.show(Number(s.input.value));
      if (!backend.live) return;
      pause(); mode = 'live';
      request(fkJob);
    }));
    $('pose_reset').addEventListener('click', () => {
      poseSliders.forEach((s) => { s.input.value = '0'; s.show(0); });
      if (!backend.live) return;
      pause(); mode = 'live';
      request(poseJob);
    });
    if (!backend.live) {
      [...sliders, ...poseSliders].forEach((s) => { s.input.disabled = true; });
      $('pose_reset').disabled = true;
      $('livenote').textContent = 'Exported replay: the sliders follow it. Run `hexabot view --robot` to move the robot live.';
    }

    // Replay: timeline, play/pause, speed, feet traces, stance/swing colours, margin plot.
    let index = 0, playing = false, playT = 0, lastWall = 0;
    const stats = (api.replay = { n: 0, index: 0, playing: false, ended: false, frames: 0, wallMs: 0, fps: null });
    const traces = [];
    if (replay) {
      const n = replay.t.length;
      stats.n = n;
      $('replaybox').hidden = false;
      $('timeline').max = String(n - 1);
      const stride = Math.max(1, Math.floor(n / 1500));
      for (let k = 0; k < nLegs; k++) {
        const pts = [];
        for (let s = 0; s < n; s += stride) pts.push(new THREE.Vector3(...replay.feet[s].slice(3 * k, 3 * k + 3)));
        pts.push(new THREE.Vector3(...replay.feet[n - 1].slice(3 * k, 3 * k + 3)));
        const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color: 0x8e44ad }));
        scene.add(line); traces.push(line);
      }
      if (replay.summary) {
        $('summarybox').hidden = false;
        $('summary').textContent = JSON.stringify(replay.summary, null, 2);
      }
      support.visible = false; com.visible = false;
    }
    const plot = makePlot();
    const offsets = [];
    if (replay) {
      let o = 0;
      for (let k = 0; k < nLegs; k++) { offsets.push(o); o += 12 * replay.frames_per_leg[k]; }
    }

    const TEXT_MS = 100;
    let lastText = -Infinity;
    function showSample(k, now) {
      support.visible = false; com.visible = false; // the live view's; a replay plots the margin
      index = k;
      stats.index = k;
      invalidate();
      drawBody(replay.body[k]);
      const c = replay.contact[k];
      for (let l = 0; l < nLegs; l++) drawLeg(l, replay.poses[k], offsets[l], c[l] === '1');
      legsDone();
      followTarget = replay.body[k];
      plot.cursor(replay.t[k]);
      if (now !== undefined && now - lastText < TEXT_MS) return;
      lastText = now === undefined ? -Infinity : now;
      const f = replay.feet[k];
      const feet = [];
      for (let l = 0; l < nLegs; l++) feet.push([f[3 * l], f[3 * l + 1], f[3 * l + 2]]);
      readout(feet, [...c].map((x) => x === '1'), ['stance', 'swing'], replay.series.values[k], replay.body[k]);
      setQ(replay.q[k]);
      $('timeline').value = String(k);
      $('tlabel').textContent = 't = ' + fmt(replay.t[k], 3) + ' / ' + fmt(replay.t[replay.t.length - 1], 3) + ' s';
    }
    function indexAt(t) {
      let lo = 0, hi = replay.t.length - 1;
      while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (replay.t[mid] <= t) lo = mid; else hi = mid - 1; }
      return lo;
    }
    function play() {
      if (!replay) return;
      mode = 'replay';
      support.visible = false; com.visible = false;
      if (index >= replay.t.length - 1) index = 0;
      playT = replay.t[index];
      playing = true; stats.playing = true; stats.ended = false;
      stats.frames = 0; stats.wallMs = 0; lastWall = performance.now(); stats.startWall = lastWall;
      $('play').textContent = 'Pause';
    }
    function pause() {
      if (!playing) return;
      playing = false; stats.playing = false;
      $('play').textContent = 'Play';
    }
    if (replay) {
      $('play').addEventListener('click', () => (playing ? pause() : play()));
      $('timeline').addEventListener('input', () => { pause(); mode = 'replay'; showSample(Number($('timeline').value)); });
    }

    function makePlot() {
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
        lo = Math.min(lo, 0);
        const ty = (v) => geo.y0 - ((Math.max(lo, v) - lo) / (hi - lo)) * (geo.y0 - geo.y1);
        g.strokeStyle = '#ccd'; g.lineWidth = 1;
        g.strokeRect(geo.x0, geo.y1, geo.x1 - geo.x0, geo.y0 - geo.y1);
        if (lo < 0 && hi > 0) { g.beginPath(); g.moveTo(geo.x0, ty(0)); g.lineTo(geo.x1, ty(0)); g.stroke(); }
        // Stance/swing strips per leg under the curve: a gait diagram from the contact flags.
        const rowH = Math.max(2, (geo.y0 - geo.y1) / (3 * nLegs));
        g.fillStyle = 'rgba(230,126,34,0.35)';
        for (let l = 0; l < nLegs; l++) {
          const y = geo.y0 - (nLegs - l) * rowH;
          let from = null;
          for (let k = 0; k <= t.length; k++) {
            const sw = k < t.length && replay.contact[k][l] === '0';
            if (sw && from === null) from = k;
            if (!sw && from !== null) { g.fillRect(tx(t[from]), y, Math.max(1, tx(t[k - 1]) - tx(t[from])), rowH - 1); from = null; }
          }
        }
        g.strokeStyle = '#2c6fbb'; g.lineWidth = 1.5; g.beginPath();
        let started = false;
        const stride = Math.max(1, Math.floor(vals.length / (2 * Math.max(1, geo.x1 - geo.x0))));
        for (let k = 0; k < vals.length; k += stride) {
          if (vals[k] === null) { started = false; continue; }
          if (!started) { g.moveTo(tx(t[k]), ty(vals[k])); started = true; } else g.lineTo(tx(t[k]), ty(vals[k]));
        }
        g.stroke();
        g.fillStyle = '#445'; g.font = '10px system-ui, sans-serif';
        g.fillText(ser.name + (ser.unit ? ' [' + ser.unit + ']' : '') + '  (' + ser.from + ') · orange strips: swing, ' + legs.map((l) => l.id).join(' ') + ' top to bottom', geo.x0 + 4, 10);
        g.fillText(fmt(hi, 1), 2, geo.y1 + 8);
        g.fillText(fmt(lo, 1), 2, geo.y0);
        g.fillText('t [s]  ' + fmt(t0, 2), geo.x0, h - 4);
        g.fillText(fmt(t1, 2), geo.x1 - 24, h - 4);
        mark.style.top = geo.y1 + 'px';
        mark.style.height = geo.y0 - geo.y1 + 'px';
        cursor(cur);
      }
      return { resize: draw, cursor };
    }

    // Toggles.
    $('show_frames').addEventListener('change', () => {
      const v = $('show_frames').checked;
      legParts.forEach((L) => L.axes.forEach((x) => { x.visible = v; }));
      bodyAxes.visible = v;
      invalidate();
    });
    $('show_trace').addEventListener('change', () => { traces.forEach((t) => { t.visible = $('show_trace').checked; }); invalidate(); });
    $('show_support').addEventListener('change', () => { support.material.visible = $('show_support').checked; com.material.visible = $('show_support').checked; invalidate(); });
    $('show_grid').addEventListener('change', () => { grid.visible = $('show_grid').checked; invalidate(); });

    // First state: the replay's first sample, or the standing pose by the body-pose IK.
    if (replay) {
      showSample(0);
    } else {
      const st = await backend.pose([0, 0, 0], [0, 0, 0]);
      api.poseCount += 1; api.lastState = st;
      mode = 'live';
      showState(st);
    }
    const target = new THREE.Vector3(followTarget[0], followTarget[1], followTarget[2] * 0.5);
    const reorbit = orbit(THREE, camera, renderer.domElement, target, reach * 2.4, invalidate);
    let followed = [followTarget[0], followTarget[1]];
    function follow() {
      if (!$('follow').checked || !followTarget) return;
      const dx = followTarget[0] - followed[0], dy = followTarget[1] - followed[1];
      if (dx === 0 && dy === 0) return;
      target.x += dx; target.y += dy;
      followed = [followTarget[0], followTarget[1]];
      reorbit();
    }

    function resize() {
      const w = host.clientWidth, h = host.clientHeight;
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(1, h);
      camera.updateProjectionMatrix();
      plot.resize();
      invalidate();
    }
    window.addEventListener('resize', resize);
    resize();

    function frame(now) {
      if (playing) {
        const dt = (now - lastWall) / 1000;
        lastWall = now;
        playT += dt * Number($('speed').value);
        const endT = replay.t[replay.t.length - 1];
        stats.frames += 1;
        if (playT >= endT) {
          showSample(replay.t.length - 1);
          playing = false;
          stats.playing = false;
          stats.ended = true;
          stats.wallMs = now - stats.startWall;
          stats.fps = (1000 * stats.frames) / Math.max(1, stats.wallMs);
          $('play').textContent = 'Play';
        } else {
          const k = indexAt(playT);
          if (k !== index) showSample(k, now);
        }
      }
      if (dirty) {
        follow();
        renderer.render(scene, camera);
        dirty = false;
      }
      requestAnimationFrame(frame);
    }
    renderer.render(scene, camera);
    requestAnimationFrame(frame);
    api.scene = scene;
    api.play = play;
    api.pause = pause;
    api.loadMs = performance.now();
    api.ready = true;
    document.body.dataset.ready = '1';
  }

  window.hexabotStart = start;
  window.hexabotServerBackend = serverBackend;
  window.hexabotEmbeddedBackend = embeddedBackend;
})();
