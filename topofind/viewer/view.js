// topofind view: plan (SVG) and 3-D (canvas) views of the scenes in #scene-data, no library.
// Coarse scenes: vertex keys as text, half-edges that show their site on hover and add
// RULE@(u,v) to the sequence box on click, rule sites, strips, singularities and poles.
"use strict";
(function () {
  const DATA = JSON.parse(document.getElementById("scene-data").textContent);
  const SVGNS = "http://www.w3.org/2000/svg";
  const LABEL_LIMIT = 3000; // vertex labels of larger meshes only on request
  const VALENCE_COLOUR = {2: "#2ca02c", 3: "#1f77b4", 5: "#d62728", 6: "#9467bd"};
  let currentRule = null;

  function el(name, attrs, parent) {
    const e = document.createElementNS(SVGNS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function fmt(x) { return Math.round(x * 1000) / 1000; }

  function bounds(xyz) {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (const p of xyz) {
      if (p[0] < x0) x0 = p[0]; if (p[0] > x1) x1 = p[0];
      if (p[1] < y0) y0 = p[1]; if (p[1] > y1) y1 = p[1];
    }
    if (!isFinite(x0)) return [0, 0, 1, 1];
    return [x0, y0, Math.max(x1 - x0, 1e-9), Math.max(y1 - y0, 1e-9)];
  }

  // ------------------------------------------------------------------ plan of a coarse mesh
  function coarsePlan(scene, holder, withSites) {
    const pos = {};
    scene.keys.forEach((k, i) => { pos[k] = scene.xyz[i]; });
    const P = k => [pos[k][0], -pos[k][1]]; // SVG's y points down
    const [x0, y0, w, h] = bounds(scene.xyz);
    const pad = 0.06 * Math.max(w, h);
    const svg = el("svg", {viewBox: `${fmt(x0 - pad)} ${fmt(-y0 - h - pad)} ${fmt(w + 2 * pad)} ${fmt(h + 2 * pad)}`,
                           class: "plan", role: "img"}, holder);
    const size = 0.025 * Math.max(w, h);
    const gFaces = el("g", {class: "faces"}, svg);
    const centre = {};
    for (const f of scene.faces) {
      const pts = f.cycle.map(P);
      const c = pts.reduce((a, p) => [a[0] + p[0] / pts.length, a[1] + p[1] / pts.length], [0, 0]);
      centre[f.key] = c;
      el("polygon", {points: pts.map(p => p.map(fmt).join(",")).join(" "),
                     class: f.pole === null ? "face" : "face pseudo", "data-face": f.key}, gFaces);
    }
    const gHe = el("g", {class: "halfedges"}, svg);
    const sitesAt = {};
    const put = (key, entry) => (sitesAt[key] = sitesAt[key] || []).push(entry);
    for (const name in scene.rules)
      for (const [u, v] of scene.rules[name].sites) {
        put(u + "," + v, {rule: name, site: [u, v]});
        if (scene.rules[name].edge) put(v + "," + u, {rule: name, site: [u, v]}); // an edge rule: either side
      }
    for (const [u, v, f, twin, strip] of scene.halfedges) {
      const c = centre[f], a = P(u), b = P(v), s = 0.16;
      const ia = [a[0] + s * (c[0] - a[0]), a[1] + s * (c[1] - a[1])];
      const ib = [b[0] + s * (c[0] - b[0]), b[1] + s * (c[1] - b[1])];
      const t = 0.12, pa = [ia[0] + t * (ib[0] - ia[0]), ia[1] + t * (ib[1] - ia[1])];
      const pb = [ib[0] + t * (ia[0] - ib[0]), ib[1] + t * (ia[1] - ib[1])];
      // a thin band (a polygon, so that it has an area to hover even when it is horizontal)
      const dx = pb[0] - pa[0], dy = pb[1] - pa[1], l = Math.hypot(dx, dy) || 1;
      const nx = -dy / l * size * 0.35, ny = dx / l * size * 0.35;
      const band = [pa, pb, [pb[0] + nx, pb[1] + ny], [pa[0] + nx, pa[1] + ny]];
      const c0 = [(pa[0] + pb[0]) / 2 + nx, (pa[1] + pb[1]) / 2 + ny];
      if ((c0[0] - c[0]) ** 2 + (c0[1] - c[1]) ** 2 > ((pa[0] + pb[0]) / 2 - c[0]) ** 2 + ((pa[1] + pb[1]) / 2 - c[1]) ** 2)
        band.splice(2, 2, [pb[0] - nx, pb[1] - ny], [pa[0] - nx, pa[1] - ny]); // grow towards the face centre
      const line = el("polygon", {points: band.map(q => q.map(fmt).join(",")).join(" "), class: "he",
                                  "data-site": `(${u},${v})`, "data-strip": strip === null ? "" : strip}, gHe);
      const info = {u, v, f, twin, strip, rules: sitesAt[u + "," + v] || [], plan: holder.id, scene};
      line.addEventListener("mouseenter", () => showHalfedge(info, false));
      line.addEventListener("click", () => clickHalfedge(info));
    }
    const gV = el("g", {class: "vertices"}, svg);
    const newSet = new Set(scene.new);
    const sing = {};
    for (const [v, where, k] of scene.singular) sing[v] = k;
    for (const k of scene.keys) {
      const [x, y] = P(k);
      const cls = ["vertex"];
      if (newSet.has(k)) cls.push("new");
      el("circle", {cx: fmt(x), cy: fmt(y), r: fmt(size * 0.25), class: cls.join(" ")}, gV);
      if (k in sing) el("circle", {cx: fmt(x), cy: fmt(y), r: fmt(size * 0.6), class: "singular",
                                   fill: VALENCE_COLOUR[sing[k]] || "#e377c2", "data-valence": sing[k]}, gV);
    }
    for (const k of scene.poles) {
      const [x, y] = P(k);
      el("rect", {x: fmt(x - size * 0.5), y: fmt(y - size * 0.5), width: fmt(size), height: fmt(size), class: "pole"}, gV);
    }
    const gK = el("g", {class: "keys"}, svg);
    for (const k of scene.keys) {
      const [x, y] = P(k);
      const t = el("text", {x: fmt(x + size * 0.35), y: fmt(y - size * 0.35), "font-size": fmt(size * 1.1),
                            class: newSet.has(k) ? "vkey new" : "vkey"}, gK);
      t.textContent = String(k);
    }
    svg.dataset.sites = withSites ? "1" : "0";
    return svg;
  }

  // ------------------------------------------------------------------ plan of a dense mesh or pattern
  function polygonPlan(scene, holder) {
    const [x0, y0, w, h] = bounds(scene.xyz);
    const pad = 0.04 * Math.max(w, h);
    const svg = el("svg", {viewBox: `${fmt(x0 - pad)} ${fmt(-y0 - h - pad)} ${fmt(w + 2 * pad)} ${fmt(h + 2 * pad)}`,
                           class: "plan", role: "img"}, holder);
    const X = scene.xyz;
    const parts = [];
    for (const f of scene.faces) {
      parts.push("M" + f.map(i => fmt(X[i][0]) + "," + fmt(-X[i][1])).join("L") + "Z");
    }
    el("path", {d: parts.join(""), class: "dense"}, svg);
    const size = 0.006 * Math.max(w, h);
    const g = el("g", {class: "vertices"}, svg);
    for (const i of scene.singular) el("circle", {cx: fmt(X[i][0]), cy: fmt(-X[i][1]), r: fmt(size), class: "singular dense-singular"}, g);
    if (X.length <= LABEL_LIMIT) {
      const gK = el("g", {class: "keys dense-keys"}, svg);
      X.forEach((p, i) => {
        const t = el("text", {x: fmt(p[0] + size), y: fmt(-p[1] - size), "font-size": fmt(size * 2.5), class: "vkey"}, gK);
        t.textContent = String(i);
      });
    }
    return svg;
  }

  // ------------------------------------------------------------------ 3-D view (canvas)
  // An orthographic view drawn with the painter's algorithm: drag to turn, wheel to zoom.
  function faceCycles(scene) {
    if (scene.kind === "coarse") {
      const idx = {};
      scene.keys.forEach((k, i) => { idx[k] = i; });
      return scene.faces.map(f => f.cycle.map(k => idx[k]));
    }
    return scene.faces;
  }
  function view3d(scene, holder) {
    const canvas = document.createElement("canvas");
    canvas.className = "canvas3d";
    holder.appendChild(canvas);
    const X = scene.xyz, cycles = faceCycles(scene), n = X.length;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const p of X) for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], p[a]); hi[a] = Math.max(hi[a], p[a]); }
    const mid = lo.map((l, a) => (l + hi[a]) / 2);
    const radius = Math.max(1e-9, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
    const sing = scene.kind === "coarse" ? scene.singular.map(s => scene.keys.indexOf(s[0])) : scene.singular;
    const view = {yaw: -0.5, elevation: 0.75, zoom: 1};
    const sx = new Float64Array(n), sy = new Float64Array(n), depth = new Float64Array(n);
    const order = cycles.map((c, i) => i), fdepth = new Float64Array(cycles.length);
    // face normals (fixed) for the shading
    const shade = cycles.map(c => {
      let nx = 0, ny = 0, nz = 0;
      for (let t = 0; t < c.length; t++) {
        const a = X[c[t]], b = X[c[(t + 1) % c.length]];
        nx += (a[1] - b[1]) * (a[2] + b[2]); ny += (a[2] - b[2]) * (a[0] + b[0]); nz += (a[0] - b[0]) * (a[1] + b[1]);
      }
      const l = Math.hypot(nx, ny, nz) || 1;
      return Math.abs((0.3 * nx + 0.4 * ny + 0.866 * nz) / l);
    });
    function draw() {
      const w = holder.clientWidth || 600, h = holder.clientHeight || 400, r = window.devicePixelRatio || 1;
      if (canvas.width !== Math.round(w * r)) { canvas.width = Math.round(w * r); canvas.height = Math.round(h * r); }
      canvas.style.width = w + "px"; canvas.style.height = h + "px";
      const ctx = canvas.getContext("2d");
      ctx.setTransform(r, 0, 0, r, 0, 0);
      ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
      const cy = Math.cos(view.yaw), sy_ = Math.sin(view.yaw), ce = Math.cos(view.elevation), se = Math.sin(view.elevation);
      const s = view.zoom * 0.48 * Math.min(w, h) / radius;
      for (let i = 0; i < n; i++) {
        const x = X[i][0] - mid[0], y = X[i][1] - mid[1], z = X[i][2] - mid[2];
        const xr = x * cy - y * sy_, yr = x * sy_ + y * cy;
        sx[i] = w / 2 + s * xr;
        sy[i] = h / 2 - s * (yr * se + z * ce);
        depth[i] = yr * ce - z * se; // larger is further away
      }
      cycles.forEach((c, f) => { let d = 0; for (const v of c) d += depth[v]; fdepth[f] = d / c.length; });
      order.sort((a, b) => fdepth[b] - fdepth[a]);
      ctx.lineWidth = cycles.length > 2000 ? 0.3 : 1;
      ctx.strokeStyle = "#333";
      for (const f of order) {
        const c = cycles[f];
        ctx.beginPath();
        ctx.moveTo(sx[c[0]], sy[c[0]]);
        for (let t = 1; t < c.length; t++) ctx.lineTo(sx[c[t]], sy[c[t]]);
        ctx.closePath();
        const g = Math.round(150 + 90 * shade[f]);
        ctx.fillStyle = `rgb(${Math.round(g * 0.62)},${Math.round(g * 0.8)},${g})`;
        ctx.fill();
        ctx.stroke();
      }
      if (document.body.classList.contains("show-singular")) {
        ctx.fillStyle = "#d62728";
        for (const i of sing) { ctx.beginPath(); ctx.arc(sx[i], sy[i], 3.5, 0, 2 * Math.PI); ctx.fill(); }
      }
      canvas.dataset.drawn = String(Number(canvas.dataset.drawn || 0) + 1);
    }
    let drag = null, pending = false;
    const redraw = () => { if (!pending) { pending = true; requestAnimationFrame(() => { pending = false; draw(); }); } };
    canvas.addEventListener("mousedown", e => { drag = [e.clientX, e.clientY]; });
    window.addEventListener("mouseup", () => { drag = null; });
    window.addEventListener("mousemove", e => {
      if (!drag) return;
      view.yaw += 0.01 * (e.clientX - drag[0]);
      view.elevation = Math.max(0, Math.min(Math.PI / 2, view.elevation + 0.01 * (e.clientY - drag[1])));
      drag = [e.clientX, e.clientY];
      redraw();
    });
    canvas.addEventListener("wheel", e => { e.preventDefault(); view.zoom *= Math.exp(-0.001 * e.deltaY); redraw(); },
                            {passive: false});
    window.addEventListener("resize", redraw);
    document.getElementById("show-singular").addEventListener("change", redraw);
    draw();
  }

  // ------------------------------------------------------------------ interaction
  const info = document.getElementById("info");
  const seqBox = document.getElementById("sequence");

  function showHalfedge(h, pinned) {
    const right = h.twin === null ? "the boundary" : `face ${h.twin}`;
    const strip = h.strip === null ? "no strip" : `strip ${h.strip}`;
    info.innerHTML = "";
    const head = document.createElement("div");
    head.className = "site";
    head.textContent = `half-edge (${h.u},${h.v}): face ${h.f} on its left, ${right} on its right; ${strip}`;
    info.appendChild(head);
    const rules = document.createElement("div");
    if (!h.rules.length) rules.textContent = "no rule matches here";
    else {
      rules.append("rules that match here: ");
      for (const r of h.rules) {
        const b = document.createElement("button");
        b.className = "add-site";
        b.textContent = `${r.rule}@(${r.site[0]},${r.site[1]})`;
        b.addEventListener("click", () => addStep(r));
        rules.appendChild(b);
      }
    }
    info.appendChild(rules);
    info.dataset.pinned = pinned ? "1" : "0";
    highlightStrip(h.strip, h.plan, h.scene);
  }
  function addStep(r) {
    const step = `${r.rule}@(${r.site[0]},${r.site[1]})`;
    seqBox.value = seqBox.value.trim() ? seqBox.value.trim() + "-" + step : step;
    document.getElementById("status").textContent = `added ${step}`;
  }
  function clickHalfedge(h) {
    const here = h.rules.find(r => r.rule === currentRule);
    if (here) addStep(here);
    else if (currentRule) document.getElementById("status").textContent = `${currentRule} does not match at (${h.u},${h.v})`;
    showHalfedge(h, true);
  }
  function highlightStrip(index, plan, scene) {
    const want = document.getElementById("show-strips") && document.getElementById("show-strips").checked;
    document.querySelectorAll("polygon.face.in-strip").forEach(p => p.classList.remove("in-strip"));
    if (!want || index === null || index === undefined || !scene || !scene.strips[index]) return;
    const faces = new Set(scene.strips[index].faces.map(String));
    document.querySelectorAll(`#${plan} polygon.face`).forEach(p => {
      if (faces.has(p.dataset.face)) p.classList.add("in-strip");
    });
  }
  function selectRule(name) {
    currentRule = name || null;
    document.querySelectorAll("polygon.he").forEach(l => l.classList.remove("is-site"));
    document.querySelectorAll("#rules li").forEach(li => li.classList.toggle("selected", li.dataset.rule === name));
    if (!currentRule) return;
    const rule = DATA.scenes[0].rules[name];
    const sites = new Set(rule.sites.map(([u, v]) => `(${u},${v})`));
    if (rule.edge) rule.sites.forEach(([u, v]) => sites.add(`(${v},${u})`));
    document.querySelectorAll("#plan-0 polygon.he").forEach(l => { if (sites.has(l.dataset.site)) l.classList.add("is-site"); });
    document.getElementById("status").textContent = `${name}: ${rule.sites.length} sites; click one to add it`;
  }
  function ruleList(scene) {
    const ul = document.getElementById("rules");
    if (!ul) return;
    for (const name of Object.keys(scene.rules)) {
      const r = scene.rules[name];
      const li = document.createElement("li");
      li.dataset.rule = name;
      li.innerHTML = `<b></b> <span class="count"></span> <span class="desc"></span>`;
      li.querySelector("b").textContent = name;
      li.querySelector(".count").textContent = `${r.sites.length} sites`;
      li.querySelector(".desc").textContent = r.description || "";
      li.addEventListener("click", () => selectRule(currentRule === name ? null : name));
      ul.appendChild(li);
    }
  }
  function toggles() {
    const bind = (id, cls) => {
      const box = document.getElementById(id);
      if (!box) return;
      const apply = () => document.body.classList.toggle(cls, box.checked);
      box.addEventListener("change", apply);
      apply();
    };
    bind("show-keys", "show-keys");
    bind("show-singular", "show-singular");
    bind("show-poles", "show-poles");
    const strips = document.getElementById("show-strips");
    if (strips) strips.addEventListener("change", () => { if (!strips.checked) highlightStrip(null); });
    const copy = document.getElementById("copy");
    if (copy) copy.addEventListener("click", () => {
      seqBox.select();
      const done = () => { document.getElementById("status").textContent = "sequence copied"; };
      if (navigator.clipboard) navigator.clipboard.writeText(seqBox.value).then(done, () => document.execCommand("copy"));
      else { document.execCommand("copy"); done(); }
    });
    const clear = document.getElementById("clear");
    if (clear) clear.addEventListener("click", () => { seqBox.value = ""; });
  }

  const timing = window.topofindTiming = {start: performance.now()};
  DATA.scenes.forEach((scene, i) => {
    const plan = document.getElementById(`plan-${i}`);
    if (scene.kind === "coarse") coarsePlan(scene, plan, i === 0);
    else polygonPlan(scene, plan);
  });
  timing.plans = performance.now();
  DATA.scenes.forEach((scene, i) => view3d(scene, document.getElementById(`view3d-${i}`)));
  timing.views3d = performance.now();
  if (DATA.scenes[0].kind === "coarse") ruleList(DATA.scenes[0]);
  toggles();
  document.body.dataset.ready = "1";
})();
