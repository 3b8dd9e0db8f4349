/* The ATSG report's behaviour: pan and zoom, selection and the side panel, search, the images, the tables
   and the plan's time slider.

   The drawing is virtual: the SVG holds every band's outline, and a band's nodes and edges (markup in
   #atsg-bands) are mounted when the band comes into view and unmounted when it leaves. So what the page
   shows is kept as state (sets of node ids per class) and applied to whatever is mounted, on every change
   and on every mount. Everything else is built on first use, so that a large report opens quickly. */
(function () {
  'use strict';
  const timing = { start: performance.now() }; // read by the speed test: where the start-up time goes
  const mark = (name) => { timing[name] = performance.now(); };
  const $ = (s, r) => (r || document).querySelector(s);
  const $$ = (s, r) => Array.from((r || document).querySelectorAll(s));
  const D = JSON.parse($('#atsg-data').textContent);
  const BANDS = JSON.parse($('#atsg-bands').textContent);
  mark('data');
  const N = D.nodes;
  const units = D.units;
  const unitById = new Map(units.map((u) => [u.id, u]));
  const svg = $('#graph');
  const panel = $('#panel-body');
  const KIND = { o: 'Object node', m: 'Motion node', h: 'Hand node' };
  const MARK = {
    new: 'a new part, joined', present: 'the main part of an assembly built earlier',
    held: 'a part the assembly already holds (part information: remove)', removed: 'removed by the count check',
    regrouped: 'drawn late: its unit moved to an earlier image', dropped: 'a stray part that never joined anything',
    unused: 'a new part that no unit uses',
  };
  const TEXT_ZOOM = 0.42; // below it, labels are too small to read and are hidden
  const MOUNT_ZOOM = 0.08; // below it, bands show only their outline and number
  const MAX_MOUNTED = 160;

  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
  const fmt = (v) => (Math.abs(v - Math.round(v)) < 1e-9 ? String(Math.round(v)) : v.toFixed(1));
  const noteOf = (d) => d.note || MARK[d.mark] || '';
  const plural = (n, w) => `${n} ${w}${n === 1 ? '' : 's'}`;

  // ---- what the drawing shows, as state --------------------------------------------------------------
  const NODE_CLASSES = ['sel', 'match', 'focus', 'cur', 'done'];
  const state = { sel: new Set(), match: new Set(), focus: new Set(), cur: new Set(), done: new Set() };
  let selected = null;
  let curUnits = new Set();
  const mountedEls = new Map(); // node id -> Set of mounted elements (the node and its proxies)
  const mountedEdges = new Map(); // node id -> Set of mounted edges that touch it
  const addTo = (m, k, v) => { let s = m.get(k); if (!s) m.set(k, (s = new Set())); s.add(v); };
  const dropFrom = (m, k, v) => { const s = m.get(k); if (s) { s.delete(v); if (!s.size) m.delete(k); } };
  const drawnOf = (id) => mountedEls.get(id) || [];
  const idOf = (e) => e.getAttribute('data-ref') || e.id.slice(2); // a proxy names its node; a node is "n-<id>"
  function setState(name, ids) {
    const old = state[name];
    state[name] = ids;
    for (const id of old) if (!ids.has(id)) for (const e of drawnOf(id)) e.classList.remove(name);
    for (const id of ids) if (!old.has(id)) for (const e of drawnOf(id)) e.classList.add(name);
  }
  // a unit's edges are the five that touch its motion node
  const curMotions = () => { const m = new Set(); for (const u of curUnits) { const x = unitById.get(u); if (x) m.add(x.m); } return m; };
  let curM = new Set();
  function paintEdge(e) {
    const s = e.getAttribute('data-s'), t = e.getAttribute('data-t');
    e.classList.toggle('sel', selected !== null && (s === selected || t === selected));
    e.classList.toggle('cur', curM.has(s) || curM.has(t));
  }
  function paintEdgesOf(ids) {
    for (const id of ids) for (const e of mountedEdges.get(id) || []) paintEdge(e);
  }

  // ---- mounting bands ----------------------------------------------------------------------------
  const mounted = new Map(); // image -> the band's content element
  function mount(image) {
    if (mounted.has(image) || !BANDS[image]) return;
    const band = document.getElementById('b-' + image);
    band.insertAdjacentHTML('beforeend', BANDS[image]);
    const g = band.lastElementChild;
    mounted.set(image, g);
    for (const e of g.querySelectorAll('.nd, .px')) {
      const id = idOf(e);
      addTo(mountedEls, id, e);
      for (const c of NODE_CLASSES) if (state[c].has(id)) e.classList.add(c);
    }
    for (const e of g.querySelectorAll('path.e')) {
      addTo(mountedEdges, e.getAttribute('data-s'), e);
      addTo(mountedEdges, e.getAttribute('data-t'), e);
      paintEdge(e);
    }
  }
  function unmount(image) {
    const g = mounted.get(image);
    if (!g) return;
    for (const e of g.querySelectorAll('.nd, .px')) dropFrom(mountedEls, idOf(e), e);
    for (const e of g.querySelectorAll('path.e')) {
      dropFrom(mountedEdges, e.getAttribute('data-s'), e);
      dropFrom(mountedEdges, e.getAttribute('data-t'), e);
    }
    g.remove();
    mounted.delete(image);
  }
  const bandKeys = Object.keys(D.bands || {});
  function cull() {
    if (!pz) return;
    const s = pz.getSizes(), p = pz.getPan(), z = s.realZoom;
    svg.classList.toggle('far', z < TEXT_ZOOM);
    const x0 = -p.x / z, y0 = -p.y / z, w = s.width / z, h = s.height / z;
    const want = new Set();
    if (z >= MOUNT_ZOOM) {
      for (const k of bandKeys) {
        const b = D.bands[k];
        if (b[0] < x0 + 1.5 * w && b[0] + b[2] > x0 - 0.5 * w && b[1] < y0 + 1.5 * h && b[1] + b[3] > y0 - 0.5 * h) want.add(k);
      }
    }
    const over = want.size > MAX_MOUNTED;
    svg.classList.toggle('overview', over || z < MOUNT_ZOOM);
    if (over) want.clear();
    for (const k of [...mounted.keys()]) if (!want.has(k)) unmount(k);
    for (const k of want) mount(k);
  }
  let cullQueued = false;
  function queueCull() {
    if (cullQueued) return;
    cullQueued = true;
    requestAnimationFrame(() => { cullQueued = false; cull(); });
  }

  // ---- derived facts (lazily) --------------------------------------------------------------------
  let _roles = null, _madeBy = null;
  // node id -> [[unit, role]], role one of made, main, part, hand, holding, motion
  function roles(id) {
    if (!_roles) {
      _roles = new Map();
      const add = (k, u, r) => { if (!_roles.has(k)) _roles.set(k, []); _roles.get(k).push([u, r]); };
      for (const u of units) {
        add(u.out, u, 'made'); add(u.mi, u, 'main'); add(u.pi, u, 'part'); add(u.h, u, 'hand');
        add(u.g, u, 'holding'); add(u.m, u, 'motion');
      }
    }
    return _roles.get(id) || [];
  }
  function madeBy(id) {
    if (!_madeBy) { _madeBy = new Map(); for (const u of units) _madeBy.set(u.out, u); }
    return _madeBy.get(id);
  }
  // An output's child parts are its main input's, plus the joined input and the joined input's parts.
  function partsOf(id) {
    if (N[id].p) return N[id].p;
    const acc = {}, stack = [id];
    while (stack.length) {
      const x = stack.pop(), n = N[x];
      if (!n) continue;
      if (n.p) { for (const t in n.p) acc[t] = (acc[t] || 0) + n.p[t]; continue; }
      const u = madeBy(x);
      if (!u) continue;
      stack.push(u.mi, u.pi);
      if (N[u.pi]) acc[N[u.pi].n] = (acc[N[u.pi].n] || 0) + 1;
    }
    const out = {};
    for (const t of Object.keys(acc).sort()) out[t] = acc[t];
    return out;
  }
  function unitOfMotion(id) { const r = roles(id).find((x) => x[1] === 'motion'); return r ? r[0] : null; }
  const imageOf = (i) => D.manual.find((m) => m.image === i);

  // ---- pan and zoom ------------------------------------------------------------------------------
  let pz = null;
  function realZoom() { return pz ? pz.getSizes().realZoom : 1; }
  function setRealZoom(z) { const s = pz.getSizes(); pz.zoom(pz.getZoom() * z / s.realZoom); }
  function centerOn(x, y, zoom) {
    if (!pz) return;
    if (zoom) setRealZoom(zoom);
    const s = pz.getSizes();
    pz.pan({ x: s.width / 2 - x * s.realZoom, y: s.height / 2 - y * s.realZoom });
    cull();
  }
  function visible(x, y) {
    const s = pz.getSizes(), p = pz.getPan();
    const sx = x * s.realZoom + p.x, sy = y * s.realZoom + p.y;
    return sx > 60 && sy > 40 && sx < s.width - 60 && sy < s.height - 40;
  }
  function goto(id, force) {
    const p = D.pos && D.pos[id];
    if (!p || !pz) return;
    if (force || !visible(p[0], p[1]) || realZoom() < TEXT_ZOOM) {
      centerOn(p[0], p[1], realZoom() < TEXT_ZOOM ? 0.8 : null);
    }
  }
  function gotoBand(image) {
    const b = D.bands && D.bands[image];
    if (!b || !pz) return;
    const s = pz.getSizes();
    const z = Math.max(0.25, Math.min(1.1, (s.width - 40) / b[2], (s.height - 40) / b[3]));
    centerOn(b[0] + Math.min(b[2], s.width / z) / 2, b[1] + b[3] / 2, z);
  }
  function initialView() {
    const s = pz.getSizes();
    if (s.realZoom >= TEXT_ZOOM) return;
    // too small to read when fitted: start on the first band, at a readable scale
    const first = D.bands && D.bands[bandKeys[0]];
    if (!first) return;
    setRealZoom(Math.max(0.55, Math.min(1, (s.width - 40) / first[2])));
    const t = pz.getSizes();
    pz.pan({ x: 20 - first[0] * t.realZoom, y: 20 - first[1] * t.realZoom });
  }
  if (svg && window.svgPanZoom) {
    pz = window.svgPanZoom(svg, {
      viewportSelector: '#viewport', zoomEnabled: true, controlIconsEnabled: false, dblClickZoomEnabled: false,
      fit: true, center: true, minZoom: 0.01, maxZoom: 80, zoomScaleSensitivity: 0.25,
      onZoom: queueCull, onPan: queueCull,
    });
    mark('panzoom');
    initialView();
    cull();
    mark('mounted');
    $('#zoom-in').onclick = () => { pz.zoomIn(); };
    $('#zoom-out').onclick = () => { pz.zoomOut(); };
    $('#fit').onclick = () => { pz.resize(); pz.fit(); pz.center(); cull(); };
    window.addEventListener('resize', () => { pz.resize(); queueCull(); });
  }

  // ---- selection and the side panel --------------------------------------------------------------
  function select(id, opts) {
    if (!N[id]) return;
    const before = selected;
    selected = id;
    setState('sel', new Set([id]));
    paintEdgesOf([before, id].filter((x) => x !== null));
    for (const e of $$('.chip.sel, svg.boxes rect.sel')) e.classList.remove('sel');
    for (const c of $$(`.chip[data-node="${CSS.escape(id)}"], svg.boxes rect[data-node="${CSS.escape(id)}"]`)) c.classList.add('sel');
    for (const b of $$('#gantt .usel')) b.classList.remove('usel');
    const u = N[id].k === 'm' ? unitOfMotion(id) : null;
    if (u) for (const b of $$(`#gantt [data-u="${CSS.escape(u.id)}"]`)) b.classList.add('usel');
    showNode(id);
    if (!opts || opts.pan !== false) goto(id, opts && opts.force);
  }
  function unselect() {
    const before = selected;
    selected = null;
    setState('sel', new Set());
    if (before) paintEdgesOf([before]);
    for (const e of $$('.chip.sel, svg.boxes rect.sel, #gantt .usel')) e.classList.remove('sel', 'usel');
  }
  const go = (id, text) => `<a class="go" data-go="${esc(id)}">${esc(text)}</a>`;
  const goImage = (i) => { const m = imageOf(i); return `<a class="go" data-goimage="${i}">image ${i}${m ? ' \u00b7 ' + esc(m.name) : ''}</a>`; };
  const named = (id) => go(id, (N[id] ? N[id].n + ' ' : '') + id);
  function unitLine(u) {
    return `${go(u.m, u.id)} <b>${esc(u.motion)}</b> ${esc(u.main)} \u2190 ${esc(u.part)} <span class="muted">(${esc(u.hand)}, image ${u.image}${u.origin !== 'detected' ? ', ' + esc(u.origin) : ''})</span>`;
  }
  function partsTable(name, p) {
    const parts = Object.entries(p);
    const total = parts.reduce((a, [, c]) => a + c, 0) + 1;
    let rows = `<tr class="main"><td>${esc(name)} <span class="role">main</span></td><td>1</td></tr>`;
    for (const [t, c] of parts.slice(0, 300)) rows += `<tr><td>${esc(t)}</td><td>${c}</td></tr>`;
    if (parts.length > 300) rows += `<tr><td class="muted">and ${parts.length - 300} more types</td><td></td></tr>`;
    rows += `<tr class="total"><td>${parts.length ? 'parts in all' : 'a lone part'}</td><td>${total}</td></tr>`;
    return `<table class="parts">${rows}</table>`;
  }
  const ROLE = { made: 'made by', main: 'main input of', part: 'joined in', hand: 'hand of', holding: 'holds in', motion: 'motion of' };
  function showNode(id) {
    const n = N[id];
    let h = `<span class="kind ${n.k}">${KIND[n.k]}</span><h2 id="panel-title">${esc(n.n)}<small>${esc(id)}</small></h2>`;
    h += `<dl class="kv"><dt>Image</dt><dd>${goImage(n.i)}</dd>`;
    h += `<dt>Origin</dt><dd><span class="origin ${esc(n.o)}" id="panel-origin">${esc(n.o || '\u2014')}</span></dd>`;
    if (n.s !== undefined) h += `<dt>Part instance</dt><dd>#${n.s}</dd>`;
    h += '</dl>';
    if (n.t) h += `<div class="note" id="panel-note">${esc(n.t)}</div>`;
    if (n.k === 'o') {
      const p = partsOf(id), kinds = Object.keys(p).length, count = Object.values(p).reduce((a, c) => a + c, 0);
      h += `<h3>Child-part information</h3><dl class="kv" id="child-parts"><dt>Main part</dt><dd><b>${esc(n.n)}</b></dd>` +
        `<dt>Subordinate</dt><dd>${kinds ? `${plural(count, 'part')} of ${plural(kinds, 'type')}` : 'none'}</dd></dl>${partsTable(n.n, p)}`;
    }
    const u = n.k === 'm' ? unitOfMotion(id) : null;
    if (u) {
      h += `<h3>Assembly unit ${esc(u.id)}</h3><dl class="kv"><dt>Motion</dt><dd><b>${esc(u.motion)}</b> (${esc(u.origin)})</dd>` +
        `<dt>Main input</dt><dd>${named(u.mi)}</dd><dt>Joined part</dt><dd>${named(u.pi)}</dd>` +
        `<dt>Hand</dt><dd>${named(u.h)}</dd><dt>Held by</dt><dd>${named(u.g)}</dd><dt>Output</dt><dd>${named(u.out)}</dd></dl>` +
        `<div class="note">${esc(u.prov)}</div>${planSteps(u.id)}`;
    } else {
      const rs = roles(id);
      if (rs.length) {
        h += `<h3>Units (${rs.length})</h3><ul class="rel">` +
          rs.slice(0, 60).map(([x, r]) => `<li><span class="role">${ROLE[r]}</span>${unitLine(x)}</li>`).join('') +
          (rs.length > 60 ? `<li class="muted">and ${rs.length - 60} more</li>` : '') + '</ul>';
      }
    }
    h += detectionOf(id, n);
    panel.innerHTML = h;
    panel.scrollTop = 0;
  }
  function detectionOf(id, n) {
    const im = imageOf(n.i);
    if (!im) return '';
    const dets = im.dets.filter((d) => d.node === id);
    if (!dets.length) return '';
    let h = `<h3>In ${goImage(im.image)}</h3>` + dets.map((d) => `<div><span class="chip ${d.mark}">${esc(d.label)}</span> ` +
      `detection ${d.pos + 1}, score ${fmt(d.score * 100)}%: ${esc(noteOf(d))}</div>`).join('');
    if (hasPicture(im)) h += `<div class="panel-pic pic" style="height:240px">${pictureInner(im, dets.map((d) => d.pos))}</div>`;
    return h;
  }
  function overview() {
    let h = `<span class="kind i">Overview</span><h2>${esc(D.product)}</h2>`;
    if (!D.consistent) {
      h += `<div class="bad-box" id="overview-warnings"><b>Not consistent.</b><ul>${D.warnings.slice(0, 6).map((w) => `<li>${esc(w)}</li>`).join('')}</ul>` +
        (D.warnings.length > 6 ? `<span class="muted">${D.warnings.length - 6} more under Warnings</span>` : '') + '</div>';
    }
    h += '<p class="hint">Click a node for its child parts, provenance and image. Drag to pan, scroll to zoom, <kbd>/</kbd> to search a part, <kbd>Esc</kbd> to clear. Hover an image or a table row to light up its units.</p>';
    if (D.final) {
      const p = Object.fromEntries(Object.entries(D.final.parts).map(([t, c]) => [t, t === D.final.main ? c - 1 : c]).filter(([, c]) => c > 0));
      h += `<h3>Final product</h3>${partsTable(D.final.main, p)}`;
    } else h += '<h3>Final product</h3><p class="muted">None: no unit was built.</p>';
    const c = D.counts;
    h += `<h3>Graph</h3><dl class="kv"><dt>Nodes</dt><dd>${c.nodes} (${c.object} object, ${c.motion} motion, ${c.hand} hand)</dd>` +
      `<dt>Edges</dt><dd>${c.edges}</dd><dt>Units</dt><dd>${c.units}</dd><dt>Images</dt><dd>${c.images}</dd></dl>`;
    panel.innerHTML = h;
  }

  // ---- images ------------------------------------------------------------------------------------
  const hasPicture = (im) => !!D.pictures[im.image] || im.dets.some((d) => d.box);
  function pictureInner(im, only) {
    let size = D.pictures[im.image];
    if (!size || !size[0]) {
      let w = 0, h = 0;
      for (const d of im.dets) if (d.box) { w = Math.max(w, d.box[2]); h = Math.max(h, d.box[3]); }
      size = [w * 1.05 || 100, h * 1.05 || 100];
    }
    const src = document.getElementById('img-' + im.image);
    const img = src ? `<img alt="image ${im.image}" src="${src.textContent}">` : '';
    const rects = im.dets.filter((d) => d.box).map((d) => {
      const [x1, y1, x2, y2] = d.box;
      const on = only && only.includes(d.pos) ? ' sel' : '';
      return `<rect class="${d.mark}${on}" x="${x1}" y="${y1}" width="${x2 - x1}" height="${y2 - y1}"` +
        (d.node ? ` data-node="${esc(d.node)}"` : '') + ` data-pos="${d.pos}"><title>${esc(d.label)} \u00b7 ${esc(d.mark)} \u00b7 ${fmt(d.score * 100)}%</title></rect>`;
    }).join('');
    return `${img}<svg class="boxes" viewBox="0 0 ${size[0]} ${size[1]}" preserveAspectRatio="xMidYMid meet">${rects}</svg>`;
  }
  function chips(im) {
    let h = im.dets.map((d) => `<span class="chip ${d.mark}"${d.node ? ` data-node="${esc(d.node)}"` : ''} title="${esc(noteOf(d))}">${esc(d.label)}</span>`).join('');
    for (const a of im.added) h += `<span class="chip added"${a.node ? ` data-node="${esc(a.node)}"` : ''} title="${esc(a.why)}">+ ${esc(a.type)}</span>`;
    for (const [t, c] of Object.entries(im.inherited)) h += `<span class="chip inherit" title="held by an assembly of this image, not drawn (part information: add)">${esc(t)} \u00d7${c} held</span>`;
    if (im.inherited_more) h += `<span class="chip inherit">+${im.inherited_more} more held</span>`;
    if (im.below) h += `<span class="chip unused" title="detections under --min-score">${im.below} below min score</span>`;
    return h || '<span class="muted">no detection</span>';
  }
  let stripBuilt = false;
  function buildStrip() {
    if (stripBuilt) return;
    stripBuilt = true;
    const strip = $('#strip');
    // cards are cheap shells; their pictures and chips are filled when they scroll into view
    const fill = (c) => {
      if (c.dataset.filled) return;
      c.dataset.filled = '1';
      const im = imageOf(+c.dataset.image);
      c.insertAdjacentHTML('beforeend', (hasPicture(im) ? `<div class="pic" data-pic="${im.image}">${pictureInner(im)}</div>` : '') + `<div class="chips">${chips(im)}</div>`);
      if (selected) for (const x of c.querySelectorAll(`[data-node="${CSS.escape(selected)}"]`)) x.classList.add('sel');
    };
    const lazy = 'IntersectionObserver' in window ? new IntersectionObserver((entries) => {
      for (const en of entries) if (en.isIntersecting) { fill(en.target); lazy.unobserve(en.target); }
    }, { root: strip, rootMargin: '0px 800px' }) : null;
    strip.innerHTML = D.manual.map((im) => `<div class="icard" data-image="${im.image}"><div class="cap" data-band="${im.image}"><b>Image ${im.image}</b>` +
      `<span>${esc(im.name)} \u00b7 ${plural(im.units.length, 'unit')}</span></div></div>`).join('');
    for (const c of strip.children) { if (lazy) lazy.observe(c); else fill(c); }
  }
  function showImage(i) {
    const im = imageOf(i);
    if (!im) return;
    let h = `<span class="kind i">Instruction image</span><h2 id="panel-title">Image ${i}<small>${esc(im.name)}</small></h2>`;
    if (hasPicture(im)) h += `<div class="pic panel-pic" style="height:300px" data-pic="${i}">${pictureInner(im)}</div>`;
    h += `<h3>Detections (${im.dets.length})</h3><ul class="rel">` + im.dets.map((d) =>
      `<li><span class="chip ${d.mark}"${d.node ? ` data-node="${esc(d.node)}"` : ''}>${esc(d.label)}</span> <span class="muted">#${d.pos + 1} \u00b7 ${fmt(d.score * 100)}% \u00b7 ${esc(d.fate)}</span> ${esc(noteOf(d))}</li>`).join('') + '</ul>';
    if (im.added.length || Object.keys(im.inherited).length) {
      h += `<h3>Added by the ATSG, not drawn</h3><div class="chips">${im.added.map((a) => `<span class="chip added"${a.node ? ` data-node="${esc(a.node)}"` : ''} title="${esc(a.why)}">+ ${esc(a.type)}</span>`).join('')}` +
        Object.entries(im.inherited).map(([t, c]) => `<span class="chip inherit">${esc(t)} \u00d7${c} held</span>`).join('') +
        (im.inherited_more ? `<span class="chip inherit">+${im.inherited_more} more held</span>` : '') + '</div>';
    }
    h += `<h3>Units (${im.units.length})</h3><ul class="rel">` + im.units.slice(0, 80).map((u) => `<li>${unitLine(unitById.get(u))}</li>`).join('') + '</ul>';
    panel.innerHTML = h;
    panel.scrollTop = 0;
  }

  // ---- hovering an image (card, band, table row) lights up its units ------------------------------
  let lit = null;
  function light(i) {
    if (lit === i) return;
    unlight();
    lit = i;
    const b = document.getElementById('b-' + i);
    if (b) b.classList.add('hl');
    for (const c of $$(`.icard[data-image="${i}"], .tables tr[data-image="${i}"]`)) c.classList.add('hl');
  }
  function unlight() {
    if (lit === null) return;
    const b = document.getElementById('b-' + lit);
    if (b) b.classList.remove('hl');
    for (const c of $$('.icard.hl, .tables tr.hl')) c.classList.remove('hl');
    lit = null;
  }

  // ---- search by part ----------------------------------------------------------------------------
  let matches = [], matchAt = -1;
  let typeNames = null;
  function search(q) {
    matches = []; matchAt = -1;
    setState('focus', new Set());
    q = q.trim().toLowerCase();
    if (svg) svg.classList.toggle('searching', !!q);
    const count = $('#search-count');
    if (!q) { setState('match', new Set()); count.textContent = ''; delete count.dataset.objects; delete count.dataset.units; return; }
    if (!typeNames) { typeNames = new Set(); for (const id in N) if (N[id].k === 'o') typeNames.add(N[id].n); }
    let types = [...typeNames].filter((t) => t.toLowerCase() === q);
    if (!types.length) types = [...typeNames].filter((t) => t.toLowerCase().includes(q));
    const want = new Set(types);
    let objects = 0, joined = 0;
    for (const id in N) if (N[id].k === 'o' && want.has(N[id].n)) { matches.push(id); objects++; }
    for (const u of units) if (want.has(u.part)) { matches.push(u.m); joined++; }
    setState('match', new Set(matches));
    count.textContent = matches.length ? `${plural(objects, 'object node')} \u00b7 ${plural(joined, 'unit')}` : 'no match';
    count.dataset.objects = objects; count.dataset.units = joined;
    if (matches.length) showMatches(types, objects, joined);
  }
  function showMatches(types, objects, joined) {
    // assemblies holding the part: propagate along the units (inputs come before outputs)
    const want = new Set(types), holding = new Set();
    for (const id in N) if (N[id].p && types.some((t) => N[id].p[t])) holding.add(id);
    for (const u of units) if (holding.has(u.mi) || holding.has(u.pi) || (N[u.pi] && want.has(N[u.pi].n))) holding.add(u.out);
    let h = `<span class="kind i">Search</span><h2 id="panel-title">${esc(types.slice(0, 8).join(', '))}${types.length > 8 ? ', \u2026' : ''}</h2>` +
      `<dl class="kv"><dt>Object nodes</dt><dd>${objects}</dd><dt>Units joining it</dt><dd>${joined}</dd>` +
      `<dt>Assemblies holding it</dt><dd>${holding.size}</dd></dl><h3>Matches</h3><ul class="rel">`;
    h += matches.slice(0, 200).map((id) => `<li><span class="role">${N[id].k === 'm' ? 'unit' : 'object'}</span>${named(id)} <span class="muted">image ${N[id].i}</span></li>`).join('');
    panel.innerHTML = h + (matches.length > 200 ? `<li class="muted">and ${matches.length - 200} more</li>` : '') + '</ul>';
  }
  function nextMatch(step) {
    if (!matches.length) return;
    matchAt = (matchAt + step + matches.length) % matches.length;
    const id = matches[matchAt];
    setState('focus', new Set([id]));
    goto(id, true);
  }
  const input = $('#search');
  let debounce = 0;
  input.addEventListener('input', () => { clearTimeout(debounce); debounce = setTimeout(() => search(input.value), 120); });
  input.addEventListener('keydown', (ev) => {
    if (ev.key === 'Enter') { clearTimeout(debounce); search(input.value); nextMatch(ev.shiftKey ? -1 : 1); }
    if (ev.key === 'Escape') { input.value = ''; search(''); input.blur(); }
  });
  $('#search-next').onclick = () => nextMatch(1);
  $('#search-prev').onclick = () => nextMatch(-1);

  // ---- the plan: Gantt chart and time slider ------------------------------------------------------
  let P = null;
  const plan = () => { if (!P && D.plan) P = JSON.parse($('#atsg-plan').textContent); return P; };
  let planApi = null;
  function planSteps(uid) {
    if (!plan()) return '';
    const rows = [];
    for (const lane of P.lanes) for (const s of lane.steps) if (s[2] === uid) rows.push(`<li><span class="role">${esc(lane.arm)}</span>${fmt(s[0])}\u2013${fmt(s[1])} <b>${esc(s[3])}</b> ${esc(s[4] || '')}${s[5] ? ' \u2192 ' + esc(s[5]) : ''} <span class="muted">${esc(s[6] || '')}</span></li>`);
    return rows.length ? `<h3>In the plan</h3><ul class="rel">${rows.join('')}</ul>` : '';
  }
  function ensurePlan() {
    if (!planApi && plan()) planApi = planControls();
    return planApi;
  }
  function planControls() {
    $('#gantt-wrap').innerHTML = P.gantt;
    const slider = $('#time'), label = $('#time-label'), gantt = $('#gantt'), cursor = $('#cursor');
    const left = +gantt.dataset.left, scale = +gantt.dataset.scale;
    const span = {}; // unit -> [start, end]
    for (const lane of P.lanes) for (const s of lane.steps) if (s[2]) {
      const x = span[s[2]] || (span[s[2]] = [s[0], s[1]]);
      x[0] = Math.min(x[0], s[0]); x[1] = Math.max(x[1], s[1]);
    }
    const byEnd = Object.keys(span).sort((a, b) => span[a][1] - span[b][1]);
    const starts = [...new Set(Object.values(span).map((x) => x[0]))].sort((a, b) => a - b);
    const bars = P.lanes.map(() => []);
    for (const r of gantt.querySelectorAll('rect.g')) bars[+r.dataset.l][+r.dataset.i] = r;
    const icon = (name) => $('#icons').content.querySelector(`[data-icon="${name}"]`).innerHTML;
    let onBars = [], done = 0, t = 0, playing = false, last = 0;
    const doneMotions = new Set();
    function active(lane, time) {
      const st = lane.steps;
      let lo = 0, hi = st.length - 1, k = -1;
      while (lo <= hi) { const mid = (lo + hi) >> 1; if (st[mid][0] <= time) { k = mid; lo = mid + 1; } else hi = mid - 1; }
      for (let j = k; j >= 0 && j > k - 4; j--) if (st[j][0] <= time && time < st[j][1]) return j;
      return -1;
    }
    function apply(time, follow) {
      t = Math.max(0, Math.min(P.makespan, time));
      slider.value = t;
      label.textContent = `${fmt(t)} / ${fmt(P.makespan)}`;
      cursor.setAttribute('x1', left + t * scale); cursor.setAttribute('x2', left + t * scale);
      for (const b of onBars) b.classList.remove('on');
      onBars = [];
      const now = new Set(), text = [];
      P.lanes.forEach((lane, i) => {
        const j = active(lane, t);
        if (j < 0) { text.push(`<b>${esc(lane.arm)}</b> idle`); return; }
        const s = lane.steps[j];
        if (bars[i][j]) { bars[i][j].classList.add('on'); onBars.push(bars[i][j]); }
        if (s[2]) now.add(s[2]);
        text.push(`<b>${esc(lane.arm)}</b> ${esc(s[3])} ${esc(s[4] || '')}${s[5] ? ' \u2192 ' + esc(s[5]) : ''}${s[6] ? ' <span class="muted">(' + esc(s[6]) + ')</span>' : ''}${s[2] ? ' \u00b7 ' + esc(s[2]) : ''}`);
      });
      $('#plan-now').innerHTML = text.join(' &nbsp;\u2502&nbsp; ');
      const changed = now.size !== curUnits.size || [...now].some((u) => !curUnits.has(u));
      if (changed) {
        const before = curM;
        curUnits = now;
        curM = curMotions();
        const ids = new Set();
        for (const uid of now) { const u = unitById.get(uid); if (u) for (const x of [u.m, u.pi, u.h, u.out]) ids.add(x); }
        setState('cur', ids);
        paintEdgesOf([...before, ...curM]);
        if (follow && $('#follow').checked && now.size) { const u = unitById.get([...now][0]); if (u) goto(u.m); }
      }
      while (done < byEnd.length && span[byEnd[done]][1] <= t) { const u = unitById.get(byEnd[done]); if (u) doneMotions.add(u.m); done++; }
      while (done > 0 && span[byEnd[done - 1]][1] > t) { done--; const u = unitById.get(byEnd[done]); if (u) doneMotions.delete(u.m); }
      setState('done', new Set(doneMotions));
      document.body.dataset.current = [...now].join(' ');
      document.body.dataset.time = t;
    }
    function duration() { return Math.min(60, Math.max(8, units.length * 0.5)) / +$('#speed').value; }
    function frame(ts) {
      if (!playing) return;
      const dt = last ? (ts - last) / 1000 : 0;
      last = ts;
      const next = t + dt * P.makespan / duration();
      apply(next, true);
      if (next >= P.makespan) { stop(); return; }
      requestAnimationFrame(frame);
    }
    function stop() { playing = false; $('#play').innerHTML = icon('play'); }
    $('#play').onclick = () => {
      if (playing) { stop(); return; }
      if (t >= P.makespan) apply(0, true);
      playing = true; last = 0; $('#play').innerHTML = icon('pause');
      requestAnimationFrame(frame);
    };
    slider.addEventListener('input', () => apply(+slider.value, true));
    $('#step-fwd').onclick = () => { stop(); const n = starts.find((s) => s > t + 1e-9); apply(n === undefined ? P.makespan : n + 1e-6, true); };
    $('#step-back').onclick = () => { stop(); const p = starts.filter((s) => s < t - 2e-6); apply(p.length ? p[p.length - 1] + 1e-6 : 0, true); };
    gantt.addEventListener('click', (ev) => {
      const r = ev.target.closest('rect.g');
      if (!r) return;
      const s = P.lanes[+r.dataset.l].steps[+r.dataset.i];
      stop(); apply(s[0] + (s[1] - s[0]) / 2, false);
      if (s[2]) { const u = unitById.get(s[2]); if (u) select(u.m, { force: true }); }
    });
    apply(0, false);
    return { apply };
  }
  const setTime = (t, follow) => { const api = ensurePlan(); if (api) api.apply(t, follow !== false); };

  // ---- one listener per area (delegation), so nothing is bound per node ----------------------------
  const tip = $('#tip');
  if (svg) {
    let downAt = null;
    svg.addEventListener('pointerdown', (ev) => { downAt = [ev.clientX, ev.clientY]; });
    svg.addEventListener('click', (ev) => {
      if (downAt && Math.hypot(ev.clientX - downAt[0], ev.clientY - downAt[1]) > 5) return; // a drag, not a click
      const g = ev.target.closest('.nd, .px');
      if (!g) { const band = ev.target.closest('.band'); if (band) showImage(+band.dataset.image); return; }
      if (g.classList.contains('px')) select(idOf(g), { force: true });
      else select(idOf(g), { pan: false });
    });
    svg.addEventListener('mouseover', (ev) => {
      const band = ev.target.closest('.band');
      if (band) light(+band.dataset.image);
      const g = ev.target.closest('.nd, .px');
      if (!g) { tip.style.display = 'none'; return; }
      const id = idOf(g);
      const n = N[id];
      const p = n.k === 'o' ? Object.entries(partsOf(id)) : [];
      const extra = p.length ? ' + ' + p.slice(0, 6).map(([t, c]) => `${t} \u00d7${c}`).join(', ') + (p.length > 6 ? ', \u2026' : '') : '';
      tip.textContent = `${n.n}${extra} \u00b7 ${id}${g.classList.contains('px') ? ' (drawn in image ' + n.i + ')' : ''}`;
      tip.style.display = 'block';
    });
    svg.addEventListener('mousemove', (ev) => {
      if (tip.style.display === 'none') return;
      const r = svg.getBoundingClientRect();
      tip.style.left = (ev.clientX - r.left + 14) + 'px'; tip.style.top = (ev.clientY - r.top + 14) + 'px';
    });
    svg.addEventListener('mouseleave', () => { tip.style.display = 'none'; unlight(); });
  }
  document.addEventListener('click', (ev) => {
    const t = ev.target;
    const a = t.closest('[data-go]');
    if (a) { select(a.dataset.go, { force: true }); return; }
    const im = t.closest('[data-goimage]');
    if (im) { showImage(+im.dataset.goimage); gotoBand(+im.dataset.goimage); return; }
    const det = t.closest('[data-node]');
    if (det && !t.closest('#graph')) { select(det.getAttribute('data-node'), { force: true }); return; }
    const cap = t.closest('.icard .cap');
    if (cap) { gotoBand(+cap.dataset.band); showImage(+cap.dataset.band); return; }
    const pic = t.closest('.icard .pic');
    if (pic) { showImage(+pic.dataset.pic); return; }
    const row = t.closest('.tables tr[data-image]');
    if (row) { gotoBand(+row.dataset.image); showImage(+row.dataset.image); }
  });
  for (const sel of ['#strip', '.tables', '#corrections', '.decoding']) {
    const area = $(sel);
    if (!area) continue;
    area.addEventListener('mouseover', (ev) => { const x = ev.target.closest('[data-image]'); if (x) light(+x.dataset.image); });
    area.addEventListener('mouseleave', unlight);
  }
  document.addEventListener('keydown', (ev) => {
    if (ev.key === '/' && document.activeElement !== input) { ev.preventDefault(); input.focus(); input.select(); }
    if (ev.key === 'Escape' && document.activeElement !== input) { unselect(); search(''); input.value = ''; overview(); }
  });

  // ---- tabs --------------------------------------------------------------------------------------
  function tab(name) {
    for (const b of $$('.tabb')) b.classList.toggle('on', b.dataset.tab === name);
    for (const t of $$('.tab')) t.classList.toggle('on', t.id === 'tab-' + name);
    if (document.body.classList.contains('folded')) { document.body.classList.remove('folded'); if (pz) { pz.resize(); queueCull(); } }
    if (name === 'images') buildStrip();
    if (name === 'plan') ensurePlan();
    // the 3D replay (replay.js, on pages with a simulated run) wants the room of a taller dock
    const tall = name === 'replay';
    if (document.body.classList.contains('tall') !== tall) {
      document.body.classList.toggle('tall', tall);
      if (pz) { pz.resize(); queueCull(); }
    }
    document.dispatchEvent(new CustomEvent('atsg:tab', { detail: name }));
  }
  for (const b of $$('.tabb')) b.onclick = () => tab(b.dataset.tab);
  $('#dock-toggle').onclick = () => { document.body.classList.toggle('folded'); if (pz) { pz.resize(); queueCull(); } };
  tab('images');
  mark('tab');
  overview();
  window.atsgReport = { select, search, setTime, tab, light, unlight, gotoBand, zoom: realZoom, mounted: () => [...mounted.keys()] };
  document.body.dataset.ready = '1';
  mark('ready');
  window.atsgTiming = timing;
})();
