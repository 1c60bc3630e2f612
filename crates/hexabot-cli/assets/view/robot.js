// hexabot view --robot: draws the six-legged robot that hexabot's library computed.
// Nothing kinematic is computed here: every pose (the body, each leg's base and DH
// frames in the world), the feet, the support polygon and the stability margin come from
// the server's JSON API (/api/model, /api/robot/fk, /api/robot/pose, /api/replay) or, in
// an exported file, from data the library precomputed. Lengths are in the robot file's
// length_unit, angles in rad, time in s; the world has z up and the ground at z = 0.
// The scene, camera, grid, sliders, transport and plot are common.js's (shared with app.js).
// With `--live` the server's live gait engine drives the robot: the keyboard and a gamepad
// set the command (POST /api/live/command), every pose arrives on /api/live/stream.
(function () {
  'use strict';

  // The served page (`embedded` null): live FK and body-pose IK through the API. An
  // exported file: the replay only, precomputed.
  function backendOf(view, embedded) {
    if (embedded) return { live: false, model: async () => embedded.model, replay: async () => embedded.replay, fk: null, pose: null };
    const list = (v) => v.map((x) => String(x)).join(',');
    return {
      live: true,
      model: () => fetch('/api/model').then(view.okJson),
      replay: () => fetch('/api/replay').then(view.okJson),
      fk: (q, translate, rpy) => fetch('/api/robot/fk?q=' + list(q) + '&translate=' + list(translate) + '&rpy=' + list(rpy) + '&settle=1').then(view.okJson),
      pose: (translate, rpy) => fetch('/api/robot/pose?translate=' + list(translate) + '&rpy=' + list(rpy)).then(view.okJson),
    };
  }

  function start(THREE, view, embedded) {
    const api = { ready: false, error: null, fkCount: 0, poseCount: 0, lastState: null, lastPoseError: null };
    const backend = backendOf(view, embedded);
    return view.startPage(api, backend, (model, replay) => run(THREE, view, backend, api, model, replay));
  }

  async function run(THREE, view, backend, api, model, replay) {
    const { $, fmt } = view;
    const lu = model.length_unit;
    const reach = model.reach;
    const legs = model.legs;
    const nLegs = legs.length;
    const lenDigits = lu === 'm' ? 6 : 3;

    view.header(model, replay, 'hexabot view: robot ' + model.name, 'robot: ');

    const { renderer, scene, camera, invalidate, run: runLoop } = view.makeScene(THREE, $('view'), reach, { far: 80, sunHeight: 3 });
    const matrixOf = (p, o) => view.poseMatrix(THREE, p, o);

    // The body: its outline (body frame x–y plane) as a thin slab, posed by the server's
    // world_from_body.
    const shape = new THREE.Shape(model.body.outline.map(([x, y]) => new THREE.Vector2(x, y)));
    const slab = reach * 0.03;
    const bodyGeo = new THREE.ExtrudeGeometry(shape, { depth: slab, bevelEnabled: false });
    bodyGeo.translate(0, 0, -slab / 2);
    const body = new THREE.Mesh(bodyGeo, new THREE.MeshLambertMaterial({ color: 0x5d6d7e }));
    body.matrixAutoUpdate = false;
    scene.add(body);
    const bodyAxes = view.overlayAxes(THREE, scene, reach * 0.2);
    // Which way is forward: a yellow arrow on the body's top along body +x, from the
    // centre to the outline's front.
    const front = Math.max(...model.body.outline.map(([x]) => x));
    const arrowLen = front * 0.9, arrowHead = Math.min(arrowLen * 0.35, reach * 0.06);
    const arrowMat = new THREE.MeshLambertMaterial({ color: 0xf1c40f });
    const shaft = new THREE.Mesh(new THREE.BoxGeometry(arrowLen - arrowHead, slab * 0.6, slab * 0.3), arrowMat);
    shaft.position.set((arrowLen - arrowHead) / 2, 0, slab * 0.65);
    const headGeo = new THREE.ConeGeometry(arrowHead * 0.45, arrowHead, 16);
    headGeo.rotateZ(-Math.PI / 2); // the cone's +y to body +x
    const head = new THREE.Mesh(headGeo, arrowMat);
    head.position.set(arrowLen - arrowHead / 2, 0, slab * 0.65);
    body.add(shaft, head);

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
        parts.axes.push(view.overlayAxes(THREE, scene, reach * 0.06));
      }
      const baseAx = view.overlayAxes(THREE, scene, reach * 0.08);
      parts.axes.push(baseAx);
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
    // A fixed buffer of six vertices drawn up to the polygon's count (a walk's polygon has
    // three to six).
    const supportXyz = new THREE.BufferAttribute(new Float32Array(3 * nLegs), 3);
    supportGeo.setAttribute('position', supportXyz);
    function drawSupport(vertices, c) {
      const n = Math.min(vertices.length, nLegs);
      for (let i = 0; i < n; i++) supportXyz.setXYZ(i, vertices[i][0], vertices[i][1], lift);
      supportXyz.needsUpdate = true;
      supportGeo.setDrawRange(0, n);
      supportGeo.computeBoundingSphere();
      com.position.set(c[0], c[1], lift);
      com.visible = true; support.visible = true;
    }

    // Readout: feet table and margin.
    const tbody = $('feet').querySelector('tbody');
    const footCells = legs.map((leg) => {
      const tr = view.el('tr', {}, view.el('td', {}, leg.id), ...[0, 1, 2, 3].map(() => view.el('td', { class: 'v' })));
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
    const { grid, cell } = view.groundGrid(THREE, scene, reach / 8, (c) => 2 * Math.ceil((1.3 * ext) / c));
    grid.position.set(Math.round(center[0] / cell) * cell, Math.round(center[1] / cell) * cell, 0);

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
      box.append(
        view.el('label', {}, view.el('span', {}, name), view.el('span', { class: 'val' })),
        view.el('input', { type: 'range', min: lo, max: hi, step, value: 0, id: 'pose_' + name }));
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
      det.append(view.el('summary', {}, leg.id + ' · ' + leg.describe));
      leg.joints.forEach((jn, j) => {
        const s = view.jointSlider(det, jn, leg.id + '_q' + (j + 1), 'q' + (j + 1) + ' ' + jn.name);
        sliders.push({ ...s, leg: k });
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
    const { request, idle } = view.latestOnly();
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
        box.replaceChildren();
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
    api.idle = idle;
    let mode = replay ? 'replay' : 'live';
    // A slider moved during a replay takes the view from the replay: the replay pauses
    // and the page says so (the sliders pose the robot standing at the origin, not the
    // walk at its time); Play or the timeline gives the view back to the replay.
    function leaveReplay() {
      if (mode !== 'replay') return;
      transport.pause();
      mode = 'live';
      const k = transport.stats.index;
      $('replaynote').textContent = 'Replay paused at t = ' + fmt(replay.t[k], 3) + ' s: the sliders now pose the robot standing at the origin, not the walk. Play or the timeline returns to the replay.';
      $('tlabel').textContent = 'paused at ' + fmt(replay.t[k], 3) + ' s · sliders';
      supportShown(true);
    }
    function toSliders(job) {
      if (!backend.live) return;
      leaveReplay();
      transport.pause(); mode = 'live';
      request(job);
    }
    poseSliders.forEach((s) => s.input.addEventListener('input', () => {
      s.show(Number(s.input.value));
      toSliders(poseJob);
    }));
    sliders.forEach((s) => s.input.addEventListener('input', () => {
      s.show(Number(s.input.value));
      toSliders(fkJob);
    }));
    $('pose_reset').addEventListener('click', () => {
      poseSliders.forEach((s) => { s.input.value = '0'; s.show(0); });
      toSliders(poseJob);
    });
    // The support polygon is drawn for live states only (a replay plots the margin): in
    // a replay its checkbox is unticked and disabled, and the user's choice comes back
    // with a live state.
    let supportWanted = $('show_support').checked;
    function supportShown(available) {
      const box = $('show_support');
      if (!available && !box.disabled) supportWanted = box.checked;
      box.disabled = !available;
      box.checked = available ? supportWanted : false;
      support.material.visible = box.checked; com.material.visible = box.checked;
      $('support_note').textContent = available ? '' : ' (live poses only; the replay plots the margin)';
    }
    if (!backend.live) {
      [...sliders, ...poseSliders].forEach((s) => { s.input.disabled = true; });
      $('pose_reset').disabled = true;
      $('livenote').textContent = 'Exported replay: the sliders follow it. Run `hexabot view --robot` to move the robot live.';
    }

    // Replay: timeline, play/pause, speed, feet traces, stance/swing colours, margin plot.
    const transport = view.player(replay, api, showSample, () => {
      mode = 'replay'; support.visible = false; com.visible = false;
      $('replaynote').textContent = '';
      supportShown(false);
    });
    const traces = [];
    if (replay) {
      const n = replay.t.length;
      for (let k = 0; k < nLegs; k++) traces.push(view.traceLine(THREE, scene, n, (s) => replay.feet[s].slice(3 * k, 3 * k + 3), 0x8e44ad));
      support.visible = false; com.visible = false;
      supportShown(false);
    }
    // The margin, and the stance/swing strips per leg under the curve: a gait diagram
    // from the contact flags.
    const plot = view.plot(replay, {
      note: replay ? ' · orange strips: swing, ' + legs.map((l) => l.id).join(' ') + ' top to bottom' : '',
      tick: (v) => fmt(v, 1),
      fromZero: true,
      under(g, geo, tx) {
        const t = replay.t;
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
      },
    });
    const offsets = [];
    if (replay) {
      let o = 0;
      for (let k = 0; k < nLegs; k++) { offsets.push(o); o += 12 * replay.frames_per_leg[k]; }
    }

    const TEXT_MS = 100;
    let lastText = -Infinity;
    function showSample(k, now) {
      support.visible = false; com.visible = false; // the live view's; a replay plots the margin
      transport.stats.index = k;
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
      view.showTime(replay, k);
    }

    // Toggles.
    $('show_frames').addEventListener('change', () => {
      const v = $('show_frames').checked;
      legParts.forEach((L) => L.axes.forEach((x) => { x.visible = v; }));
      bodyAxes.visible = v;
      invalidate();
    });
    $('show_trace').addEventListener('change', () => { traces.forEach((t) => { t.visible = $('show_trace').checked; }); invalidate(); });
    $('show_support').addEventListener('change', () => {
      supportWanted = $('show_support').checked;
      support.material.visible = supportWanted; com.material.visible = supportWanted; invalidate();
    });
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
    const reorbit = view.orbit(THREE, camera, renderer.domElement, target, reach * 2.4, invalidate, -2.3, 0.5);
    let followed = [followTarget[0], followTarget[1]];
    function follow() {
      if (!$('follow').checked || !followTarget) return;
      const dx = followTarget[0] - followed[0], dy = followTarget[1] - followed[1];
      if (dx === 0 && dy === 0) return;
      target.x += dx; target.y += dy;
      followed = [followTarget[0], followTarget[1]];
      reorbit();
    }

    let lastStateText = -Infinity; // the live readout's last text update, ms
    if (model.live && backend.live) await startLive();
    runLoop(transport, plot.resize, follow);
    view.markReady(api, scene, transport);

    // Live driving: held keys (and a gamepad's sticks) set the velocity, R/F and the
    // arrows step the body pose, 1–4 the gait, space stops. The command goes to the
    // server whenever it changes (the latest wins); every frame of the stream is drawn.
    async function startLive() {
      const info = await fetch('/api/live').then(view.okJson);
      const lim = info.limits;
      const inside = 0.999; // stay a hair inside each range: the server's check is in SI
      $('livebox').hidden = false;
      [...sliders, ...poseSliders].forEach((s) => { s.input.disabled = true; });
      $('pose_reset').disabled = true;
      $('livenote').textContent = 'Live: the gait engine drives the joints; the sliders are off.';
      const live = (api.live = { frames: 0, lastFrame: null, sent: 0, answered: 0, refused: null, keyAt: null, keyBody: null, latencies: [], times: [] });
      const held = new Set();
      const pose = { height_mm: 0, roll_deg: 0, pitch_deg: 0 };
      let gait = 'tripod';
      let pad = { forward: 0, lateral: 0, yaw: 0 };
      const clamp = (v, m) => Math.max(-m, Math.min(m, v));
      const scale = () => Number($('live_scale').value) / 100;
      function command() {
        const k = (c) => (held.has(c) ? 1 : 0);
        let f = clamp(k('KeyW') - k('KeyS') + pad.forward, 1), l = clamp(k('KeyA') - k('KeyD') + pad.lateral, 1);
        const y = clamp(k('KeyQ') - k('KeyE') + pad.yaw, 1);
        const n = Math.hypot(f, l);
        if (n > 1) { f /= n; l /= n; }
        const v = lim.max_speed_mm_s * scale() * inside;
        return {
          forward_mm_s: f * v, lateral_mm_s: l * v, yaw_deg_s: y * lim.max_yaw_deg_s * scale() * inside,
          height_mm: pose.height_mm, roll_deg: pose.roll_deg, pitch_deg: pose.pitch_deg, gait,
        };
      }
      const sender = view.latestOnly();
      let sentQuery = null;
      function send(force) {
        const c = command();
        const q = Object.entries(c).map(([k, v]) => k + '=' + encodeURIComponent(typeof v === 'number' ? String(Number(v.toFixed(6))) : v)).join('&');
        if (q === sentQuery && !force) return;
        sentQuery = q;
        live.sent += 1;
        sender.request(async () => {
          const r = await fetch('/api/live/command?' + q, { method: 'POST', headers: { 'X-Hexabot': 'live' } });
          live.answered += 1;
          const j = await r.json();
          live.refused = r.ok ? null : j.error.message;
          if (!r.ok) $('live_refusal').textContent = 'command refused: ' + j.error.message;
        });
      }
      function stop() {
        held.clear(); pad = { forward: 0, lateral: 0, yaw: 0 };
        sentQuery = null;
        sender.request(async () => {
          await fetch('/api/live/stop', { method: 'POST', headers: { 'X-Hexabot': 'live' } }).then(view.okJson);
        });
        sentQuery = Object.entries(command()).map(([k, v]) => k + '=' + encodeURIComponent(typeof v === 'number' ? String(Number(v.toFixed(6))) : v)).join('&');
      }
      const GAITS = ['tripod', 'ripple', 'wave', 'tetrapod'];
      const MOTION = ['KeyW', 'KeyS', 'KeyA', 'KeyD', 'KeyQ', 'KeyE'];
      const HEIGHT_STEP_MM = 2, TILT_STEP_DEG = 1;
      function step(what, by, max) { pose[what] = clamp(Math.round((pose[what] + by) * 1e6) / 1e6, max * inside); }
      function markKey() { // the delay from this key to the first changed pose
        if (live.keyAt === null && live.lastFrame) { live.keyAt = performance.now(); live.keyBody = JSON.stringify(live.lastFrame.state.body); }
      }
      window.addEventListener('keydown', (e) => {
        const c = e.code;
        if (MOTION.includes(c)) { if (!held.has(c)) { held.add(c); markKey(); } }
        else if (c === 'KeyR') step('height_mm', HEIGHT_STEP_MM, lim.max_height_mm);
        else if (c === 'KeyF') step('height_mm', -HEIGHT_STEP_MM, lim.max_height_mm);
        else if (c === 'ArrowUp') step('pitch_deg', TILT_STEP_DEG, lim.max_tilt_deg);
        else if (c === 'ArrowDown') step('pitch_deg', -TILT_STEP_DEG, lim.max_tilt_deg);
        else if (c === 'ArrowRight') step('roll_deg', TILT_STEP_DEG, lim.max_tilt_deg);
        else if (c === 'ArrowLeft') step('roll_deg', -TILT_STEP_DEG, lim.max_tilt_deg);
        else if (/^Digit[1-4]$/.test(c)) gait = GAITS[Number(c.slice(5)) - 1];
        else if (c === 'Space') { e.preventDefault(); stop(); return; }
        else return;
        e.preventDefault();
        send(false);
      });
      window.addEventListener('keyup', (e) => { if (held.delete(e.code)) send(false); });
      window.addEventListener('blur', () => { if (held.size) { held.clear(); send(false); } });
      $('live_scale').addEventListener('input', () => { $('live_scale_val').textContent = $('live_scale').value + ' %'; send(false); });

      // Gamepad (the standard mapping): sticks with a dead zone, buttons on their press.
      const DEAD = 0.15;
      const dz = (v) => (Math.abs(v) < DEAD ? 0 : (v - Math.sign(v) * DEAD) / (1 - DEAD));
      let buttonsBefore = [];
      function pollPad() {
        const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter(Boolean) : [];
        const gp = pads[0];
        if (!gp) { $('live_pad').textContent = 'none'; return; }
        $('live_pad').textContent = gp.id.slice(0, 24);
        const ax = (i) => dz(gp.axes[i] || 0);
        const next = { forward: -ax(1), lateral: -ax(0), yaw: -ax(2) };
        const pressed = gp.buttons.map((b) => b.pressed);
        const down = (i) => pressed[i] && !buttonsBefore[i];
        let changed = next.forward !== pad.forward || next.lateral !== pad.lateral || next.yaw !== pad.yaw;
        if ((next.forward || next.lateral || next.yaw) && !(pad.forward || pad.lateral || pad.yaw)) markKey();
        pad = next;
        for (let i = 0; i < 4; i++) if (down(i)) { gait = GAITS[i]; changed = true; }
        if (down(12)) { step('height_mm', HEIGHT_STEP_MM, lim.max_height_mm); changed = true; }
        if (down(13)) { step('height_mm', -HEIGHT_STEP_MM, lim.max_height_mm); changed = true; }
        if (down(14)) { step('roll_deg', -TILT_STEP_DEG, lim.max_tilt_deg); changed = true; }
        if (down(15)) { step('roll_deg', TILT_STEP_DEG, lim.max_tilt_deg); changed = true; }
        if (down(4)) { step('pitch_deg', -TILT_STEP_DEG, lim.max_tilt_deg); changed = true; }
        if (down(5)) { step('pitch_deg', TILT_STEP_DEG, lim.max_tilt_deg); changed = true; }
        buttonsBefore = pressed;
        if (down(9)) { stop(); return; }
        if (changed) send(false);
      }
      setInterval(pollPad, 20);

      // The stream: draw every frame, the text at most every TEXT_MS.
      const keys = ['forward_mm_s', 'lateral_mm_s', 'yaw_deg_s', 'height_mm', 'roll_deg', 'pitch_deg'];
      let lastLiveText = -Infinity;
      function liveText(f, now) {
        for (const k of keys) { $('lc_' + k).textContent = fmt(f.command[k], 1); $('lr_' + k).textContent = fmt(f.ramped[k], 1); }
        $('lc_gait').textContent = f.command.gait;
        $('lr_gait').textContent = f.gait + (f.pending_gait ? ' → ' + f.pending_gait + ' (waiting for six feet down)' : '');
        $('live_outcome').textContent = f.outcome;
        $('live_outcome').className = 'v ' + f.outcome;
        if (f.refusal) $('live_refusal').textContent = (f.outcome === 'halted' ? 'halted: ' : 'slowed: ') + f.refusal.message;
        else if (!live.refused) $('live_refusal').textContent = '';
        const t = live.times;
        const rate = t.length > 1 ? (1000 * (t.length - 1)) / (t[t.length - 1] - t[0]) : 0;
        live.rate = rate;
        $('live_rate').textContent = fmt(rate, 0) + ' /s';
        lastLiveText = now;
      }
      await new Promise((resolve, reject) => {
        const es = new EventSource('/api/live/stream');
        live.source = es;
        // Every event is counted as it arrives; the latest is parsed and drawn once per
        // animation frame (a busy page skips the ones it could not draw).
        let latest = null;
        es.onmessage = (ev) => {
          const now = performance.now();
          live.frames += 1;
          live.times.push(now);
          if (live.times.length > 101) live.times.shift();
          if (latest === null) requestAnimationFrame(drawLatest);
          latest = ev.data;
        };
        function drawLatest() {
          const now = performance.now();
          const f = JSON.parse(latest);
          latest = null;
          if (live.keyAt !== null && JSON.stringify(f.state.body) !== live.keyBody) {
            live.latencies.push(now - live.keyAt);
            live.keyAt = null;
          }
          live.lastFrame = f;
          api.lastState = f.state;
          showStateLive(f.state);
          if (now - lastLiveText >= TEXT_MS) liveText(f, now);
          resolve();
        }
        es.onerror = () => { $('error').textContent = 'error: the live stream was interrupted; retrying'; };
        setTimeout(() => reject(new Error('no frame from /api/live/stream within 10 s')), 10000);
      });
    }
    // A live frame: the drawing every time, the feet text like a replay's (throttled).
    function showStateLive(st) {
      const now = performance.now();
      invalidate();
      drawBody(st.body);
      st.legs.forEach((leg, k) => drawLeg(k, leg.frames.flat(), 0, leg.on_ground));
      legsDone();
      drawSupport(st.support, st.com);
      followTarget = st.body;
      if (now - lastStateText < TEXT_MS) return;
      lastStateText = now;
      readout(st.legs.map((l) => l.foot), st.legs.map((l) => l.on_ground), ['ground', 'air'], st.margin, st.body);
      setQ(st.legs.flatMap((l) => l.q));
    }
  }

  window.hexabotStart = start;
})();
