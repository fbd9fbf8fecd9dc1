/* The Pareto explorer's design card (fowt_mdo/study/explorer_card.js): design vector and
   figures of merit, hull and mooring to scale, RAOs and spectrum, constraint margins.
   Every curve and outline was computed by the product and recorded in record.h5
   (fowt_mdo/study/explorer_data.py); this only draws them. */
"use strict";

const RAO_COLOURS = ["#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#d62728", "#2ca02c"];
const TD_MISSING = "Time-domain check: not in this record (no time-domain check has run " +
  "on this design yet).";

function cardOf(si, set, k) {
  const s = EX.data.sources[si];
  const cards = s.cards || {};
  if (set === "named") {
    const n = s.named[k];
    return { s, row: { name: n.name, ...n.values }, card: n.card, margins: n.margins,
             flags: n.flags, title: `${n.name}: a named design of the thesis, evaluated here`,
             note: n.acceptable ? "" : `not acceptable here: ${n.reason}` };
  }
  const row = { front: s.frontRows, bg: s.bgRows, bad: s.badRows }[set][k];
  const what = { front: "on the Pareto front", bg: "acceptable, off the front",
                 bad: "not acceptable" }[set];
  const out = { s, row, title: `Design ${row.case_id} (${what})${EX.data.multi ? " · " + s.label : ""}`,
                card: null, margins: null, flags: null, note: "" };
  if (set === "front") {
    out.margins = EX.data.margins.map((c) => row[c]);
    out.flags = EX.data.flags.map((c) => row[c]);
    out.card = cards.by_case ? cards.by_case[String(row.case_id)] || null : null;
  }
  if (cards.missing) out.note = `Card data missing: ${cards.missing}.`;
  else if (set !== "front") out.note = "Card data (RAOs, spectrum, line shapes, margins) are " +
    "recorded for the Pareto front and the named designs only.";
  else if (!out.card) out.note = "Card data missing: the record's card data describe " +
    "another front (the record changed since; the run's end-of-run step writes them again).";
  return out;
}

function openCard(si, set, k) {
  const c = cardOf(si, set, k);
  EX.selected = { si, set, k };
  const section = document.getElementById("card");
  section.hidden = false;
  section.dataset.source = String(si);
  section.dataset.set = set;
  section.dataset.caseId = c.row.case_id === undefined ? "" : String(c.row.case_id);
  document.getElementById("card-title").textContent = c.title;
  drawValues(c);
  drawFigures(c);
  for (const [id, draw] of [["card-sketch", drawSketch], ["card-raos", drawRaos]]) {
    const div = document.getElementById(id);
    Plotly.purge(div);
    div.replaceChildren();
    if (c.card) draw(div, c);
    else if (c.note) div.appendChild(el("p", { class: "missing" }, c.note));
  }
  const margins = document.getElementById("card-margins");
  Plotly.purge(margins);
  margins.replaceChildren();
  if (c.margins) drawMargins(margins, c);
  const td = document.getElementById("card-td");
  td.replaceChildren(el("p", { class: "missing" }, c.card && c.card.time_domain
    ? "" : TD_MISSING));
  if (c.card && c.card.time_domain) drawTimeDomain(td, c.card.time_domain);
  redraw();
  section.scrollIntoView({ block: "nearest" });
}

function closeCard() {
  document.getElementById("card").hidden = true;
  EX.selected = null;
  redraw();
}

function valueTable(pairs) {
  const t = el("table");
  for (const [key, label, v] of pairs) {
    const tr = el("tr");
    tr.appendChild(el("td", { class: "text" }, label));
    const td = el("td", { "data-col": key }, typeof v === "number" ? fmt(v, 5) : String(v ?? "–"));
    if (v !== null && v !== undefined) td.dataset.value = String(v);
    tr.appendChild(td);
    t.appendChild(tr);
  }
  return t;
}

