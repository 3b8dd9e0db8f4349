// The 3D replay of a simulated run (atsg sim): the cell, both arms and the parts, posed from sim.json's recording.
// Built when its tab first opens. Kinematics (bodies, hinges, tracks) are three.js objects, so the state at a
// time is known without WebGL; drawing needs WebGL and says so where there is none.
(() => {
  'use strict';
  const source = document.getElementById('atsg-replay');
  if (!source) return;
  const $ = (s) => document.querySelector(s);
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
  let api = null;
  const open = () => { if (!api) api = build(JSON.parse(source.textContent)); api.resize(); return api; };
  window.atsgReplay = {
    open,
    setTime: (t) => open().apply(t),
    state: () => open().state(),
    end: () => open().end,
  };
  document.addEventListener('atsg:tab', (ev) => { if (ev.detail === 'replay') open(); else if (api) api.stop(); });

  // the index of the last of `n` samples (times at `at(k)`) not after `t`, or -1
  function before(n, at, t) {
    let lo = 0, hi = n - 1, k = -1;
    while (lo <= hi) { const mid = (lo + hi) >> 1; if (at(mid) <= t) { k = mid; lo = mid + 1; } else hi = mid - 1; }
    return k;
  }

  function build(R) {
    const T = window.THREE, S = R.scene;
    const world = new T.Group();
    const bodies = [], joints = [], frees = {}, sites = {}, tools = {};
    const bodyFrame = (i) => (i < 0 ? world : bodies[i]);  // -1: the world
    for (const b of S.bodies) {
      const outer = new T.Group();
      outer.position.fromArray(b.pos);
      outer.quaternion.set(b.quat[1], b.quat[2], b.quat[3], b.quat[0]);
      let inner = outer;
      if (b.joint && b.joint !== 'free') {
        const pivot = new T.Group(), back = new T.Group();
        pivot.position.fromArray(b.joint.at);
        back.position.fromArray(b.joint.at).negate();
        outer.add(pivot); pivot.add(back); inner = back;
        const n = b.joint.name, cut = n.lastIndexOf('/j');
        joints.push({ pivot, axis: new T.Vector3().fromArray(b.joint.axis), arm: n.slice(0, cut), j: +n.slice(cut + 2) - 1 });
      }
      if (b.joint === 'free') frees[b.name.replace(/^part\//, '')] = outer;
      bodyFrame(b.parent).add(outer);
      bodies.push(inner);
    }
    const materials = new Map();
    const material = (rgba) => {
      const key = rgba.join();
      if (!materials.has(key)) materials.set(key, new T.MeshLambertMaterial({ color: new T.Color(rgba[0], rgba[1], rgba[2]),
        transparent: rgba[3] < 1, opacity: rgba[3] }));
      return materials.get(key);
    };
    const meshes = S.meshes.map((m) => {
      const g = new T.BufferGeometry();
      const v = [];
      for (const f of m.faces) v.push(m.vertices[3 * f], m.vertices[3 * f + 1], m.vertices[3 * f + 2]);
      g.setAttribute('position', new T.Float32BufferAttribute(v, 3));
      g.computeVertexNormals();  // faces unshared: flat shading, as a hull should look
      return g;
    });
    const upright = (g) => g.rotateX(Math.PI / 2);  // three.js builds these along y, MuJoCo along z
    for (const g of S.geoms) {
      if (g.rgba[3] <= 0) continue;
      const s = g.size;
      const shape = g.kind === 'box' ? new T.BoxGeometry(2 * s[0], 2 * s[1], 2 * s[2])
        : g.kind === 'sphere' ? new T.SphereGeometry(s[0], 20, 14)
          : g.kind === 'ellipsoid' ? new T.SphereGeometry(1, 20, 14).scale(s[0], s[1], s[2])
            : g.kind === 'capsule' ? upright(new T.CapsuleGeometry(s[0], 2 * s[1], 6, 16))
              : g.kind === 'cylinder' ? upright(new T.CylinderGeometry(s[0], s[0], 2 * s[1], 20))
                : meshes[g.mesh];
      const mesh = new T.Mesh(shape, material(g.rgba));
      mesh.position.fromArray(g.pos);
      mesh.quaternion.set(g.quat[1], g.quat[2], g.quat[3], g.quat[0]);
      bodyFrame(g.body).add(mesh);
      const m = /^(.+)\/tool\/([^/]+)\//.exec(g.name);
      if (m) ((tools[m[1]] || (tools[m[1]] = {}))[m[2]] || (tools[m[1]][m[2]] = [])).push(mesh);
    }
    for (const s of S.sites) {
      const o = new T.Group();
      o.position.fromArray(s.pos);
      bodyFrame(s.body).add(o);
      sites[s.name] = o;
    }
    const times = R.times, end = Math.max(times[times.length - 1] || 0, R.metrics.executed_makespan || 0);
    const arms = Object.keys(R.q);
    const toolAt = (arm, t) => { const line = R.tools[arm] || [[0, '']]; const k = before(line.length, (i) => line[i][0], t); return line[Math.max(k, 0)][1]; };
    const q0 = new T.Quaternion(), q1 = new T.Quaternion();
    let t = 0;

    function pose(time) {
      t = Math.max(0, Math.min(end, time));
      const k = Math.max(0, before(times.length, (i) => times[i], t)), k1 = Math.min(k + 1, times.length - 1);
      const f = k1 > k ? Math.min(1, (t - times[k]) / (times[k1] - times[k])) : 0;
      for (const jt of joints) {
        const q = R.q[jt.arm];
        const a = q[6 * k + jt.j], b = q[6 * k1 + jt.j];
        jt.pivot.quaternion.setFromAxisAngle(jt.axis, a + (b - a) * f);
      }
      for (const [slot, p] of Object.entries(R.parts)) {
        const o = frees[slot], tr = p.track, n = tr.length / 8;
        if (!o || !n) continue;
        const i = Math.max(0, before(n, (r) => tr[8 * r], t)), i1 = Math.min(i + 1, n - 1);
        const g = i1 > i && t > tr[8 * i] ? Math.min(1, (t - tr[8 * i]) / (tr[8 * i1] - tr[8 * i])) : 0;
        const a = 8 * i, b = 8 * i1;
        o.position.set(tr[a + 1] + (tr[b + 1] - tr[a + 1]) * g, tr[a + 2] + (tr[b + 2] - tr[a + 2]) * g, tr[a + 3] + (tr[b + 3] - tr[a + 3]) * g);
        q0.set(tr[a + 5], tr[a + 6], tr[a + 7], tr[a + 4]); q1.set(tr[b + 5], tr[b + 6], tr[b + 7], tr[b + 4]);
        o.quaternion.slerpQuaternions(q0, q1, g);
      }
      for (const arm of Object.keys(tools)) {
        const on = toolAt(arm, t);
        for (const [tool, list] of Object.entries(tools[arm])) for (const m of list) m.visible = tool === on;
      }
      world.updateMatrixWorld(true);
    }
    const slotOf = {};  // a primitive names the ATSG's instance: show the slot it went to
    for (const [slot, p] of Object.entries(R.parts)) slotOf[p.instance] = slot;
    const doing = (arm) => {
      const rows = R.executed[arm] || [];
      const k = before(rows.length, (i) => rows[i][0], t);
      const e = k >= 0 && t < rows[k][1] ? rows[k] : null;
      return e ? `${e[2]}${e[3] ? ' \u00b7 ' + e[3] : ''}${e[4] ? ' \u00b7 ' + (slotOf[e[4]] || e[4]) : ''}` : 'idle';
    };
    // The plan's time at executed time `time`, for the Gantt chart and the graph: the scheduled span of
    // the primitive that started last, mapped onto its executed span (after its end, time runs on).
    function planTime(time) {
      let last = null;
      for (const arm of arms) {
        const rows = R.executed[arm] || [];
        const k = before(rows.length, (i) => rows[i][0], time);
        if (k >= 0 && (!last || rows[k][0] > last[0])) last = rows[k];
      }
      if (!last) return time;
      const [e0, e1, , , , s0, s1] = last;
      return time >= e1 ? s1 + (time - e1) : s0 + (time - e0) / Math.max(e1 - e0, 1e-9) * (s1 - s0);
    }
    const joins = R.events.filter((e) => e[1] === 'join');
    const joined = () => joins.filter((e) => e[0] <= t).length;
    function state() {
      const tcp = {}, parts = {}, now = {};
      const v = new T.Vector3(), q = new T.Quaternion();
      for (const arm of arms) {
        const site = sites[`${arm}/tcp/${toolAt(arm, t)}`];
        tcp[arm] = site ? site.getWorldPosition(v).toArray() : null;
        now[arm] = doing(arm);
      }
      for (const [slot, o] of Object.entries(frees)) {
        o.getWorldQuaternion(q);
        parts[slot] = [...o.getWorldPosition(v).toArray(), q.w, q.x, q.y, q.z];
      }
      return { t, tcp, parts, now, tools: Object.fromEntries(arms.map((a) => [a, toolAt(a, t)])) };
    }

    // ---- drawing (WebGL), and the controls -----------------------------------------------------------
    const view = $('#replay-view');
    let renderer = null, camera = null, controls = null, scene = null;
    try {
      renderer = new T.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    } catch (err) {
      view.innerHTML = `<p class="muted big">No WebGL in this browser: the 3D view cannot be drawn (${esc(err.message || err)}).</p>`;
    }
    if (renderer) {
      renderer.setPixelRatio(window.devicePixelRatio || 1);
      view.appendChild(renderer.domElement);
      scene = new T.Scene();
      scene.background = new T.Color(0xf4f6f9);
      scene.add(world);
      scene.add(new T.AmbientLight(0xffffff, 1.4));
      const sun = new T.DirectionalLight(0xffffff, 2.2);
      sun.position.set(0.6, -0.8, 1.6);
      scene.add(sun);
      // Look at the work: the arms' bases and the parts' places, from the side, above the table.
      const pts = [];
      S.bodies.forEach((b) => { if (/\/base$/.test(b.name)) pts.push(b.pos); });
      for (const p of Object.values(R.parts)) pts.push(p.final.slice(0, 3), p.track.slice(1, 4));
      const lo = [0, 1, 2].map((i) => Math.min(...pts.map((p) => p[i]))), hi = [0, 1, 2].map((i) => Math.max(...pts.map((p) => p[i])));
      const centre = new T.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, Math.max(0.2, (lo[2] + hi[2]) / 2));
      const span = Math.max(0.3, hi[0] - lo[0], hi[1] - lo[1]);
      camera = new T.PerspectiveCamera(40, 1, 0.01, 20);
      camera.up.set(0, 0, 1);
      camera.position.copy(centre).add(new T.Vector3(0.5, -1.1, 0.8).multiplyScalar(1.75 * span));
      controls = new T.OrbitControls(camera, renderer.domElement);
      controls.target.copy(centre);
      controls.addEventListener('change', draw);
      controls.update();
    }
    function draw() { if (renderer) renderer.render(scene, camera); }
    function resize() {
      if (!renderer) return;
      const w = view.clientWidth || 600, h = view.clientHeight || 400;
      renderer.setSize(w, h);
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
      draw();
    }
    window.addEventListener('resize', resize);

    const slider = $('#replay-time'), label = $('#replay-label'), button = $('#replay-play');
    slider.max = end;
    const icon = (name) => $('#icons').content.querySelector(`[data-icon="${name}"]`).innerHTML;
    const fmt = (x) => x.toFixed(1);
    function apply(time) {
      pose(time);
      slider.value = t;
      label.textContent = `${fmt(t)} / ${fmt(end)} s`;
      $('#replay-now').innerHTML = arms.map((a) => `<div><b>${esc(a)}</b> <span>${esc(doing(a))}</span> <span class="muted">${esc(toolAt(a, t))}</span></div>`).join('') +
        `<div class="muted" id="replay-joined">${joined()} of ${joins.length} parts joined</div>`;
      document.body.dataset.replayTime = t;
      if (window.atsgReport) window.atsgReport.setTime(planTime(t), false);  // the Gantt chart and the graph follow
      draw();
      return state();
    }
    let playing = false, last = 0;
    function frame(ts) {
      if (!playing) return;
      const dt = last ? (ts - last) / 1000 : 0;
      last = ts;
      apply(t + dt * +$('#replay-speed').value);
      if (t >= end) { stop(); return; }
      requestAnimationFrame(frame);
    }
    function stop() { playing = false; button.innerHTML = icon('play'); }
    button.onclick = () => {
      if (playing) { stop(); return; }
      if (t >= end) apply(0);
      playing = true; last = 0; button.innerHTML = icon('pause');
      requestAnimationFrame(frame);
    };
    slider.addEventListener('input', () => { stop(); apply(+slider.value); });
    apply(0);
    return { apply, state, resize, stop, end, planTime };
  }
})();
