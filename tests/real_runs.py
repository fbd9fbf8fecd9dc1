"""One short NSGA-II run of the real model, made once per test session and shared.

The study is a small box around the thesis's slack example hull (r = 10 m, d = 41.5 m,
T0 = 48.6 t) so that some designs are acceptable and the Pareto set is not empty; the
frequency grid is coarse (30 points) to keep the run to a few seconds.
"""

from __future__ import annotations

import contextlib
import functools
import io
import tempfile
from dataclasses import dataclass
from pathlib import Path

SCRIPT = '''"""Test problem: slack catenary, 200 m, Hs 6 m, around the thesis's slack example."""

import numpy as np

from fowt_mdo.cli import run
from fowt_mdo.study import Study

study = Study(
    "e2e_slack", mooring="slack", water_depth=200.0, hs=6.0,
    radius=(9.0, 10.5), draft=(36.0, 43.0), line_tension_t=(40.0, 60.0),
    pop_size=8, generations=3, seed=7, omega=np.linspace(0.1, 3.5, 30),
)

if __name__ == "__main__":
    run(study)
'''
N_CASES = 24  # 3 generations of 8

#: ``run_problem`` that pauses 60 s after reporting generation 1 (so that a test can kill
#: it then, however fast the model has become); argv as run_problem's
PAUSING_MAIN = """
import sys, time
from fowt_mdo import cli
from fowt_mdo.study import run

progress = run._progress

def pausing(report):
    progress(report)
    if report.generation == 1:
        time.sleep(60)

run._progress = pausing
sys.exit(cli.main(sys.argv[1:]))
"""


@dataclass(frozen=True)
class Reference:
    """The uninterrupted run: its folder, script, exit code and what it printed."""

    folder: Path
    script: Path
    run_dir: Path
    code: int
    stdout: str
    stderr: str


def write_script(folder: Path) -> Path:
    """The test problem script, written into ``folder``."""
    path = Path(folder) / "e2e_slack.py"
    path.write_text(SCRIPT)
    return path


@functools.cache
def reference() -> Reference:
    """Run the test problem once, uninterrupted, through ``run_problem``'s main."""
    from fowt_mdo import cli

    folder = Path(tempfile.mkdtemp(prefix="fowt_mdo_reference_"))
    script = write_script(folder)
    run_dir = folder / "run"
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main([str(script), "--run-dir", str(run_dir)])
    return Reference(folder, script, run_dir, code, out.getvalue(), err.getvalue())


def comparable(run):
    """What must be identical between two runs of the same seed: cases (without wall
    times), populations and the Pareto set."""
    cases = run.cases.drop(columns=["eval_seconds", "time"])
    return cases, run.populations, run.pareto.drop(columns=["eval_seconds", "time"])