function drawValues(c) {
  const box = document.getElementById("card-values");
  const names = { case_id: "case", generation: "generation (batch)", volume_m3: "volume [m³]",
                  radius_m: "radius [m]", draft_m: "draft [m]" };
  const pairs = [];
  if (c.row.name) pairs.push(["name", "name", c.row.name]);
  for (const key of EX.data.frontColumns) {
    if (key in c.row) pairs.push([key, names[key] || EX.data.labels[key] || key, c.row[key]]);
  }
  if (c.margins) {
    const b = bindingOf(c.margins);
    if (b !== null) pairs.push(["binding", "binding constraint", EX.data.margins[b].slice(7)]);
  }
  box.replaceChildren(el("h3", {}, "Design and figures of merit"), valueTable(pairs));
  if (c.note && c.card) box.appendChild(el("p", { class: "missing" }, c.note));
}

function drawFigures(c) {
  const box = document.getElementById("card-figures");
  box.replaceChildren();
  if (!c.card) return;
  const names = c.s.cards.figures;
  box.append(el("h3", {}, "More figures (this evaluation)"),
             valueTable(names.map((n, i) => [n, n, c.card.figures[i]])));
}

function bindingOf(margins) {
  let best = null;
  margins.forEach((v, i) => { if (v !== null && (best === null || v < margins[best])) best = i; });
  return best;
}

function drawSketch(div, c) {
  const d = c.card, depth = c.s.depth_m;
  const xs = d.lines.flatMap((l) => l[0]).concat(d.hull[0]).filter((v) => v !== null);
  const lo = Math.min(...xs), hi = Math.max(...xs), pad = 0.06 * (hi - lo);
  const hx = d.hull[0], hz = d.hull[1].concat(d.ballast[1]);
  const half = Math.max(...hx.map(Math.abs));
  const traces = [];
  for (const [axis, legend] of [["", true], ["2", false]]) {
    const on = { xaxis: `x${axis}`, yaxis: `y${axis}`, showlegend: legend };
    traces.push(
      { x: [lo - pad, hi + pad], y: [-depth, -depth], mode: "lines", name: "seabed",
        line: { color: "#8b5a2b", width: 3 }, ...on },
      { x: [lo - pad, hi + pad], y: [0, 0], mode: "lines", name: "still water line",
        line: { color: "#1f77b4", dash: "dot" }, ...on },
      { x: d.hull[0], y: d.hull[1], mode: "lines", fill: "toself", name: "hull",
        fillcolor: "rgba(120,140,170,0.45)", line: { color: "#333" }, ...on },
      { x: d.ballast[0], y: d.ballast[1], mode: "lines", fill: "toself", name: "concrete ballast",
        fillcolor: "rgba(90,90,90,0.8)", line: { color: "#333" }, ...on },
      { x: d.tower[0], y: d.tower[1], mode: "lines", name: "tower to the hub",
        line: { color: "#000", width: 2 }, ...on },
      { x: d.lines[0][0], y: d.lines[0][1], mode: "lines", name: "windward line",
        line: { color: "#d62728", width: 2 }, ...on },
      { x: d.lines[1][0], y: d.lines[1][1], mode: "lines", name: "leeward line",
        line: { color: "#2ca02c", width: 2 }, ...on });
  }
  const zlo = Math.min(...hz), zhi = Math.max(...d.hull[1]);
  const cx = (Math.min(...hx) + Math.max(...hx)) / 2;
  Plotly.newPlot(div, traces, {
    title: { text: "to scale, at the static offset: the mooring, and the hull", font: { size: 12 },
             x: 0.01, xanchor: "left" },
    xaxis: { domain: [0, 0.6], title: { text: "x [m] (wind and waves along +x)" } },
    yaxis: { scaleanchor: "x", title: { text: "z [m]" } },
    xaxis2: { domain: [0.7, 1], anchor: "y2", range: [cx - 2.2 * half, cx + 2.2 * half] },
    yaxis2: { anchor: "x2", scaleanchor: "x2", range: [zlo - 0.25 * (zhi - zlo), zhi + 0.25 * (zhi - zlo)] },
    margin: { l: 50, r: 10, t: 30, b: 40 }, legend: { orientation: "h", y: -0.22, font: { size: 10 } },
  }, { displaylogo: false, responsive: true, displayModeBar: "hover" });
}

