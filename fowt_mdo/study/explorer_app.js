/* The Pareto explorer's page: views, filters, table (fowt_mdo/study/explorer_app.js).
   It draws the numbers fowt_mdo/study/explorer.py embedded; it computes no physics.
   The design card is explorer_card.js; the table and the page's start, explorer_table.js. */
"use strict";

const EX = { data: null, visible: [], filters: {}, showBad: false, fit: true, selected: null,
             sort: { key: null, dir: 1 }, rows: [], bound: new Set() };
const STEPS = 1000;  // slider positions; the two ends mean "no bound"

async function loadPayload() {
  if (typeof DecompressionStream === "undefined") {
    throw new Error("this browser cannot inflate the page's data (it needs " +
                    "DecompressionStream: Chrome 80, Firefox 113, Safari 16.4 or later)");
  }
  const text = document.getElementById("payload").textContent.trim();
  const bytes = Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return JSON.parse(await new Response(stream).text());
}

function rowsOf(columns) {  // column-major {name: [values]} -> [{name: value}]
  const keys = Object.keys(columns);
  const n = keys.length ? columns[keys[0]].length : 0;
  const rows = new Array(n);
  for (let i = 0; i < n; i++) {
    const row = {};
    for (const k of keys) row[k] = columns[k][i];
    rows[i] = row;
  }
  return rows;
}

function fmt(v, digits = 4) {
  if (v === null || v === undefined || Number.isNaN(v)) return "–";
  if (typeof v !== "number") return String(v);
  if (Number.isInteger(v) && Math.abs(v) < 1e7) return String(v);
  const a = Math.abs(v);
  if (a !== 0 && (a >= 1e7 || a < 1e-3)) return v.toExponential(digits - 1);
  return String(Number(v.toPrecision(digits)));
}

function el(tag, attrs = {}, text = "") {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text) node.textContent = text;
  return node;
}

function prepare(data) {
  data.sources.forEach((s, i) => {
    s.index = i;
    s.frontRows = rowsOf(s.front);
    s.bgRows = rowsOf(s.background);
    s.badRows = rowsOf(s.unacceptable);
    s.named = (s.cards && s.cards.named) || [];
  });
  data.frontColumns = Object.keys(data.sources[0].front)
    .filter((k) => !k.startsWith("margin_") && !k.startsWith("flag_"));
  data.multi = data.sources.length > 1;
}

function binding(row) {  // the smallest margin of a front row: [name, value]
  let best = null;
  for (const c of EX.data.margins) {
    const v = row[c];
    if (v !== null && v !== undefined && (best === null || v < best[1])) best = [c.slice(7), v];
  }
  return best;
}

function hoverText(s, row, title) {
  let t = `<b>${title}</b>${EX.data.multi ? " · " + s.label : ""}<br>` +
    `r ${fmt(row.radius_m)} m · d ${fmt(row.draft_m)} m · T0 ${fmt(row.line_tension_t)} t<br>` +
    `acc ${fmt(row.nacelle_rms_acc_g)} g · disp ${fmt(row.displacement_t)} t · ` +
    `max T ${fmt(row.max_tension_t)} t`;
  const b = row.margin_solved !== undefined ? binding(row) : null;
  if (b) t += `<br>binding: ${b[0]} (${fmt(b[1], 3)})`;
  return t;
}

function passes(row) {
  for (const [k, [lo, hi]] of Object.entries(EX.filters)) {
    const v = row[k];
    if (v === null || v === undefined || !(v >= lo && v <= hi)) return false;
  }
  return true;
}

/* ---------------------------------------------------------------- controls */
function buildSelectors() {
  const box = document.getElementById("selectors");
  const data = EX.data;
  if (!data.multi) return;
  for (const [key, label] of [["mooring", "mooring class"], ["case", "case"],
                              ["physics", "physics"], ["kind", "search"]]) {
    const values = [...new Set(data.sources.map((s) => s[key]))];
    if (values.length < 2) continue;
    box.appendChild(el("div", { class: "name" }, label));
    const sel = el("select", { id: `select-${key}` });
    sel.appendChild(el("option", { value: "" }, "all"));
    for (const v of values) sel.appendChild(el("option", { value: v }, v === "nsga2" ? "NSGA-II" : v));
    sel.addEventListener("change", () => { chooseSources(); redraw(); });
    box.appendChild(sel);
  }
}

function chooseSources() {
  EX.visible = EX.data.sources.filter((s) => ["mooring", "case", "physics", "kind"].every((k) => {
    const sel = document.getElementById(`select-${k}`);
    return !sel || !sel.value || s[k] === sel.value;
  })).map((s) => s.index);
}

