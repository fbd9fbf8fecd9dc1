"""Derivatives of the heavy blocks: matrix-free forward products by a directional difference.

The hydrodynamics, mooring and dynamics blocks have no closed-form derivatives (root
solves of the catenary, the matched-eigenfunction series, the drag iteration and the
resolved frequency grid), and their outputs are large: the coefficients are (n, n_w, 6, 6)
per design batch, and dynamics reads them all. A Jacobian of dynamics with respect to
A(w), B(w), X(w) would have n_w x 84 columns per design, and one of the coefficients with
respect to (radius, draft, depth) millions of entries for a population, allocated at
set-up even when no derivative is ever asked for.

So these blocks are *matrix-free* (:class:`DirectionalFD`): OpenMDAO asks for ``J v`` (forward
mode), and one central difference of ``compute`` along ``v`` gives it, whatever the number of
inputs ``v`` spans: ``J v ~ (f(x + e v) - f(x - e v)) / 2e``. Designs are independent (every
per-design input and output has the design axis first), so each design gets its own step
``e_k`` and one pair of evaluations serves the whole batch: this is the coloring per design
of the issue, by construction; the cost of a product does not grow with the batch.
Nothing is allocated at set-up and ``run_model`` never calls it (NSGA-II and sweeps pay
nothing). Reverse mode would need ``J^T v``, which a difference cannot give: it is refused
in one line (use ``problem.setup(mode="fwd")``; with three design variables per design and
more responses, forward is OpenMDAO's own choice).

The step is relative: per design, ``e_k = step x min over seeded inputs of
max|x| / max|v|`` (an input that is zero counts as 1), so no input moves by more than
``step`` of its own size. The default step 1e-5 balances the O(e^2) truncation of the
central difference against the iteration tolerances of the blocks (drag to 1e-10).
"""

from __future__ import annotations

import fnmatch

import numpy as np
import openmdao.api as om

#: relative step of the directional central difference
FD_STEP = 1e-5


class DirectionalFD:
    """Mixin for an ``om.ExplicitComponent``: ``compute_jacvec_product`` by a central
    difference of ``compute`` along the seed, with a step per design.

    Class attributes: ``SHARED_INPUTS``, inputs without the design axis (scalars and
    matrices shared by the batch; seeding one uses one step for the whole batch);
    ``CONSTANT_OUTPUTS``, piecewise-constant outputs (failure flags) whose derivative is 0.
    """

    SHARED_INPUTS: tuple[str, ...] = ()
    CONSTANT_OUTPUTS: tuple[str, ...] = ()
    fd_step = FD_STEP

    def compute_jacvec_product(self, inputs, d_inputs, d_outputs, mode, *discrete):
        if mode != "fwd":
            raise RuntimeError(f"{self.pathname}: derivatives by directional differences are "
                               "forward mode only: set the problem up with mode='fwd'")
        seeds = {k: np.array(d_inputs[k]) for k in d_inputs if np.any(d_inputs[k])}
        if not seeds:
            return
        n = self.options["num_designs"]
        eps = self._steps(inputs, seeds, n)
        plus, minus = self._evaluate(inputs, seeds, eps), self._evaluate(inputs, seeds, -eps)
        for name in plus:
            if name in d_outputs and name not in self.CONSTANT_OUTPUTS:
                diff = (plus[name] - minus[name]) / (2.0 * self._broadcast(eps, plus[name]))
                d_outputs[name] += np.where(np.isfinite(diff), diff, 0.0)

    @staticmethod
    def _broadcast(eps, arr):
        """The step against an array with the design axis first (or one step for all)."""
        return eps.reshape(eps.shape + (1,) * (arr.ndim - 1)) if eps.ndim else eps

    def _steps(self, inputs, seeds, n):
        """Step per design (n,), or one step (a 0-d array) if a shared input is seeded."""
        shared = any(k in self.SHARED_INPUTS for k in seeds)
        ratios = []
        for k, v in seeds.items():
            x = np.asarray(inputs[k])
            if shared or k in self.SHARED_INPUTS:
                sx, sv = np.max(np.abs(x)), np.max(np.abs(v))
            else:
                sx = np.max(np.abs(x).reshape(n, -1), axis=1)
                sv = np.max(np.abs(v).reshape(n, -1), axis=1)
            with np.errstate(divide="ignore", invalid="ignore"):
                ratios.append(np.where(sv > 0, np.where(sx > 0, sx, 1.0) / sv, np.inf))
        eps = self.fd_step * np.min(np.broadcast_arrays(*ratios), axis=0)
        eps = np.where(np.isfinite(eps), eps, self.fd_step)
        return np.asarray(np.min(eps)) if shared else eps

    def _evaluate(self, inputs, seeds, eps):
        """Outputs of ``compute`` at the inputs moved by ``eps`` along the seeds."""
        moved = {}
        for k in inputs.keys():
            x = np.array(inputs[k], dtype=float)
            if k in seeds:
                x = x + self._broadcast(eps, x) * seeds[k]
            moved[k] = x
        out = {k: np.zeros(np.shape(self._outputs[k])) for k in self._var_rel_names["output"]}
        if self._var_discrete["output"] or self._var_discrete["input"]:
            self.compute(moved, out, {}, {})
        else:
            self.compute(moved, out)
        return out


