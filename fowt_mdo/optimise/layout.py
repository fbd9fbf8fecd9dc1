"""Where each of a driver's OpenMDAO variables sits in one design's vector.

A model with option ``num_designs = n`` gives every design variable, objective and
constraint a leading axis of ``n`` designs, so a variable of size ``n * w`` holds ``w``
values per design. :class:`Layout` lists, for each of the four vectors of one design, the
variables' slots (``x``: design variables; ``f``: objectives; pymoo's ``g`` and ``h``:
inequality and equality constraints), and turns the responses of model runs into pymoo's
``F``, ``G <= 0`` and ``H = 0``. Constraints go to NSGA-II as constraints (its survival and
tournament rank by constraint violation first: Deb, Pratap, Agarwal and Meyarivan, IEEE
Trans. Evol. Comput. 6(2), 2002), never as penalties on the objectives: ``lower=L`` becomes
``G = L - value``, ``upper=U`` becomes ``G = value - U``, ``equals=E`` becomes ``H = value - E``.

Drivers work in model units: a scaled variable (``ref``, ``scaler``, ...) is refused, and
NSGA-II's operators act relative to the bounds anyway.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: objective and constraint value given to a design whose model run failed or whose outputs
#: are not finite (pymoo needs finite numbers; a violation this large ranks the design
#: behind every real one)
FAILED_VALUE = 1.0e30


@dataclass
class Slot:
    """Where one OpenMDAO variable sits in a design's vector."""

    name: str
    start: int
    width: int
    kind: str = ""          # constraints: 'lower', 'upper' or 'equals'
    bound: np.ndarray | None = None


class Layout:
    """The slots of a driver's design variables, objectives and constraints.

    Parameters
    ----------
    driver : openmdao.core.driver.Driver
        A set-up driver (its ``_designvars``, ``_objs`` and ``_cons`` are read) with option
        ``num_designs``.

    Attributes
    ----------
    slots : dict of list of Slot
        ``x``, ``f``, ``g`` and ``h``, each in the driver's order of the variables.
    xl, xu : numpy.ndarray
        Lower and upper bounds of a design's vector ``x``.
    """

    def __init__(self, driver):
        self._owner = driver.msginfo
        self._nb = driver.options["num_designs"]
        self.slots = {"x": [], "f": [], "g": [], "h": []}
        xl, xu = [], []
        for name, meta in driver._designvars.items():
            width = self._add("x", name, self._width_of(name, meta, "design variable"))
            xl.append(self._first_design(meta["lower"], width))
            xu.append(self._first_design(meta["upper"], width))
        for name, meta in driver._objs.items():
            self._add("f", name, self._width_of(name, meta, "objective"))
        for name, meta in driver._cons.items():
            width = self._width_of(name, meta, "constraint")
            bounds = ([("equals", meta["equals"])] if meta["equals"] is not None else
                      [(k, meta[k]) for k in ("lower", "upper") if meta[k] is not None
                       and np.all(np.isfinite(meta[k]))])
            for kind, bound in bounds:
                self._add("h" if kind == "equals" else "g", name, width, kind,
                          self._first_design(bound, width))
        if not self.slots["x"]:
            raise RuntimeError(f"{self._owner}: the problem has no design variables")
        if not self.slots["f"]:
            raise RuntimeError(f"{self._owner}: the problem has no objective")
        self.xl, self.xu = np.concatenate(xl), np.concatenate(xu)

    def _width_of(self, name, meta, what) -> int:
        """Values per design of variable ``name``, refusing a scaled one."""
        for attr, identity in (("total_scaler", 1.0), ("total_adder", 0.0)):
            if meta.get(attr) is not None and np.any(np.asarray(meta[attr]) != identity):
                raise RuntimeError(f"{self._owner}: {what} '{name}' is scaled; "
                                   "the driver works in model units")
        if meta["size"] % self._nb:
            raise RuntimeError(f"{self._owner}: {what} '{name}' has size {meta['size']}, "
                               f"not a multiple of num_designs={self._nb}")
        return meta["size"] // self._nb

    def _add(self, key, name, width, kind="", bound=None) -> int:
        """Append a slot of ``width`` values for variable ``name`` to ``slots[key]``."""
        self.slots[key].append(Slot(name, self.width(key), width, kind, bound))
        return width

    def _first_design(self, value, width) -> np.ndarray:
        """A bound given for the whole batch, as the ``width`` values of its first design."""
        return np.broadcast_to(np.asarray(value, float), (self._nb * width,))[:width]

    def width(self, key) -> int:
        """Length of one design's vector ``key`` (``x``, ``f``, ``g`` or ``h``)."""
        return sum(s.width for s in self.slots[key])

    def pymoo_rows(self, responses) -> tuple:
        """F, G and H (pymoo's ``G <= 0``, ``H = 0``) of the designs of one model run.

        Parameters
        ----------
        responses : dict
            :attr:`fowt_mdo.optimise.base.ModelRun.responses` of a run that did not raise.

        Returns
        -------
        tuple of numpy.ndarray
            ``(n, width)`` arrays of the run's ``n`` designs.
        """
        n = len(next(iter(responses["f"].values())))
        out = []
        for key in ("f", "g", "h"):
            arr = np.empty((n, self.width(key)))
            for s in self.slots[key]:
                val = responses["f" if key == "f" else "c"][s.name]
                if s.kind == "lower":
                    val = s.bound - val
                elif s.kind in ("upper", "equals"):
                    val = val - s.bound
                arr[:, s.start:s.start + s.width] = val
            out.append(arr)
        return tuple(out)

    def population_values(self, runs, first_id, n) -> tuple:
        """F, G and H of ``n`` designs numbered from ``first_id``, from their model runs.

        A design whose run raised, or with a value that is not finite, gets
        :data:`FAILED_VALUE` for its non-finite values and a constraint violation of at
        least :data:`FAILED_VALUE`: it is never acceptable to NSGA-II.
        """
        f = np.full((n, self.width("f")), np.nan)
        g = np.full((n, self.width("g")), np.nan)
        h = np.full((n, self.width("h")), np.nan)
        for run in runs:
            if run.responses is not None:
                rows = run.ids - first_id
                f[rows], g[rows], h[rows] = self.pymoo_rows(run.responses)
        failed = ~(np.all(np.isfinite(f), axis=1) & np.all(np.isfinite(g), axis=1)
                   & np.all(np.isfinite(h), axis=1))
        for arr in (f, g, h):
            arr[~np.isfinite(arr)] = FAILED_VALUE
        if g.shape[1]:
            g[failed] = np.maximum(g[failed], FAILED_VALUE)
        elif h.shape[1]:
            h[failed] = FAILED_VALUE
        return f, g, h