function buildSliders() {
  const box = document.getElementById("sliders");
  for (const q of EX.data.quantities) {
    const values = [];
    for (const s of EX.data.sources) {
      for (const rows of [s.frontRows, s.bgRows]) for (const r of rows) if (r[q] !== null) values.push(r[q]);
    }
    if (!values.length) continue;
    let lo = values[0], hi = values[0];
    for (const v of values) { if (v < lo) lo = v; if (v > hi) hi = v; }
    const div = el("div", { class: "slider" });
    div.appendChild(el("div", { class: "name" }, EX.data.labels[q]));
    const inputs = ["lo", "hi"].map((end) => {
      const input = el("input", { type: "range", id: `slider-${q}-${end}`, min: "0",
                                  max: String(STEPS), step: "1", "data-quantity": q,
                                  "data-min": String(lo), "data-max": String(hi) });
      input.value = end === "lo" ? "0" : String(STEPS);
      input.dataset.value = String(end === "lo" ? lo : hi);
      input.addEventListener("input", () => onSlider(q, lo, hi));
      return input;
    });
    const range = el("div", { class: "range", id: `range-${q}` }, `${fmt(lo)} to ${fmt(hi)}`);
    div.append(inputs[0], inputs[1], range);
    box.appendChild(div);
  }
}

function onSlider(q, lo, hi) {
  const a = +document.getElementById(`slider-${q}-lo`).value;
  const b = +document.getElementById(`slider-${q}-hi`).value;
  const value = (k) => lo + (hi - lo) * k / STEPS;
  const low = Math.min(a, b), high = Math.max(a, b);
  document.getElementById(`slider-${q}-lo`).dataset.value = String(value(a));
  document.getElementById(`slider-${q}-hi`).dataset.value = String(value(b));
  if (low === 0 && high === STEPS) delete EX.filters[q];
  else EX.filters[q] = [low === 0 ? -Infinity : value(low), high === STEPS ? Infinity : value(high)];
  document.getElementById(`range-${q}`).textContent = `${fmt(value(low))} to ${fmt(value(high))}`;
  redraw();
}

function resetFilters() {
  for (const input of document.querySelectorAll("#sliders input")) {
    input.value = input.id.endsWith("-lo") ? "0" : String(STEPS);
    input.dataset.value = input.id.endsWith("-lo") ? input.dataset.min : input.dataset.max;
  }
  for (const q of Object.keys(EX.filters)) {
    const input = document.getElementById(`slider-${q}-lo`);
    document.getElementById(`range-${q}`).textContent =
      `${fmt(+input.dataset.min)} to ${fmt(+input.dataset.max)}`;
  }
  EX.filters = {};
  redraw();
}

/* ---------------------------------------------------------------- views */
function collect() {
  const out = { front: {}, bg: [], bad: [], named: [] }, seen = new Set();
  for (const i of EX.visible) {
    const s = EX.data.sources[i];
    out.front[i] = s.frontRows.map((r, k) => ({ s, set: "front", k, r })).filter((p) => passes(p.r));
    for (const [set, rows] of [["bg", s.bgRows], ["bad", s.badRows]]) {
      rows.forEach((r, k) => { if (passes(r)) out[set].push({ s, set, k, r }); });
    }
    s.named.forEach((n, k) => {  // once per case and physics (its sweep and NSGA-II share them)
      const r = { ...n.values, name: n.name }, key = `${s.case}|${s.physics}|${n.name}`;
      if (passes(r) && !seen.has(key)) out.named.push({ s, set: "named", k, r });
      seen.add(key);
    });
  }
  return out;
}

function markerTrace(type, pts, x, y, z, extra) {
  const t = { type, mode: "markers", x: pts.map((p) => p.r[x]), y: pts.map((p) => p.r[y]),
              customdata: pts.map((p) => [p.s.index, p.set, p.k]), hoverinfo: "text",
              hovertext: pts.map((p) => hoverText(p.s, p.r, p.r.name || `case ${p.r.case_id}`)),
              ...extra };
  if (z) t.z = pts.map((p) => p.r[z]);
  return t;
}

function faint(type, pts, x, y, z, set) {
  const n = EX.visible.reduce((a, i) => a + EX.data.sources[i][`n_${set}`], 0);
  const name = set === "background" ? `acceptable off the front (${pts.length} drawn of ${n})`
    : `unacceptable (${pts.length} drawn of ${n})`;
  const colour = set === "background" ? "rgba(130,130,130,0.35)" : "rgba(214,39,40,0.3)";
  return markerTrace(type, pts, x, y, z, { name, uid: set === "background" ? "bg" : "bad",
                                           marker: { color: colour, size: z ? 2 : 4 } });
}

function frontTraces(type, got, x, y, z, colour) {
  const all = Object.values(got.front).flat();
  const c = all.map((p) => p.r[colour]).filter((v) => v !== null);
  const [cmin, cmax] = c.length ? [Math.min(...c), Math.max(...c)] : [0, 1];
  const traces = [];
  let first = true;
  for (const i of EX.visible) {
    const s = EX.data.sources[i], pts = got.front[i];
    const what = s.kind === "sweep" ? "sweep" : "NSGA-II";
    traces.push(markerTrace(type, pts, x, y, z, {
      name: `Pareto front · ${EX.data.multi ? s.label : what} (${pts.length})`, uid: `front${i}`,
      marker: { color: pts.map((p) => p.r[colour]), colorscale: "Viridis", cmin, cmax,
                size: z ? 4 : 9, symbol: s.kind === "sweep" ? "square" : "circle",
                line: { width: z ? 0 : 0.6, color: "#222" }, showscale: first,
                colorbar: first ? { title: { text: EX.data.labels[colour], side: "right" },
                                    thickness: 12, len: 0.85 } : undefined } }));
    first = false;
  }
  return traces;
}

