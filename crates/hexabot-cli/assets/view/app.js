// hexabot view: draws what hexabot's library computed. Nothing kinematic is computed
// here: frame poses, the foot, det J and the singular loci come from the server's JSON
// API (/api/model, /api/fk, /api/replay) or, in an exported file, from data the library
// precomputed. Lengths are in the model's length_unit, angles in rad, time in s.
(function () {
  'use strict';

  async function okJson(r) {
    const j = await r.json();
    if (!r.ok) throw new Error(j.error ? j.error.message : 'HTTP ' + r.status);
    return j;
  }

  // The served page: live FK through the API.
  function serverBackend() {
    return {
      live: true,
      model: () => fetch('/api/model').then(okJson),
      replay: () => fetch('/api/replay').then(okJson),
      fk: (q) => fetch('/api/fk?q=' + q.map((v) => String(v)).join(',')).then(okJson),
    };
  }

  // An exported file: the replay only, precomputed.
  function embeddedBackend(data) {
    return { live: false, model: async () => data.model, replay: async () => data.replay, fk: null };
  }

  const $ = (id) => document.getElementById(id);
  const fmt = (v, d) => (v === null || v === undefined ? '–' : Number(v).toFixed(d));

  // A small orbit control: drag to orbit about the target (z up), right/shift-drag to
  // pan, wheel to zoom.
  function orbit(THREE, camera, dom, target, radius, changed) {
    const s = { theta: -2.2, phi: 0.45, radius };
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
  }

  async function start(THREE, backend) {
    const api = (window.hexabot = { ready: false, error: null, fkCount: 0, lastFk: null });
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
    const nFrames = model.frames.length;
    const lenDigits = lu === 'm' ? 6 : 3; // micrometres either way

    $('title').textContent = 'hexabot view: ' + model.name;
    $('source').textContent = 'leg: ' + model.source + (replay ? ' · replay: ' + replay.source + ' (' +
      (replay.samples_in_file > replay.t.length ? replay.t.length + ' of ' : '') + replay.samples_in_file + ' samples)' : '');
    $('footer').textContent = 'three.js ' + model.three_version + ' (vendored) · lengths in ' + lu + ', angles in rad';

    // Scene, camera, lights.
    const host = $('view');
    const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: false });
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    host.appendChild(renderer.domElement);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xeef1f5);
    const camera = new THREE.PerspectiveCamera(45, 1, reach * 0.01, reach * 50);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(reach, -reach, 2 * reach);
    scene.add(sun);

    // Pose of frame i of a sample: 12 numbers, origin then rotation rows (frame 0).
    const matrixOf = (p, o) => new THREE.Matrix4().set(
      p[o + 3], p[o + 4], p[o + 5], p[o + 0],
      p[o + 6], p[o + 7], p[o + 8], p[o + 1],
      p[o + 9], p[o + 10], p[o + 11], p[o + 2],
      0, 0, 0, 1);

    // The leg: base plate, a link from each frame origin to the next, a joint at each
    // joint frame (a short cylinder along its z axis), the foot, and DH frame axes. A
    // multibody replay draws the simulated leg (q_dyn) so, and the kinematic reference
    // (q) as a translucent ghost without axes.
    const baseColor = new THREE.Color(0x4a7bb7), hotColor = new THREE.Color(0xd62728);
    const jointMat = new THREE.MeshLambertMaterial({ color: 0x333a44 });
    const footMat = new THREE.MeshLambertMaterial({ color: 0x222222 });
    const rLink = reach * 0.018;
    const base = new THREE.Mesh(new THREE.BoxGeometry(reach * 0.25, reach * 0.25, reach * 0.02), jointMat);
    base.position.z = -reach * 0.01;
    scene.add(base);
    const unitCyl = new THREE.CylinderGeometry(1, 1, 1, 20);
    const yAxis = new THREE.Vector3(0, 1, 0), a = new THREE.Vector3(), b = new THREE.Vector3(), d = new THREE.Vector3();
    function makeLeg(ghost) {
      const translucent = (color) => new THREE.MeshLambertMaterial({ color, transparent: true, opacity: 0.3, depthWrite: false });
      const linkMat = ghost ? translucent(0x8a94a3) : new THREE.MeshLambertMaterial({ color: baseColor.clone() });
      const jMat = ghost ? translucent(0x5a6270) : jointMat;
      const fMat = ghost ? jMat : footMat;
      const links = [], joints = [];
      for (let i = 0; i < nFrames; i++) {
        const link = new THREE.Mesh(unitCyl, linkMat);
        scene.add(link); links.push(link);
        const kind = model.frames[i].joint;
        let j;
        if (kind === 'revolute') {
          j = new THREE.Mesh(new THREE.CylinderGeometry(rLink * 1.9, rLink * 1.9, rLink * 3.2, 24), jMat);
          j.geometry.rotateX(Math.PI / 2); // cylinder along the frame's z axis (the joint axis)
        } else if (kind === 'prismatic') {
          j = new THREE.Mesh(new THREE.BoxGeometry(rLink * 3, rLink * 3, rLink * 5), jMat);
        } else {
          j = new THREE.Mesh(new THREE.SphereGeometry(rLink * (i === nFrames - 1 ? 1.8 : 1.2), 20, 14), i === nFrames - 1 ? fMat : jMat);
        }
        j.matrixAutoUpdate = false;
        scene.add(j); joints.push(j);
      }
      // Draw the frame poses p (12 numbers per frame); the ghost is drawn after the leg.
      if (ghost) [...links, ...joints].forEach((m) => { m.renderOrder = 1; });
      let visible = true;
      return {
        links, joints, linkMat,
        setVisible(v) { visible = v; links.forEach((m) => { m.visible = v; }); joints.forEach((m) => { m.visible = v; }); },
        draw(p) {
          a.set(0, 0, 0);
          for (let i = 0; i < nFrames; i++) {
            const o = 12 * i;
            b.set(p[o], p[o + 1], p[o + 2]);
            d.subVectors(b, a);
            const len = d.length();
            const link = links[i];
            link.visible = visible && len > reach * 1e-6;
            if (len > reach * 1e-6) {
              link.position.addVectors(a, b).multiplyScalar(0.5);
              link.quaternion.setFromUnitVectors(yAxis, d.divideScalar(len));
              link.scale.set(rLink, len, rLink);
            }
            joints[i].matrix.copy(matrixOf(p, o));
            a.copy(b);
          }
        },
      };
    }
    const leg = makeLeg(false);
    const dyn = replay && replay.dynamics ? replay.dynamics : null;
    const ghost = dyn ? makeLeg(true) : null;
    const axes = [];
    for (let i = 0; i < nFrames; i++) {
      const ax = new THREE.AxesHelper(reach * 0.12);
      // Drawn over the links: a DH x axis runs along the next link and would be hidden.
      ax.material.depthTest = false; ax.renderOrder = 2;
      ax.matrixAutoUpdate = false; ax.visible = false;
      scene.add(ax); axes.push(ax);
    }
    const axes0 = new THREE.AxesHelper(reach * 0.15);
    axes0.material.depthTest = false; axes0.renderOrder = 2;
    axes0.visible = false;
    scene.add(axes0);

    // Draw only when something changed: an idle page costs no CPU.
    let dirty = true;
    const invalidate = () => { dirty = true; };

    function drawPose(p, nearness) {
      invalidate();
      leg.draw(p);
      for (let i = 0; i < nFrames; i++) axes[i].matrix.copy(leg.joints[i].matrix);
      leg.linkMat.color.copy(baseColor).lerp(hotColor, Math.max(0, Math.min(1, nearness)));
    }
    // The ghost: shown while a multibody replay is shown, hidden in live mode.
    function drawGhost(p) {
      if (!ghost) return;
      ghost.setVisible($('show_ghost').checked);
      if (p) ghost.draw(p); else ghost.setVisible(false);
    }

    // Readout of one configuration.
    function readout(foot, det, loci, nearness, distances) {
      $('foot_x').textContent = fmt(foot[0], lenDigits) + ' ' + lu;
      $('foot_y').textContent = fmt(foot[1], lenDigits) + ' ' + lu;
      $('foot_z').textContent = fmt(foot[2], lenDigits) + ' ' + lu;
      $('det').textContent = det === null || det === undefined ? '–' : Number(det).toExponential(4) + ' ' + model.det_unit.replace('^3', '³');
      $('loci').textContent = loci.length ? loci.join(', ') : 'none near';
      $('loci').className = 'v' + (loci.length ? ' near' : '');
      $('barmark').style.left = 'calc(' + (100 * nearness).toFixed(1) + '% - 1px)';
      $('distances').textContent = distances || '';
      const el = $('foot_x');
      el.dataset.foot = JSON.stringify(foot);
    }

    // A multibody replay's extra readout at sample k: the torques, the foot tracking
    // error and the reference (ghost) foot; '–' in live mode (k null).
    const lastOf = (p) => { const o = 12 * (nFrames - 1); return [p[o], p[o + 1], p[o + 2]]; };
    if (dyn) {
      $('dynread').hidden = false;
      $('dynnote').hidden = false;
      $('ghostbox').hidden = false;
      model.joints.forEach((jn, j) => {
        const tr = document.createElement('tr');
        tr.innerHTML = '<td>τ' + (j + 1) + ' ' + jn.name + '</td><td class="v" id="tau' + (j + 1) + '"></td>';
        $('dynread').insertBefore(tr, $('foot_error_row'));
      });
    }
    function dynReadout(k) {
      if (!dyn) return;
      model.joints.forEach((jn, j) => {
        $('tau' + (j + 1)).textContent = k === null || !dyn.tau ? '–' : fmt(dyn.tau[k][j], 4) + ' ' + dyn.tau_units[j];
      });
      $('foot_error').textContent = k === null || !dyn.foot_error ? '–' : fmt(dyn.foot_error[k], lenDigits) + ' ' + dyn.foot_error_unit;
      const ref = k === null ? null : lastOf(replay.poses[k]);
      $('ref_foot').textContent = ref ? ref.map((v) => fmt(v, lenDigits)).join(', ') + ' ' + lu : '–';
      $('ref_foot').dataset.foot = ref ? JSON.stringify(ref) : '';
    }

    // Ground grid under the lowest foot position shown, in frame 0's x–y plane.
    // Cells of a round size (1, 2 or 5 × 10^k in the length unit), 24 of them across.
    const cell = (() => {
      const raw = (2.4 * reach) / 24, p = Math.pow(10, Math.floor(Math.log10(raw)));
      return [1, 2, 5, 10].map((m) => m * p).find((c) => c >= raw);
    })();
    const grid = new THREE.GridHelper(cell * 24, 24, 0x99a3b0, 0xc9d0d8);
    grid.rotation.x = Math.PI / 2;
    scene.add(grid);

    // Sliders: one per joint, within its limits (or ±π when the file gives none).
    const sliders = model.joints.map((jn, k) => {
      const box = document.createElement('div');
      box.className = 'joint';
      // A step of 0.001 rad (0.1 % of the range for prismatic joints), and ends on whole
      // steps inside the range, so that 0 and other round values are reachable exactly.
      const step = jn.kind === 'prismatic' ? Number(((jn.range[1] - jn.range[0]) / 1000).toPrecision(1)) : 0.001;
      const lo = Number((Math.ceil(jn.range[0] / step - 1e-9) * step).toFixed(6));
      const hi = Number((Math.floor(jn.range[1] / step + 1e-9) * step).toFixed(6));
      box.innerHTML = '<label><span>q' + (k + 1) + ' ' + jn.name + '</span><span class="val"></span></label>' +
        '<input type="range" min="' + lo + '" max="' + hi + '" step="' + step + '" value="' + jn.q0 + '" id="q' + (k + 1) + '">' +
        '<div class="lim"><span>' + fmt(jn.range[0], 3) + '</span><span>' + (jn.range_from_limits ? 'limits' : 'no limits in file') + '</span><span>' + fmt(jn.range[1], 3) + '</span></div>';
      $('sliders').appendChild(box);
      const input = box.querySelector('input');
      const val = box.querySelector('.val');
      const show = (v) => {
        val.textContent = jn.unit === 'rad' ? fmt(v, 3) + ' rad (' + fmt((v * 180) / Math.PI, 1) + '°)' : fmt(v, jn.unit === 'm' ? 4 : 1) + ' ' + jn.unit;
      };
      show(jn.q0);
      return { input, show };
    });

    // Live FK: the latest slider values go to /api/fk; one request in flight at a time.
    let inflight = false, pending = null;
    async function requestFk(q) {
      if (inflight) { pending = q; return; }
      inflight = true;
      try {
        const r = await backend.fk(q);
        api.fkCount += 1;
        api.lastFk = r;
        if (mode === 'live') {
          drawPose(r.frames.flatMap((f) => [...f.origin, ...f.rotation[0], ...f.rotation[1], ...f.rotation[2]]), r.nearness);
          drawGhost(null);
          dynReadout(null);
          const dist = r.singularity.distances.map((x) => x.locus + ': ' + fmt(x.distance, 4) + ' ' + x.distance_unit).join(' · ');
          readout(r.foot, r.det, r.singularity.loci, r.nearness, dist);
          $('foot_x').dataset.q = JSON.stringify(r.q);
        }
        $('error').textContent = '';
      } catch (e) {
        $('error').textContent = 'error: ' + e.message;
      } finally {
        inflight = false;
        if (pending) { const p = pending; pending = null; requestFk(p); }
      }
    }
    let mode = replay ? 'replay' : 'live';
    sliders.forEach((s) => s.input.addEventListener('input', () => {
      s.show(Number(s.input.value));
      if (!backend.live) return;
      pause();
      mode = 'live';
      requestFk(sliders.map((x) => Number(x.input.value)));
    }));
    if (!backend.live) {
      sliders.forEach((s) => { s.input.disabled = true; });
      $('livenote').textContent = 'Exported replay: the sliders follow it. Run `hexabot view` to move the joints live.';
    }

    // Replay: timeline, play/pause, speed, foot trace, det J (or margin) plot with a cursor.
    let index = 0, playing = false, playT = 0, lastWall = 0;
    const stats = (api.replay = { n: 0, index: 0, playing: false, ended: false, frames: 0, wallMs: 0, fps: null });
    let trace = null;
    let lowestZ = Infinity;
    if (replay) {
      const n = replay.t.length;
      stats.n = n;
      $('replaybox').hidden = false;
      $('timeline').max = String(n - 1);
      // The foot's trace (~1500 points: smooth, cheap to draw); a multibody replay's
      // reference foot traced in grey beside the simulated one.
      const stride = Math.max(1, Math.floor(n / 1500));
      const traceOf = (poses, color) => {
        const pts = [];
        for (let k = 0; k < n; k += stride) {
          const f = lastOf(poses[k]);
          pts.push(new THREE.Vector3(f[0], f[1], f[2]));
          lowestZ = Math.min(lowestZ, f[2]);
        }
        const fl = lastOf(poses[n - 1]);
        pts.push(new THREE.Vector3(fl[0], fl[1], fl[2]));
        const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), new THREE.LineBasicMaterial({ color }));
        scene.add(line);
        return line;
      };
      trace = [traceOf(dyn ? dyn.poses : replay.poses, 0xe67e22)];
      if (dyn) trace.push(traceOf(replay.poses, 0x8a94a3));
      if (replay.summary) {
        $('summarybox').hidden = false;
        $('summary').textContent = JSON.stringify(replay.summary, null, 2);
      }
    }
    const plot = makePlot();

    // Show sample k: the 3D pose and the plot cursor every time; the panel's text (sliders,
    // readout, time) at most every TEXT_MS while playing, since re-laying out text each
    // frame costs more than drawing the leg.
    const TEXT_MS = 100;
    let lastText = -Infinity;
    function showSample(k, now) {
      index = k;
      stats.index = k;
      // The leg shown: the simulated one of a multibody replay, else q.
      const shown = dyn || replay;
      const p = shown.poses[k];
      drawPose(p, shown.nearness[k]);
      drawGhost(dyn ? replay.poses[k] : null);
      plot.cursor(replay.t[k]);
      if (now !== undefined && now - lastText < TEXT_MS) return;
      lastText = now === undefined ? -Infinity : now;
      const loci = shown.loci[k] ? shown.loci[k].split(',') : [];
      readout(lastOf(p), shown.det[k], loci, shown.nearness[k], '');
      dynReadout(k);
      shown.q[k].forEach((v, j) => { sliders[j].input.value = String(v); sliders[j].show(v); });
      $('timeline').value = String(k);
      $('tlabel').textContent = 't = ' + fmt(replay.t[k], 3) + ' / ' + fmt(replay.t[replay.t.length - 1], 3) + ' s';
    }
    function indexAt(t) { // last sample with t_k <= t (binary search; t is non-decreasing)
      let lo = 0, hi = replay.t.length - 1;
      while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (replay.t[mid] <= t) lo = mid; else hi = mid - 1; }
      return lo;
    }
    function play() {
      if (!replay) return;
      mode = 'replay';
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
      const geo = { x0: 60, x1: 0, y0: 0, y1: 14, dpr: 1 };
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
        geo.dpr = dpr; geo.x1 = w - 10; geo.y0 = h - 18;
        g.fillStyle = '#fff'; g.fillRect(0, 0, w, h);
        let lo = Infinity, hi = -Infinity;
        for (const v of vals) if (v !== null) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
        if (!(hi > lo)) { lo = (Number.isFinite(lo) ? lo : 0) - 1; hi = (Number.isFinite(hi) ? hi : 0) + 1; }
        const ty = (v) => geo.y0 - ((v - lo) / (hi - lo)) * (geo.y0 - geo.y1);
        g.strokeStyle = '#ccd'; g.lineWidth = 1;
        g.strokeRect(geo.x0, geo.y1, geo.x1 - geo.x0, geo.y0 - geo.y1);
        if (lo < 0 && hi > 0) { g.beginPath(); g.moveTo(geo.x0, ty(0)); g.lineTo(geo.x1, ty(0)); g.stroke(); }
        g.strokeStyle = '#2c6fbb'; g.lineWidth = 1.5; g.beginPath();
        let started = false;
        const stride = Math.max(1, Math.floor(vals.length / (2 * Math.max(1, geo.x1 - geo.x0))));
        for (let k = 0; k < vals.length; k += stride) {
          if (vals[k] === null) { started = false; continue; }
          if (!started) { g.moveTo(tx(t[k]), ty(vals[k])); started = true; } else g.lineTo(tx(t[k]), ty(vals[k]));
        }
        g.stroke();
        g.fillStyle = '#445'; g.font = '10px system-ui, sans-serif';
        g.fillText(ser.name + (ser.unit ? ' [' + ser.unit + ']' : '') + '  (' + ser.from + ')', geo.x0 + 4, 10);
        g.fillText(Number(hi).toExponential(2), 2, geo.y1 + 8);
        g.fillText(Number(lo).toExponential(2), 2, geo.y0);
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
      axes.forEach((x) => { x.visible = v; });
      axes0.visible = v;
      invalidate();
    });
    $('show_trace').addEventListener('change', () => { if (trace) trace.forEach((l) => { l.visible = $('show_trace').checked; }); invalidate(); });
    $('show_ghost').addEventListener('change', () => {
      if (ghost) ghost.setVisible($('show_ghost').checked && mode === 'replay');
      invalidate();
    });
    $('show_grid').addEventListener('change', () => { grid.visible = $('show_grid').checked; invalidate(); });

    // First configuration: the replay's first sample, or live FK of the start values.
    let groundZ;
    if (replay) {
      showSample(0);
      groundZ = lowestZ;
    } else {
      const r = await backend.fk(model.joints.map((j) => j.q0));
      api.fkCount += 1;
      api.lastFk = r;
      mode = 'live';
      pending = null;
      drawPose(r.frames.flatMap((f) => [...f.origin, ...f.rotation[0], ...f.rotation[1], ...f.rotation[2]]), r.nearness);
      readout(r.foot, r.det, r.singularity.loci, r.nearness, '');
      $('foot_x').dataset.q = JSON.stringify(r.q);
      groundZ = r.foot[2];
    }
    grid.position.z = Math.min(groundZ, 0);
    const target = new THREE.Vector3(reach * 0.35, 0, grid.position.z * 0.5);
    orbit(THREE, camera, renderer.domElement, target, reach * 2.0, invalidate);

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

    // The render loop: advance the replay by wall time × speed, draw.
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
        renderer.render(scene, camera);
        dirty = false;
      }
      requestAnimationFrame(frame);
    }
    renderer.render(scene, camera);
    requestAnimationFrame(frame);
    api.scene = scene; // for inspection from the browser's console and tests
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
