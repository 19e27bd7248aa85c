// topofind interactive study report: 3-D designs, a sortable table with ranks, parallel
// coordinates, a scatter of two metrics with the non-dominated designs. Data in #report-data.
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("report-data").textContent);
  const $ = id => document.getElementById(id);
  const numeric = v => typeof v === "number" && isFinite(v);

  // ranks as in Table 2: 1 + how many values are strictly lower; ties share the smaller rank
  const ranks = {};
  for (const m of D.metrics) {
    const vals = D.rows.map(r => r[m]).filter(numeric).sort((a, b) => a - b);
    ranks[m] = D.rows.map(r => numeric(r[m]) ? 1 + vals.filter(x => x < r[m]).length : null);
  }
  D.rows.forEach((r, i) => { r._index = i; });

  function fmt(v, m) {
    if (!numeric(v)) return "–";
    if (m && m.startsWith("M")) return v.toFixed(1);
    return Math.abs(v) < 0.1 ? v.toFixed(4) : v.toFixed(3);
  }

  // ------------------------------------------------------------------ sortable table
  const families = D.rows.some(r => r.family);  // members of families: a column, and grouped in the design list
  const columns = ["design", ...(families ? ["family"] : []), ...D.metrics, "status"];
  let sortKey = null, sortDir = 1;
  function renderTable() {
    const t = $("table");
    t.innerHTML = "";
    const head = t.createTHead().insertRow();
    for (const c of columns) {
      const th = document.createElement("th");
      th.textContent = c + (c === sortKey ? (sortDir > 0 ? " ▲" : " ▼") : "");
      th.dataset.column = c;
      th.addEventListener("click", () => { sortDir = sortKey === c ? -sortDir : 1; sortKey = c; renderTable(); });
      head.appendChild(th);
    }
    const rows = D.rows.slice();
    if (sortKey) rows.sort((a, b) => {
      const x = a[sortKey], y = b[sortKey];
      if (numeric(x) && numeric(y)) return sortDir * (x - y);
      if (numeric(x) !== numeric(y)) return numeric(x) ? -1 : 1; // missing values last
      return sortDir * String(x).localeCompare(String(y));
    });
    const body = t.createTBody();
    for (const r of rows) {
      const tr = body.insertRow();
      tr.dataset.design = r.design;
      for (const c of columns) {
        const td = tr.insertCell();
        if (D.metrics.includes(c)) {
          td.dataset.value = numeric(r[c]) ? r[c] : "";
          const k = ranks[c][r._index];
          td.textContent = fmt(r[c], c) + (k ? ` (${k})` : "");
          td.className = "num";
        } else td.textContent = r[c];
        if (c === "status" && r.status !== "ok") td.className = "bad";
      }
      tr.addEventListener("click", () => { $("design").value = r.design; draw3d(); });
    }
  }

  // ------------------------------------------------------------------ 3-D view of a design
  const BINS = 8;
  function utilColour(t) { // 0 -> blue, 0.5 -> yellow, 1 -> red
    const c = [[49, 54, 149], [254, 224, 144], [215, 48, 39]];
    const s = Math.max(0, Math.min(1, t)) * 2, i = Math.min(1, Math.floor(s)), f = s - i;
    const m = c[i].map((a, j) => Math.round(a + f * (c[i + 1][j] - a)));
    return `rgb(${m.join(",")})`;
  }
  function allDiameters() {
    const ds = [];
    for (const name in D.designs) for (const c in D.designs[name].frames) {
      const f = D.designs[name].frames[c];
      if (numeric(f.D)) ds.push(f.D);
    }
    return [Math.min(...ds), Math.max(...ds)];
  }
  function draw3d() {
    const name = $("design").value, cond = $("condition").value, mode = $("colour").value;
    const d = D.designs[name], holder = $("view3d");
    if (!d) { holder.textContent = `no 3-D data for ${name}`; return; }
    const X = d.xyz, I = [], J = [], K = [];
    for (const f of d.faces) for (let t = 1; t + 1 < f.length; t++) { I.push(f[0]); J.push(f[t]); K.push(f[t + 1]); }
    const traces = [{type: "mesh3d", x: X.map(p => p[0]), y: X.map(p => p[1]), z: X.map(p => p[2]),
                     i: I, j: J, k: K, color: "#c6dbef", opacity: 0.5, hoverinfo: "skip", name: "faces"}];
    const frame = d.frames[cond];
    let info = "";
    if (frame && !frame.error) {
      const [d0, d1] = allDiameters();
      const bins = Array.from({length: BINS}, () => ({x: [], y: [], z: []}));
      let umax = 0;
      (frame.elements || d.elements).forEach(([a, b], e) => {
        const u = frame.utilisation[e];
        umax = Math.max(umax, u);
        const t = mode === "diameter" ? (d1 > d0 ? (frame.D - d0) / (d1 - d0) : 0.5) : u;
        const k = Math.max(0, Math.min(BINS - 1, Math.floor(t * BINS)));
        bins[k].x.push(X[a][0], X[b][0], null); bins[k].y.push(X[a][1], X[b][1], null); bins[k].z.push(X[a][2], X[b][2], null);
      });
      bins.forEach((b, k) => {
        if (!b.x.length) return;
        const lo = k / BINS, hi = (k + 1) / BINS;
        const label = mode === "diameter" ? `D ${(frame.D * 1000).toFixed(0)} mm` : `utilisation ${lo.toFixed(2)}–${hi.toFixed(2)}`;
        traces.push({type: "scatter3d", mode: "lines", x: b.x, y: b.y, z: b.z, name: label, hoverinfo: "name",
                     line: {color: utilColour((k + 0.5) / BINS), width: 4}});
      });
      const pts = (idx, label, colour, size, symbol) => traces.push({type: "scatter3d", mode: "markers", name: label,
        x: idx.map(i => X[i][0]), y: idx.map(i => X[i][1]), z: idx.map(i => X[i][2]), hoverinfo: "name",
        marker: {size, color: colour, symbol}});
      if (frame.supports.length) pts(frame.supports, "vertical supports", "#444", 2, "circle");
      if (frame.thrust.length) pts(frame.thrust, "thrust points", "#e6550d", 6, "diamond");
      info = `CHS D = ${(frame.D * 1000).toFixed(0)} mm, max utilisation ${umax.toFixed(2)} (frame load case), ` +
             `${frame.supports.length} supports, ${frame.thrust.length} thrust points`;
    } else if (frame && frame.error) info = `frame: ${frame.error}`;
    else info = `no sized frame for ${cond}`;
    if (d.singular.length) traces.push({type: "scatter3d", mode: "markers", name: "singular vertices",
      x: d.singular.map(i => X[i][0]), y: d.singular.map(i => X[i][1]), z: d.singular.map(i => X[i][2]),
      marker: {size: 3, color: "#756bb1"}, hoverinfo: "name"});
    $("frame-info").textContent = info;
    Plotly.react(holder, traces, {margin: {l: 0, r: 0, t: 0, b: 0}, legend: {x: 0, y: 1},
      scene: {aspectmode: "data"}, uirevision: "keep"}, {displaylogo: false, responsive: true})
      .then(() => { holder.dataset.drawn = `${name}/${cond}/${mode}`; });
  }

  // ------------------------------------------------------------------ parallel coordinates, scatter
  function parcoords() {
    const rows = D.rows.filter(r => D.metrics.every(m => numeric(r[m])));
    if (!rows.length) { $("parcoords").textContent = "no design has every metric"; return; }
    const colourBy = D.metrics[D.metrics.length - 1];
    Plotly.newPlot($("parcoords"), [{type: "parcoords",
      line: {color: rows.map(r => r[colourBy]), colorscale: "Viridis", showscale: true},
      dimensions: D.metrics.map(m => ({label: m, values: rows.map(r => r[m])}))}],
      {margin: {l: 60, r: 60, t: 40, b: 20}}, {displaylogo: false, responsive: true});
  }
  function nonDominated(points) { // lower is better in both
    return points.map((p, i) => !points.some((q, j) => j !== i && q.x <= p.x && q.y <= p.y && (q.x < p.x || q.y < p.y)));
  }
  function scatter() {
    const mx = $("sx").value, my = $("sy").value;
    const pts = D.rows.filter(r => numeric(r[mx]) && numeric(r[my])).map(r => ({x: r[mx], y: r[my], name: r.design}));
    const front = nonDominated(pts);
    const sel = f => pts.filter((p, i) => front[i] === f);
    const trace = (ps, name, symbol, size) => ({type: "scatter", mode: "markers+text", name, x: ps.map(p => p.x),
      y: ps.map(p => p.y), text: ps.map(p => p.name), textposition: "top center", marker: {symbol, size}});
    const f = sel(true).sort((a, b) => a.x - b.x);
    Plotly.react($("scatter"), [trace(sel(false), "dominated", "circle", 8), trace(f, "non-dominated", "diamond", 12),
      {type: "scatter", mode: "lines", x: f.map(p => p.x), y: f.map(p => p.y), name: "front", line: {dash: "dot"}}],
      {xaxis: {title: {text: mx}}, yaxis: {title: {text: my}}, margin: {t: 20}}, {displaylogo: false, responsive: true});
    $("scatter").dataset.front = f.map(p => p.name).join(",");
  }

  function options(select, values, chosen) {
    for (const v of values) { const o = document.createElement("option"); o.value = o.textContent = v; select.appendChild(o); }
    if (chosen !== undefined) select.value = chosen;
  }
  function designOptions(select) {  // plain designs first, then an option group per family
    const shown = D.rows.filter(r => r.design in D.designs);
    options(select, shown.filter(r => !r.family).map(r => r.design));
    for (const f of [...new Set(shown.map(r => r.family).filter(Boolean))]) {
      const group = document.createElement("optgroup");
      group.label = `family ${f}`;
      options(group, shown.filter(r => r.family === f).map(r => r.design));
      select.appendChild(group);
    }
  }
  designOptions($("design"));
  options($("condition"), D.conditions);
  options($("sx"), D.metrics, D.metrics[0]);
  options($("sy"), D.metrics, D.metrics[D.metrics.length - 1]);
  for (const id of ["design", "condition", "colour"]) $(id).addEventListener("change", draw3d);
  for (const id of ["sx", "sy"]) $(id).addEventListener("change", scatter);
  renderTable();
  draw3d();
  parcoords();
  scatter();
  document.body.dataset.ready = "1";
})();