function namedTrace(type, got, x, y, z) {
  return markerTrace(type, got.named, x, y, z, {
    mode: z ? "markers" : "markers+text", name: "thesis's named designs, evaluated here",
    uid: "named", text: got.named.map((p) => p.r.name), textposition: "top right",
    textfont: { size: 10 },
    marker: { symbol: z ? "diamond" : "star", size: z ? 6 : 15, color: "#ff4fa3",
              line: { width: 1, color: "#000" } } });
}

function selectedTrace(x, y, z) {
  const sel = EX.selected;
  if (!sel) return [];
  const r = selectedRow(sel);
  if (!r || !passes(r) || !EX.visible.includes(sel.si)) return [];
  const t = { type: z ? "scatter3d" : "scatter", mode: "markers", x: [r[x]], y: [r[y]],
              uid: "selected", name: "on the card", hoverinfo: "skip", showlegend: false,
              marker: { symbol: "circle-open", size: z ? 10 : 22, color: "#d62728",
                        line: { width: 3, color: "#d62728" } } };
  if (z) t.z = [r[z]];
  return [t];
}

function fitted(got, key) {  // the axis range of the front shown, padded
  if (!EX.fit) return undefined;
  const values = Object.values(got.front).flat().map((p) => p.r[key])
    .filter((v) => v !== null && v !== undefined);
  if (!values.length) return undefined;
  const lo = Math.min(...values), hi = Math.max(...values);
  const pad = 0.06 * (hi - lo || Math.abs(hi) || 1);
  return [lo - pad, hi + pad];
}

function drawViews(got) {  // a promise: every view drawn
  const data = EX.data;
  const revision = JSON.stringify([EX.fit, EX.visible, EX.filters]);  // keeps a zoom till then
  const axis = (key) => ({ title: { text: data.labels[key] }, range: fitted(got, key),
                           autorange: !EX.fit });
  const drawn = data.views.map((v, i) => {
    const traces = [faint("scattergl", got.bg, v.x, v.y, null, "background")];
    if (EX.showBad) traces.push(faint("scattergl", got.bad, v.x, v.y, null, "unacceptable"));
    traces.push(...frontTraces("scatter", got, v.x, v.y, null, v.colour),
                namedTrace("scatter", got, v.x, v.y, null), ...selectedTrace(v.x, v.y, null));
    const layout = {
      title: { text: `${data.short[v.y]} against ${data.short[v.x]}, coloured by ` +
               `${data.short[v.colour]}`, font: { size: 12 }, x: 0.01, xanchor: "left" },
      xaxis: axis(v.x), yaxis: axis(v.y),
      margin: { l: 64, r: 8, t: 32, b: 44 }, hovermode: "closest", uirevision: revision,
      legend: { orientation: "h", y: -0.18, font: { size: 10 } } };
    return plot(`view-${i}`, traces, layout);
  });
  const { x, y, z } = data.view3d;
  const traces = [faint("scatter3d", got.bg, x, y, z, "background")];
  if (EX.showBad) traces.push(faint("scatter3d", got.bad, x, y, z, "unacceptable"));
  traces.push(...frontTraces("scatter3d", got, x, y, z, data.view3d.colour),
              namedTrace("scatter3d", got, x, y, z), ...selectedTrace(x, y, z));
  drawn.push(plot("view-3", traces, {
    title: { text: `the three objectives, coloured by ${data.short[data.view3d.colour]}`,
             font: { size: 12 }, x: 0.01, xanchor: "left" },
    scene: { xaxis: axis(x), yaxis: axis(y), zaxis: axis(z) },
    margin: { l: 0, r: 0, t: 32, b: 0 }, uirevision: revision, showlegend: false }));
  return Promise.all(drawn);
}

function plot(id, traces, layout) {
  const div = document.getElementById(id);
  const drawn = Plotly.react(div, traces, layout, { displaylogo: false, responsive: true,
                                                    displayModeBar: "hover" });
  if (!EX.bound.has(id)) {
    EX.bound.add(id);
    div.on("plotly_click", (ev) => {
      const cd = ev.points && ev.points[0] && ev.points[0].customdata;
      if (cd) openCard(cd[0], cd[1], cd[2]);
    });
  }
  return drawn;
}

function selectedRow(sel) {
  const s = EX.data.sources[sel.si];
  if (sel.set === "named") return { ...s.named[sel.k].values, name: s.named[sel.k].name };
  return { front: s.frontRows, bg: s.bgRows, bad: s.badRows }[sel.set][sel.k];
}

function redraw() {  // a promise: the views drawn
  const got = collect();
  drawTable(got);
  drawCount(got);
  return drawViews(got);
}
