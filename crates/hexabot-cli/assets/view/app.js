// hexabot view: draws what hexabot's library computed. Nothing kinematic is computed
// here: frame poses, the foot, det J and the singular loci come from the server's JSON
// API (/api/model, /api/fk, /api/replay) or, in an exported file, from data the library
// precomputed. Lengths are in the model's length_unit, angles in rad, time in s. The
// scene, camera, grid, sliders, transport and plot are common.js's (shared with robot.js).
(function () {
  'use strict';

  // The served page (`embedded` null): live FK through the API. An exported file: the
  // replay only, precomputed.
  function backendOf(view, embedded) {
    if (embedded) return { live: false, model: async () => embedded.model, replay: async () => embedded.replay, fk: null };
    return {
      live: true,
      model: () => fetch('/api/model').then(view.okJson),
      replay: () => fetch('/api/replay').then(view.okJson),
      fk: (q) => fetch('/api/fk?q=' + q.map((v) => String(v)).join(',')).then(view.okJson),
    };
  }

  function start(THREE, view, embedded) {
    const api = { ready: false, error: null, fkCount: 0, lastFk: null };
    const backend = backendOf(view, embedded);
    return view.startPage(api, backend, (model, replay) => run(THREE, view, backend, api, model, replay));
  }

  async function run(THREE, view, backend, api, model, replay) {
    const { $, fmt } = view;
    const lu = model.length_unit;
    const reach = model.reach;
    const nFrames = model.frames.length;
    const lenDigits = lu === 'm' ? 6 : 3; // micrometres either way
    view.header(model, replay, 'hexabot view: ' + model.name, 'leg: ');

    const { renderer, scene, camera, invalidate, run: runLoop } = view.makeScene(THREE, $('view'), reach, { far: 50, sunHeight: 2 });
    const matrixOf = (p, o) => view.poseMatrix(THREE, p, o);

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
      // The ghost is drawn after the leg.
      if (ghost) [...links, ...joints].forEach((m) => { m.renderOrder = 1; });
      let visible = true;
      return {
        joints, linkMat,
        setVisible(v) { visible = v; links.forEach((m) => { m.visible = v; }); joints.forEach((m) => { m.visible = v; }); },
        // Draw the frame poses p (12 numbers per frame).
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
    const axes = model.frames.map(() => view.overlayAxes(THREE, scene, reach * 0.12));
    const axes0 = view.overlayAxes(THREE, scene, reach * 0.15);

    function drawPose(p, nearness) {
      invalidate();
      leg.draw(p);
      for (let i = 0; i < nFrames; i++) axes[i].matrix.copy(leg.joints[i].matrix);
      leg.linkMat.color.copy(baseColor).lerp(hotColor, Math.max(0, Math.min(1, nearness)));
    }
    // The ghost: shown with a multibody replay's sample p, hidden in live mode (p null).
    function drawGhost(p) {
      if (!ghost) return;
      ghost.setVisible(Boolean(p) && $('show_ghost').checked);
      if (p) ghost.draw(p);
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
      $('foot_x').dataset.foot = JSON.stringify(foot);
    }

    // A multibody replay's extra readout at sample k: the torques, the foot tracking
    // error and the reference (ghost) foot; '–' in live mode (k null).
    const lastOf = (p) => { const o = 12 * (nFrames - 1); return [p[o], p[o + 1], p[o + 2]]; };
    if (dyn) {
      $('dynread').hidden = false;
      $('dynnote').hidden = false;
      $('ghostbox').hidden = false;
      model.joints.forEach((jn, j) => {
        const tr = view.el('tr', {}, view.el('td', {}, 'τ' + (j + 1) + ' ' + jn.name), view.el('td', { class: 'v', id: 'tau' + (j + 1) }));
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

    // Ground grid under the lowest foot position shown, in frame 0's x–y plane, 24
    // cells across.
    const { grid } = view.groundGrid(THREE, scene, (2.4 * reach) / 24, 24);

    // Sliders: one per joint, within its limits (or ±π when the file gives none).
    const sliders = model.joints.map((jn, k) => view.jointSlider($('sliders'), jn, 'q' + (k + 1), 'q' + (k + 1) + ' ' + jn.name));

    // Live FK: the latest slider values go to /api/fk; one request in flight at a time.
    const live = view.latestOnly();
    function showFk(r, distances) {
      drawPose(r.frames.flatMap((f) => [...f.origin, ...f.rotation[0], ...f.rotation[1], ...f.rotation[2]]), r.nearness);
      drawGhost(null);
      dynReadout(null);
      readout(r.foot, r.det, r.singularity.loci, r.nearness, distances);
      $('foot_x').dataset.q = JSON.stringify(r.q);
    }
    async function fk(q) {
      const r = await backend.fk(q);
      api.fkCount += 1;
      api.lastFk = r;
      return r;
    }
    let mode = replay ? 'replay' : 'live';
    sliders.forEach((s) => s.input.addEventListener('input', () => {
      s.show(Number(s.input.value));
      if (!backend.live) return;
      transport.pause();
      mode = 'live';
      const q = sliders.map((x) => Number(x.input.value));
      live.request(async () => {
        const r = await fk(q);
        if (mode === 'live') showFk(r, r.singularity.distances.map((x) => x.locus + ': ' + fmt(x.distance, 4) + ' ' + x.distance_unit).join(' · '));
      });
    }));
    if (!backend.live) {
      sliders.forEach((s) => { s.input.disabled = true; });
      $('livenote').textContent = 'Exported replay: the sliders follow it. Run `hexabot view` to move the joints live.';
    }

    // Replay: timeline, play/pause, speed, foot trace, det J (or margin) plot with a cursor.
    const transport = view.player(replay, api, showSample, () => { mode = 'replay'; });
    const trace = [];
    let lowestZ = Infinity;
    if (replay) {
      // The foot's trace; a multibody replay's reference foot traced in grey beside it.
      const n = replay.t.length;
      const footAt = (poses) => (k) => { const f = lastOf(poses[k]); lowestZ = Math.min(lowestZ, f[2]); return f; };
      trace.push(view.traceLine(THREE, scene, n, footAt(dyn ? dyn.poses : replay.poses), 0xe67e22));
      if (dyn) trace.push(view.traceLine(THREE, scene, n, footAt(replay.poses), 0x8a94a3));
    }
    const plot = view.plot(replay, { tick: (v) => Number(v).toExponential(2) });

    // Show sample k: the 3D pose and the plot cursor every time; the panel's text (sliders,
    // readout, time) at most every TEXT_MS while playing, since re-laying out text each
    // frame costs more than drawing the leg.
    const TEXT_MS = 100;
    let lastText = -Infinity;
    function showSample(k, now) {
      transport.stats.index = k;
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
      view.showTime(replay, k);
    }

    // Toggles.
    $('show_frames').addEventListener('change', () => {
      const v = $('show_frames').checked;
      axes.forEach((x) => { x.visible = v; });
      axes0.visible = v;
      invalidate();
    });
    $('show_trace').addEventListener('change', () => { trace.forEach((l) => { l.visible = $('show_trace').checked; }); invalidate(); });
    $('show_grid').addEventListener('change', () => { grid.visible = $('show_grid').checked; invalidate(); });
    $('show_ghost').addEventListener('change', () => {
      if (ghost) ghost.setVisible($('show_ghost').checked && mode === 'replay');
      invalidate();
    });

    // First configuration: the replay's first sample, or live FK of the start values.
    let groundZ;
    if (replay) {
      showSample(0);
      groundZ = lowestZ;
    } else {
      const r = await fk(model.joints.map((j) => j.q0));
      showFk(r, '');
      groundZ = r.foot[2];
    }
    grid.position.z = Math.min(groundZ, 0);
    const target = new THREE.Vector3(reach * 0.35, 0, grid.position.z * 0.5);
    view.orbit(THREE, camera, renderer.domElement, target, reach * 2.0, invalidate, -2.2, 0.45);

    runLoop(transport, plot.resize);
    view.markReady(api, scene, transport);
  }

  window.hexabotStart = start;
})();
