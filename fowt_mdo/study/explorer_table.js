/* The Pareto explorer's table of the visible front, its CSV, the count of designs left, and
   the page's start (fowt_mdo/study/explorer_table.js; views and filters: explorer_app.js). */
"use strict";

/* ---------------------------------------------------------------- table, count */
function tableColumns() {
  return (EX.data.multi ? ["source"] : []).concat(EX.data.frontColumns, ["binding"]);
}

function cell(p, key) {
  if (key === "source") return p.s.label;
  if (key === "binding") { const b = binding(p.r); return b ? b[0] : ""; }
  return p.r[key];
}

function drawTable(got) {
  const cols = tableColumns();
  let rows = Object.values(got.front).flat();
  if (EX.sort.key) {
    const k = EX.sort.key, d = EX.sort.dir;
    rows = rows.slice().sort((a, b) => {
      const u = cell(a, k), v = cell(b, k);
      return (u < v ? -1 : u > v ? 1 : 0) * d;
    });
  }
  EX.rows = rows;
  const head = document.querySelector("#front-table thead");
  head.replaceChildren();
  const tr = el("tr");
  for (const c of cols) {
    const arrow = EX.sort.key === c ? (EX.sort.dir > 0 ? " ▲" : " ▼") : "";
    const text = c === "source" || c === "binding";
    const th = el("th", { "data-key": c, class: text ? "text" : "" }, c + arrow);
    th.addEventListener("click", () => {
      EX.sort = { key: c, dir: EX.sort.key === c ? -EX.sort.dir : 1 };
      drawTable(got);
    });
    tr.appendChild(th);
  }
  head.appendChild(tr);
  const body = document.querySelector("#front-table tbody");
  body.replaceChildren(...rows.map((p) => {
    const row = el("tr", { "data-source": String(p.s.index), "data-index": String(p.k) });
    for (const c of cols) {
      const v = cell(p, c);
      row.appendChild(el("td", { "data-col": c, class: typeof v === "string" ? "text" : "" },
                         typeof v === "number" ? fmt(v, 5) : v));
    }
    row.addEventListener("click", () => openCard(p.s.index, "front", p.k));
    return row;
  }));
}

function downloadCsv() {
  const cols = tableColumns();
  const quote = (v) => (typeof v === "string" && /[",\n]/.test(v) ? `"${v.replace(/"/g, '""')}"` : v);
  const lines = [cols.join(",")].concat(EX.rows.map((p) => cols.map((c) => {
    const v = cell(p, c);
    return v === null || v === undefined ? "" : quote(typeof v === "number" ? String(v) : v);
  }).join(",")));
  const link = el("a", { download: `${EX.data.title}_front.csv` });
  link.href = URL.createObjectURL(new Blob([lines.join("\n") + "\n"], { type: "text/csv" }));
  document.body.appendChild(link);
  link.click();
  link.remove();
}

function drawCount(got) {
  const total = EX.visible.reduce((a, i) => a + EX.data.sources[i].frontRows.length, 0);
  const shown = Object.values(got.front).reduce((a, pts) => a + pts.length, 0);
  const box = document.getElementById("count");
  box.innerHTML = `<b id="count-front" data-n="${shown}">${shown}</b> of ${total} front designs ` +
    `left<br>${got.bg.length} acceptable designs off the front drawn` +
    (EX.showBad ? `<br>${got.bad.length} unacceptable designs drawn` : "");
}

function summary() {
  return EX.data.sources.map((s) => `${s.label}: ${s.n_cases} evaluations, ${s.n_acceptable} ` +
    `acceptable, ${s.frontRows.length} on the Pareto front`).join(" · ");
}

function showNothing(status) {
  status.className = "nothing";
  status.replaceChildren(el("p", {}, `${EX.data.nothing}.`));
  const list = el("ul");
  for (const s of EX.data.sources) {
    for (const [reason, n] of Object.entries(s.reasons)) {
      list.appendChild(el("li", {}, `${EX.data.multi ? s.label + ": " : ""}${reason} (${n} designs)`));
    }
  }
  if (list.children.length) status.append(el("p", {}, "Why the designs failed, most often first:"), list);
  document.body.dataset.ready = "nothing";
}

(async function main() {
  const status = document.getElementById("status");
  try {
    EX.data = await loadPayload();
  } catch (err) {
    status.textContent = `Cannot read the page's data: ${err.message}`;
    document.body.dataset.ready = "error";
    return;
  }
  prepare(EX.data);
  document.getElementById("summary").textContent = summary();
  if (EX.data.sources.every((s) => s.frontRows.length === 0)) { showNothing(status); return; }
  status.hidden = true;
  document.getElementById("main").hidden = false;
  document.getElementById("table-section").hidden = false;
  buildSelectors();
  chooseSources();
  buildSliders();
  document.getElementById("show-unacceptable").addEventListener("change", (ev) => {
    EX.showBad = ev.target.checked; redraw();
  });
  document.getElementById("fit-front").addEventListener("change", (ev) => {
    EX.fit = ev.target.checked; redraw();
  });
  document.getElementById("reset").addEventListener("click", resetFilters);
  document.getElementById("download").addEventListener("click", downloadCsv);
  document.getElementById("card-close").addEventListener("click", closeCard);
  await redraw();
  document.body.dataset.ready = "1";
})();
