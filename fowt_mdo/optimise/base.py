"""What both drivers share: the case context a recorder sees, the generation report it
commits, a model run's rows, and the driver declarations and listener calls.

:class:`fowt_mdo.optimise.nsga2.NSGA2Driver` and :class:`fowt_mdo.optimise.sweep.SweepDriver` hand
their recorders the same :class:`CaseContext` per evaluated design and the same
:class:`GenerationReport` per generation (a sweep's batch), so the HDF5 recorder, resume
and the reader serve both.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class CaseContext:
    """What the driver is evaluating, for recorders (``driver.case_context``).

    Attributes
    ----------
    generation : int
        Generation being evaluated (1 = the initial population).
    case_ids : numpy.ndarray
        Case number of each real design of this model run (rows beyond are padding).
    error : str
        ``''``, or the exception the model run raised (``"Type: message"``).
    eval_seconds : float
        Wall time of this model run divided by its number of real designs [s].
    """

    generation: int = 0
    case_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    error: str = ""
    eval_seconds: float = 0.0


@dataclass
class GenerationReport:
    """One completed generation, as handed to recorders and listeners.

    Attributes
    ----------
    generation, n_generations : int
        The generation just completed (1-based) and the total planned.
    n_eval, n_feasible : int
        Evaluations and feasible evaluations so far (the whole run, resumed or not).
    front_size : int
        Feasible non-dominated designs in the current population.
    elapsed, eta : float
        Wall time of this session so far and its estimate of the time left [s].
    population : dict of numpy.ndarray
        ``case_id``, ``rank`` and ``crowding`` of the surviving population.
    pareto_ids : numpy.ndarray
        Case numbers of the feasible non-dominated designs of the population.
    checkpoint : bytes
        The pickled pymoo algorithm after this generation.
    final : bool
        True for the last generation of the run.
    """

    generation: int
    n_generations: int
    n_eval: int
    n_feasible: int
    front_size: int
    elapsed: float
    eta: float
    population: dict
    pareto_ids: np.ndarray
    checkpoint: bytes
    final: bool


@dataclass
class ModelRun:
    """One model run over consecutive designs of a population, as its results travel.

    Attributes
    ----------
    ids : numpy.ndarray
        Case numbers of its (real, not padding) designs.
    desvars : dict
        Design variable values by driver name, ``(n, width)`` arrays in model units.
    responses : dict or None
        ``{"f": objectives, "c": constraints}``, each ``(n, width)`` arrays by driver name;
        None when the run raised.
    error : str
        ``''``, or the exception the run raised (``"Type: message"``).
    seconds : float
        Wall time of the run divided by its number of designs [s].
    """

    ids: np.ndarray
    desvars: dict
    responses: dict | None
    error: str = ""
    seconds: float = 0.0


def notify(driver, report) -> None:
    """Hand a generation's report to the driver's committing recorders, then its listeners."""
    for recorder in driver._rec_mgr:
        commit = getattr(recorder, "commit_generation", None)
        if commit is not None:
            commit(report)
    for listener in driver._listeners:
        listener(report)


def declare_supports(driver, *, optimization: bool) -> None:
    """What our gradient-free, constrained, multi-objective drivers support."""
    sup = driver.supports
    sup["optimization"] = optimization
    for key in ("inequality_constraints", "equality_constraints", "two_sided_constraints",
                "multiple_objectives"):
        sup[key] = True
    for key in ("gradients", "integer_design_vars", "distributed_design_vars"):
        sup[key] = False
    sup._read_only = True