def forward_only(problem: om.Problem) -> None:
    """Raise in one line if ``problem`` was set up for reverse derivatives (the
    directional differences of :class:`DirectionalFD` are forward mode only)."""
    if problem._mode == "rev":
        raise RuntimeError("fowt_mdo's derivatives are forward mode only: "
                           "problem.setup(mode='fwd')")


class MissingPartialsError(RuntimeError):
    """Derivatives asked of a model with a component on the path from the design variables
    to the responses that declares no partials for some of its inputs on that path."""


def undeclared_partials(model: om.Group) -> list[str]:
    """``"component: input, ..."`` for each component on a path from the design variables
    to the responses (all independent variables and every output if the model has none)
    with inputs on that path that no ``declare_partials`` (``dependent=False`` included)
    names; a matrix-free or approximated component covers all of its inputs."""
    conns = model._conn_global_abs_in2out
    comps = {c.pathname: c for c in model.system_iter(recurse=True, typ=om.ExplicitComponent)}
    comps.update({c.pathname: c for c in model.system_iter(recurse=True, typ=om.ImplicitComponent)})
    owner = {}
    for path, comp in comps.items():
        for io in ("input", "output"):
            for rel in comp._var_rel_names[io]:
                owner[f"{path}.{rel}" if path else rel] = path
    dvs, resp = model.get_design_vars(), model.get_responses()
    sources = ({m["source"] for m in dvs.values()} if dvs else
               {o for o, p in owner.items() if isinstance(comps[p], om.IndepVarComp)})
    reached, needed = set(sources), {m["source"] for m in resp.values()} if resp else None
    for _ in range(len(comps)):  # forward: outputs reachable from the sources
        hit = {owner[i] for i, o in conns.items() if o in reached}
        new = {o for o, p in owner.items() if p in hit and o not in conns}
        if new <= reached:
            break
        reached |= new
    on_path = {i for i, o in conns.items() if o in reached}
    if needed is not None:  # backward: components that feed a response
        feeding = {owner[o] for o in needed}
        for _ in range(len(comps)):
            more = {owner[conns[i]] for i in conns if owner[i] in feeding} - feeding
            if not more:
                break
            feeding |= more
        on_path = {i for i in on_path if owner[i] in feeding}
    missing = []
    for path, comp in comps.items():
        if getattr(comp, "matrix_free", False) or comp._approx_schemes:
            continue
        patterns = [w for _, wrt in comp._declared_partials_patterns for w in
                    ((wrt,) if isinstance(wrt, str) else wrt)]
        names = sorted(i[len(path) + 1:] for i in on_path if owner[i] == path)
        bare = [n for n in names if not any(fnmatch.fnmatchcase(n, p) for p in patterns)]
        if bare:
            missing.append(f"{path}: {', '.join(bare)}")
    return missing


def require_partials(model: om.Group) -> None:
    """Raise :class:`MissingPartialsError`, one line, if :func:`undeclared_partials` finds any."""
    missing = undeclared_partials(model)
    if missing:
        raise MissingPartialsError("derivatives asked for, but these components on the path "
                                   "from the design variables to the responses declare no "
                                   f"partials for: {'; '.join(missing)}")


def design_coloring(problem: om.Problem, of, wrt):
    """A forward total coloring over the design axis for ``compute_totals(of, wrt,
    coloring_info=...)``: designs are independent, so one seed per design variable serves
    every design (3 solves for radius, draft and pretension, whatever the batch), computed
    from the shapes alone (OpenMDAO's dynamic coloring would first difference every column).
    ``of`` and ``wrt`` are variables with the design axis first. For one design the coloring
    saves nothing and OpenMDAO drops it (the same 3 solves, uncolored)."""
    from openmdao.utils.coloring import ColoringMeta, _compute_coloring
    from scipy.sparse import coo_matrix

    n = problem.model.options["num_designs"]
    sizes = [int(np.prod(problem.get_val(name).shape)) for name in of]
    wsizes = [int(np.prod(problem.get_val(name).shape)) for name in wrt]
    rows = np.concatenate([np.repeat(np.arange(n), s // n) for s in sizes])
    cols = np.concatenate([np.repeat(np.arange(n), s // n) for s in wsizes])
    r, c = np.nonzero(rows[:, None] == cols[None, :])
    coloring = _compute_coloring(coo_matrix((np.ones(r.size, bool), (r, c)),
                                            shape=(rows.size, cols.size)), "fwd")
    coloring._row_vars, coloring._row_var_sizes = list(of), sizes
    coloring._col_vars, coloring._col_var_sizes = list(wrt), wsizes
    meta = ColoringMeta()
    meta.coloring = coloring
    return meta
