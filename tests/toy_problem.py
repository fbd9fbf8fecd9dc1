"""A small, fast OpenMDAO problem for the driver and recorder tests (no physics).

Two objectives of two variables (a shifted Schaffer problem), one inequality constraint
``g = x + y >= 0.5``, a batch axis ``num_designs`` like the real model, and an optional
failure region (``x > fail_above`` raises, as a diverging solver would).

Run as a script it is a minimal recording run that a test can kill and resume::

    python toy_problem.py RECORD [--resume] [--generations N] [--pause-in-commit]

``--pause-in-commit`` sleeps in the middle of every HDF5 commit (after the cases were
appended, before the checkpoint) and prints ``writing <generation>``, so that a test can
SIGKILL the process during a write.
"""

from __future__ import annotations

import sys

import numpy as np
import openmdao.api as om

from fowt_mdo.optimise.nsga2 import NSGA2Driver
from fowt_mdo.recorders import HDF5Recorder, load_checkpoint

SPEC = {"pop_size": 12, "generations": 6, "seed": 5}


class ToyComp(om.ExplicitComponent):
    """f1 = x^2 + y, f2 = (x - 2)^2 + y, g = x + y over a batch of designs."""

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per run")
        self.options.declare("fail_above", types=float, default=np.inf,
                             desc="raise when any x exceeds this")

    def setup(self):
        n = self.options["num_designs"]
        for name in ("x", "y"):
            self.add_input(name, shape=n, units=None, desc="design variable")
        for name in ("f1", "f2", "g"):
            self.add_output(name, shape=n, units=None, desc="objective or constraint")
        self.declare_partials("*", "*", method="fd")  # never used: keeps OpenMDAO quiet

    def compute(self, inputs, outputs):
        x, y = inputs["x"], inputs["y"]
        if np.any(x > self.options["fail_above"]):
            raise RuntimeError("toy solver diverged")
        outputs["f1"] = x**2 + y
        outputs["f2"] = (x - 2.0) ** 2 + y
        outputs["g"] = x + y


def build_toy(*, num_designs=1, fail_above=np.inf, pop_size=12, generations=6, seed=5):
    """The toy problem with an NSGA2Driver, set up."""
    prob = om.Problem(reports=False)
    ivc = prob.model.add_subsystem("design", om.IndepVarComp(), promotes=["*"])
    ivc.add_output("x", np.ones(num_designs))
    ivc.add_output("y", np.ones(num_designs))
    prob.model.add_subsystem("toy", ToyComp(num_designs=num_designs,
                                            fail_above=float(fail_above)))
    prob.model.connect("x", "toy.x")
    prob.model.connect("y", "toy.y")
    prob.model.add_design_var("x", lower=-1.0, upper=3.0)
    prob.model.add_design_var("y", lower=0.0, upper=1.0)
    prob.model.add_objective("toy.f1")
    prob.model.add_objective("toy.f2")
    prob.model.add_constraint("toy.g", lower=0.5)
    prob.driver = NSGA2Driver(pop_size=pop_size, generations=generations, seed=seed,
                              num_designs=num_designs)
    return prob


def run_toy(record, *, resume=False, trusted=False, recorder_cls=HDF5Recorder, **options):
    """Run the toy problem recording to ``record``; resume it when asked. Return the problem."""
    spec = {**SPEC, **{k: v for k, v in options.items() if k in SPEC}}
    prob = build_toy(**options)
    rec = recorder_cls(record, run_info={"name": "toy", "specification": spec,
                                         "seed": spec["seed"]}, append=resume)
    prob.driver.add_recorder(rec)
    prob.setup()
    if resume:
        prob.driver.resume_from(load_checkpoint(record), trusted=trusted)
    prob.run_driver()
    prob.cleanup()
    return prob


def _main(argv):
    import argparse
    import time

    parser = argparse.ArgumentParser()
    parser.add_argument("record")
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--generations", type=int, default=SPEC["generations"])
    parser.add_argument("--pause-in-commit", action="store_true")
    args = parser.parse_args(argv)

    class Pausing(HDF5Recorder):
        def _write_generation(self, f, cases, report):
            append_rows(f["cases"], cases)  # half of the write ...
            f.flush()
            print(f"writing {report.generation}", flush=True)
            time.sleep(0.5)  # ... the test kills here ...
            f["cases"].resize(int(f.attrs["n_cases"]), axis=0)  # (not reached if killed)
            super()._write_generation(f, cases, report)

    from fowt_mdo.recorders.schema import append_rows

    cls = Pausing if args.pause_in_commit else HDF5Recorder
    run_toy(args.record, resume=args.resume, recorder_cls=cls, generations=args.generations)


if __name__ == "__main__":
    _main(sys.argv[1:])
