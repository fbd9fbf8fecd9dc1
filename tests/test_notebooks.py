"""The notebooks run top to bottom and show the library's numbers (nbclient, small inputs).

Each notebook is executed once (``FOWT_MDO_SMALL=1``: notebook 02 runs a 4-design sweep and
an 8 x 3 NSGA-II run); its printed and tabulated outputs are then compared with the same
quantities computed here through the library's public functions, at the precision the
notebook prints them: pandas shows 6 significant digits (rel 1e-5), the notebooks' own
prints state theirs (half a unit of the last printed digit). Every figure must be shown.
"""

import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fowt_mdo.constants import default_omega
from fowt_mdo.optimise.pareto import OBJECTIVE_COLUMNS, hypervolume, non_dominated
from fowt_mdo.physics import waves
from fowt_mdo.physics.criteria import CONSTRAINT_NAMES
from fowt_mdo.recorders import read_run
from fowt_mdo.study.evaluate import evaluate_designs
from fowt_mdo.study.grid import thesis_grid

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
PRINTED = 1e-5  # relative: pandas' 6 significant digits
PRINTED_ABS = 5e-7  # pandas' display precision: 6 digits after the point (0.024736)
#: the worked example as notebook 01 sets it up (Tracy 2007 section 2)
EXAMPLE = {"radius_m": 10.0, "draft_m": 29.125, "water_depth_m": 200.0, "mooring": "tlp",
           "line_tension_t": 488.0, "line_angle_deg": 90.0, "hs_m": 6.0}
#: notebook 02's FOWT_MDO_SMALL plan: its case, grid and NSGA-II settings
CASE, RADII, N_VOLUMES, POP, GENERATIONS = ("slack", 200.0, 6.0), (8.0, 12.0), 2, 8, 3


def _execute(name, folder):
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    with pytest.MonkeyPatch.context() as mp:  # the kernel inherits this environment
        mp.setenv("FOWT_MDO_SMALL", "1")
        mp.delenv("MPLBACKEND", raising=False)  # the kernel's inline backend shows figures
        nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                resources={"metadata": {"path": str(folder)}}).execute()
    return [c for c in nb.cells if c.cell_type == "code"]


def _cell(cells, marker):
    """The one code cell whose source contains ``marker``."""
    found = [c for c in cells if marker in c.source]
    assert len(found) == 1, marker
    return found[0]


def _stdout(cell):
    return "".join(o.text for o in cell.outputs if o.output_type == "stream")


class _Table(HTMLParser):
    """The cells of pandas' HTML table: rows of header/body, each a list of strings."""

    def __init__(self):
        super().__init__()
        self.head, self.body, self._part, self._row, self._cell = [], [], None, None, None

    def handle_starttag(self, tag, attrs):
        if tag in ("thead", "tbody"):
            self._part = self.head if tag == "thead" else self.body
        elif tag == "tr":
            self._row = []
        elif tag in ("th", "td"):
            self._cell = ""

    def handle_endtag(self, tag):
        if tag in ("th", "td"):
            self._row.append(self._cell.strip())
            self._cell = None
        elif tag == "tr":
            self._part.append(self._row)

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


def _table(cell) -> pd.DataFrame:
    """The DataFrame a cell displays, read back from its HTML (index as strings)."""
    html = [o.data["text/html"] for o in cell.outputs if "text/html" in o.get("data", {})]
    assert len(html) == 1
    parser = _Table()
    parser.feed(html[0])
    table = pd.DataFrame([row[1:] for row in parser.body], index=[row[0] for row in parser.body],
                         columns=parser.head[0][1:])
    return table.apply(lambda col: pd.to_numeric(col, errors="coerce")
                       if col.str.fullmatch(r"[-+.\deE]+|NaN").all() else col)


def _figures(cell) -> int:
    return sum("image/png" in o.get("data", {}) for o in cell.outputs)


# ------------------------------------------------------------- 01: the worked example
@pytest.fixture(scope="module")
def worked_example(tmp_path_factory):
    return _execute("01_worked_example.ipynb", tmp_path_factory.mktemp("nb01"))


@pytest.fixture(scope="module")
def example():
    return evaluate_designs(pd.DataFrame([EXAMPLE])).iloc[0]


def test_worked_example_tables_are_the_library_numbers(worked_example, example, thesis_example):
    ours = _table(_cell(worked_example, "platform.steel_mass"))["ours"]
    np.testing.assert_allclose(ours.to_numpy(), [example.steel_mass_t, example.concrete_mass_t,
                                                 example.concrete_height_m, 8 * 488.0],
                               rtol=PRINTED)  # F3 of eight vertical tendons: 8 T0
    freq = _table(_cell(worked_example, "natural_frequencies"))
    np.testing.assert_allclose(freq["ours"], example[["wn_surge", "wn_heave", "wn_pitch"]]
                               .to_numpy(float), rtol=PRINTED)
    t7 = thesis_example["natural_frequencies_table_7_rad_s"]
    assert list(freq["thesis"]) == [t7["surge"], t7["heave"], t7["pitch"]]
    rms = _table(_cell(worked_example, "rms_motion"))["ours"]
    np.testing.assert_allclose(rms.to_numpy(), example[[
        "rms_surge_m", "rms_heave_m", "rms_pitch_deg", "nacelle_rms_acc_g", "windward_rms_t",
        "leeward_rms_t", "free_surface_rms_m"]].to_numpy(float), rtol=PRINTED, atol=PRINTED_ABS)