function drawRaos(div, c) {
  const d = c.card, w = c.s.cards.omega, series = c.s.cards.series;
  const panels = [[0], [1], [2], [3], [4, 5]];
  const traces = [], layout = {
    grid: { rows: 3, columns: 2, pattern: "independent" }, showlegend: false,
    title: { text: "response amplitude operators and the wave spectrum", font: { size: 12 },
             x: 0.01, xanchor: "left" },
    margin: { l: 50, r: 10, t: 30, b: 36 }, font: { size: 10 } };
  panels.forEach((rows, p) => {
    const ax = p === 0 ? "" : String(p + 1);
    for (const r of rows) {
      traces.push({ x: w, y: d.rao[r], mode: "lines", name: series[r][0], xaxis: `x${ax}`,
                    yaxis: `y${ax}`, line: { width: 1.6, color: RAO_COLOURS[r] } });
    }
    const label = rows.length > 1 ? "line tension (windward, leeward)" : series[rows[0]][0];
    layout[`yaxis${ax}`] = { title: { text: `${label} [${series[rows[0]][1]}]`, font: { size: 9 } } };
  });
  traces.push({ x: w, y: d.spectrum, mode: "lines", name: "wave spectrum", xaxis: "x6", yaxis: "y6",
                line: { color: "#1f77b4" }, fill: "tozeroy" });
  layout.yaxis6 = { title: { text: "wave spectrum [m² s]", font: { size: 9 } } };
  for (const ax of ["x5", "x6"]) layout[`xaxis${ax.slice(1)}`] = { title: { text: "ω [rad/s]" } };
  Plotly.newPlot(div, traces, layout, { displaylogo: false, responsive: true, displayModeBar: "hover" });
}

function drawMargins(div, c) {
  const names = EX.data.margins.map((n) => n.slice(7));
  const b = bindingOf(c.margins);
  div.dataset.binding = b === null ? "" : names[b];
  const colour = c.margins.map((v, i) => (i === b ? "#ff7f0e" : v < 0 ? "#d62728" : "#4c78a8"));
  const shown = c.margins.map((v) => (v === null ? 0 : Math.max(-1, Math.min(3, v))));
  const raised = EX.data.flags.filter((f, i) => c.flags && c.flags[i] > 0).map((f) => f.slice(5));
  Plotly.newPlot(div, [{ type: "bar", orientation: "h", x: shown, y: names, marker: { color: colour },
                         text: c.margins.map((v) => fmt(v, 3)), textposition: "outside",
                         textangle: 0, cliponaxis: false,
                         hovertext: c.margins.map((v, i) => `${names[i]}: ${fmt(v, 6)}`),
                         hoverinfo: "text" }], {
    title: { text: `constraint margins (≥ 0 holds; binding: ${b === null ? "–" : names[b]})` +
             (raised.length ? `<br>failure flags raised: ${raised.join(", ")}` : ""),
             font: { size: 12 }, x: 0.01, xanchor: "left" },
    xaxis: { title: { text: "margin (drawn within −1 … 3)" }, range: [-1.05, 3.6] },
    yaxis: { autorange: "reversed", automargin: true }, margin: { l: 10, r: 10, t: 40, b: 40 },
  }, { displaylogo: false, responsive: true, displayModeBar: "hover" });
}

function drawTimeDomain(box, ratios) {
  box.replaceChildren(el("h3", {}, "Time-domain check (ratio to the frequency domain)"),
                      valueTable(Object.entries(ratios).map(([k, v]) => [`td_${k}`, k, v])));
}