def test_worked_example_prints_the_spectrum_margins_and_objectives(worked_example, example):
    text = _stdout(_cell(worked_example, "rms_motion"))
    m0, peak = map(float, re.search(r"m0 = ([\d.]+) m\^2 .* peak at ([\d.]+) rad/s", text).groups())
    omega = default_omega()
    s = waves.spectrum("pm", omega, hs=6.0)
    assert abs(m0 - np.trapezoid(s, omega)) <= 5e-4 and abs(peak - omega[s.argmax()]) <= 5e-3
    lines = _stdout(_cell(worked_example, "merit.margins")).splitlines()
    margins = dict(line.split() for line in lines[:len(CONSTRAINT_NAMES)])
    assert list(margins) == list(CONSTRAINT_NAMES)
    for name, value in margins.items():  # printed to 3 decimals
        assert abs(float(value) - example[f"margin_{name}"]) <= 5e-4 + 1e-12, name
    verdict, _, reason = lines[len(CONSTRAINT_NAMES)].partition(" | ")
    assert verdict == f"acceptable: {bool(example.acceptable)}"
    assert reason == (example.reason or "all constraints hold")
    acc, disp, tension = map(float, re.fullmatch(
        r"objectives: ([\d.]+) g, ([\d.]+) t, ([\d.]+) t", lines[-1]).groups())
    assert abs(acc - example.nacelle_rms_acc_g) <= 5e-5
    assert abs(disp - example.displacement_t) <= 0.5
    assert abs(tension - max(example.windward_max_t, example.leeward_max_t)) <= 0.5


def test_worked_example_shows_its_figures(worked_example):
    plots = [c for c in worked_example if "plt.subplots" in c.source]
    assert len(plots) == 2 and all(_figures(c) == 1 for c in plots)


# ------------------------------------------------------------- 02: the Pareto fronts
@pytest.fixture(scope="module")
def pareto_fronts(tmp_path_factory):
    return _execute("02_pareto_fronts.ipynb", tmp_path_factory.mktemp("nb02"))


@pytest.fixture(scope="module")
def sweep_ours():
    """The notebook's sweep, evaluated here row by row: by convention, acceptable and front
    (the thesis study's case in the thesis's physics, as the notebook runs it)."""
    grid = thesis_grid(CASE[0], water_depth=CASE[1], hs=CASE[2], radii=RADII, n_volumes=N_VOLUMES)
    out = {}
    for convention in ("system", "thesis"):
        rows = evaluate_designs(grid.drop(columns=["hull", "level"]), physics="thesis",
                                stability_convention=convention)
        rows["max_tension_t"] = rows[["windward_max_t", "leeward_max_t"]].max(axis=1)
        ok = rows.acceptable.to_numpy(bool)
        out[convention] = rows, ok, non_dominated(rows[list(OBJECTIVE_COLUMNS)].to_numpy(), ok)
    return grid, out


def test_pareto_notebook_counts_and_front_are_the_library_numbers(pareto_fronts, sweep_ours):
    grid, by_convention = sweep_ours
    rows, ok, front = by_convention["system"]
    records = _table(_cell(pareto_fronts, "sweep_rec, nsga_rec"))
    sweep, nsga = records.iloc[0], records.iloc[1]
    assert (sweep.evaluations, sweep.acceptable, sweep["on the front"]) == (
        len(grid), ok.sum(), front.sum())
    assert nsga.evaluations == POP * GENERATIONS
    assert nsga["on the front"] <= nsga.acceptable <= nsga.evaluations
    assert list(records.status) == ["complete", "complete"]
    shown = _table(_cell(pareto_fronts, "front_s.head"))
    assert [int(i) for i in shown.index] == list(np.flatnonzero(front))  # case id = grid row
    np.testing.assert_allclose(shown[["radius_m", "draft_m", *OBJECTIVE_COLUMNS]],
                               rows.loc[front, ["radius_m", "draft_m", *OBJECTIVE_COLUMNS]],
                               rtol=PRINTED)
    hv = _table(_cell(pareto_fronts, "hypervolume(front_s)"))
    assert hv.loc["sweep", "front size"] == front.sum()
    assert hv.loc["sweep", "hypervolume"] == pytest.approx(hypervolume(rows[front]), rel=PRINTED)
    assert hv.loc["NSGA-II", "front size"] == nsga["on the front"]
    assert (hv["on the joint front"] <= hv["front size"]).all()
    conv = _table(_cell(pareto_fronts, "conventions.csv"))["designs"]
    for convention, (_, ok_c, front_c) in by_convention.items():
        assert conv[f"acceptable_{convention}"] == ok_c.sum()
        assert conv[f"pareto_{convention}"] == front_c.sum()


def test_pareto_notebook_nsga_run_is_the_library_run(pareto_fronts, tmp_path):
    """The same seeded NSGA-II run, made here: the notebook reports its numbers."""
    from fowt_mdo.study.campaign import ThesisStudy, run_nsga
    from fowt_mdo.study.report import report_table

    plan = ThesisStudy(pop_size=POP, generations=GENERATIONS, radii=RADII, n_volumes=N_VOLUMES)
    run_nsga(plan.case_study(*CASE), tmp_path)
    run = read_run(tmp_path / "record.h5")
    records = _table(_cell(pareto_fronts, "sweep_rec, nsga_rec"))
    assert (records.iloc[1].evaluations, records.iloc[1].acceptable) == (
        len(run.cases), run.cases.acceptable.sum())
    hv = _table(_cell(pareto_fronts, "hypervolume(front_s)"))
    assert hv.loc["NSGA-II", "hypervolume"] == pytest.approx(
        hypervolume(report_table(run.pareto)), rel=PRINTED, abs=1e-12)


def test_pareto_notebook_shows_its_figure(pareto_fronts):
    assert _figures(_cell(pareto_fronts, "plt.subplots")) == 1
