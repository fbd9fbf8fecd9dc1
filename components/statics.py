"""Statics block: steady surge, heave and pitch under thrust, an implicit component.

The residual is the net steady force of :func:`fowt_mdo.physics.statics.residual` with the nonlinear
mooring force (:func:`fowt_mdo.physics.mooring.system.at_offset`); its Jacobian uses the
mooring stiffness at the current offset.

The component solves itself (``solve_nonlinear``): a Newton iteration per design, batched,
in which a design leaves the iteration once its residual is below tolerance, so that one
design without an equilibrium (say, pitch-unstable) does not make the whole batch iterate
to the limit. ``apply_nonlinear`` and ``linearize`` are those of the same residual, so an
enclosing OpenMDAO Newton solver (or ``check_partials``) sees the same problem. A design
that has not converged after ``maxiter`` iterations keeps its last iterate and is flagged by
the mooring block's equilibrium check.

Derivatives (the implicit function theorem does the rest): the residual's partials with
respect to ``c_hydro``, ``f3``, ``thrust`` and ``moment`` are exact (the residual is linear
in them); with respect to the states and the mooring geometry (radius, draft, depth, line
length and angle) they are central differences of the mooring force, every design moved at
once (one pair of mooring evaluations per variable, whatever the batch). ``solve_linear``
solves the 3x3 system per design, so no assembled Jacobian or DirectSolver is needed, and
``run_model`` (the Newton above) is unchanged.
"""

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import MOORING_TYPES
from fowt_mdo.physics import statics
from fowt_mdo.physics.batching import repeated_rows
from fowt_mdo.physics.mooring import system as mooring

#: inputs that make two rows the same statics problem
_DESIGN_INPUTS = ("radius", "draft", "water_depth", "line_length", "line_angle", "f3")
_STATES = (("surge", "m", 300.0), ("heave", "m", 50.0), ("pitch", "rad", 1.2))
#: largest Newton step per iteration in surge [m], heave [m], pitch [rad]
_MAX_STEP = np.array([20.0, 5.0, 0.1])
#: mooring geometry inputs whose partials are differences of the mooring force
_GEOMETRY = ("radius", "draft", "water_depth", "line_length", "line_angle")
#: relative step of those differences: small, because for a TLP the partials with respect
#: to draft and line length are large and cancel (the length follows the draft), so their
#: truncation errors do not; the tendon and catenary solutions are precise enough for it
_FD_STEP = 1e-8
#: step of the differences with respect to the states [m, m, rad]
_STATE_STEP = 1e-6


class StaticsComp(om.ImplicitComponent):
    """Static offset (surge, heave, pitch) of the waterplane centre under rotor thrust."""

    def initialize(self):
        self.options.declare("num_designs", types=int, default=1, desc="designs per evaluation")
        self.options.declare("mooring", values=MOORING_TYPES, desc="mooring system class")
        self.options.declare("maxiter", types=int, default=30, desc="Newton iterations at most")

    def setup(self):
        n = self.options["num_designs"]
        for name, desc in (("radius", "hull radius"), ("draft", "hull draft"),
                           ("water_depth", "water depth"), ("line_length", "unstretched length")):
            self.add_input(name, shape=n, units="m", desc=desc)
        self.add_input("line_angle", shape=n, units="deg", desc="fairlead-anchor chord angle")
        self.add_input("f3", shape=n, units="N", desc="vertical mooring force at zero offset")
        self.add_input("c_hydro", shape=(n, 6, 6), units=None, desc="hydrostatic restoring")
        self.add_input("thrust", val=0.0, units="N", desc="rotor thrust")
        self.add_input("moment", val=0.0, units="N*m", desc="thrust moment about the waterline")
        for name, units, bound in _STATES:
            self.add_output(name, shape=n, units=units, lower=-bound, upper=bound,
                            desc=f"static {name} offset of the waterplane centre")
        # 3x3 block per design: residual i of design k depends on states j of design k
        ar = np.arange(n)
        dofs = list(statics.STATIC_DOFS)
        for i, (res, _, _) in enumerate(_STATES):
            for st, _, _ in _STATES:
                self.declare_partials(res, st, rows=ar, cols=ar)
            for name in _GEOMETRY:
                self.declare_partials(res, name, rows=ar, cols=ar)
            # -C[dof_i, dof_j] xi_j: entries (k, dof_i, dof_j) of c_hydro, j over the 3 dofs
            self.declare_partials(res, "c_hydro", rows=np.repeat(ar, 3),
                                  cols=(36 * ar[:, None] + 6 * dofs[i] + np.array(dofs)).ravel())
        self.declare_partials("heave", "f3", rows=ar, cols=ar, val=1.0)
        self.declare_partials("surge", "thrust", rows=ar, cols=np.zeros(n, int), val=1.0)
        self.declare_partials("pitch", "moment", rows=ar, cols=np.zeros(n, int), val=1.0)

    def _mooring(self, inputs, outputs, sel=slice(None)):
        xi = statics.offset6(outputs["surge"][sel], outputs["heave"][sel], outputs["pitch"][sel])
        res = mooring.at_offset(
            self.options["mooring"], radius=inputs["radius"][sel], draft=inputs["draft"][sel],
            depth=inputs["water_depth"][sel], angle_deg=inputs["line_angle"][sel],
            line_length=inputs["line_length"][sel], offset=xi)
        return xi, res

    def solve_nonlinear(self, inputs, outputs):
        """Batched Newton, per-design convergence and step limits; rows of the same design
        (other sea states) are solved once and copied."""
        first, inverse = repeated_rows(*(inputs[k] for k in _DESIGN_INPUTS))
        self._guess(inputs, outputs, first)
        self._newton(inputs, outputs, first)
        for name, _, _ in _STATES:
            outputs[name] = outputs[name][first][inverse]

    def _newton(self, inputs, outputs, active):
        thrust, moment = inputs["thrust"][0], inputs["moment"][0]
        for _ in range(self.options["maxiter"]):
            xi, res = self._mooring(inputs, outputs, active)
            c = inputs["c_hydro"][active]
            r = statics.residual(offset=xi, mooring_force=res["force"], f3=inputs["f3"][active],
                                 c_hydro=c, thrust=thrust, moment=moment)
            done = statics.converged(r, thrust=thrust, moment=moment)
            active, r, jac = active[~done], r[~done], statics.jacobian(
                mooring_stiffness=np.nan_to_num(res["stiffness"][~done]), c_hydro=c[~done])
            if active.size == 0:
                return
            ok = np.isfinite(r).all(axis=1) & (np.abs(np.linalg.det(jac)) > 0)
            step = np.zeros_like(r)
            step[ok] = -np.linalg.solve(jac[ok], r[ok][..., None])[..., 0]
            # scale the whole step of a design so that no dof moves more than its limit
            scale = np.max(np.abs(step) / _MAX_STEP, axis=1)
            step /= np.maximum(scale, 1.0)[:, None]
            for col, (name, _, bound) in enumerate(_STATES):
                outputs[name][active] = np.clip(outputs[name][active] + step[:, col],
                                                -bound, bound)

    def apply_nonlinear(self, inputs, outputs, residuals):
        xi, res = self._mooring(inputs, outputs)
        r = statics.residual(offset=xi, mooring_force=res["force"], f3=inputs["f3"],
                             c_hydro=inputs["c_hydro"], thrust=inputs["thrust"][0],
                             moment=inputs["moment"][0])
        r = np.where(np.isfinite(r), r, 0.0)
        for col, (name, _, _) in enumerate(_STATES):
            residuals[name] = r[:, col]

    def linearize(self, inputs, outputs, partials):
        """Partials of the residual. With respect to the states, differences of the mooring
        force (the stiffness at the offset that the Newton iteration uses is the symmetric
        one, a few tenths of a percent off ``-dF/dxi`` in surge-heave for the catenaries)."""
        xi, _ = self._mooring(inputs, outputs)
        c = inputs["c_hydro"]
        idx = list(statics.STATIC_DOFS)
        jac = np.empty((len(xi), 3, 3))
        for j, (sname, _, _) in enumerate(_STATES):
            jac[:, :, j] = self._force_derivative(inputs, outputs, sname) - c[:, idx, idx[j]]
        self._state_jac = jac
        for i, (rname, _, _) in enumerate(_STATES):
            for j, (sname, _, _) in enumerate(_STATES):
                partials[rname, sname] = jac[:, i, j]
            partials[rname, "c_hydro"] = -xi[:, idx].ravel()
        for name in _GEOMETRY:
            df = self._force_derivative(inputs, outputs, name)
            for i, (rname, _, _) in enumerate(_STATES):
                partials[rname, name] = df[:, i]

    def _force_derivative(self, inputs, outputs, name):
        """d(mooring force in surge, heave, pitch)/d(input or state ``name``), (n, 3):
        central differences with every design moved at once by its own relative step."""
        state = name in outputs
        x = (outputs if state else inputs)[name]
        h = (_STATE_STEP if state else _FD_STEP) * np.maximum(np.abs(x), 1.0)
        forces = []
        for sign in (1.0, -1.0):
            moved_in = {k: inputs[k] for k in _GEOMETRY}
            moved_out = {k: outputs[k] for k, _, _ in _STATES}
            (moved_out if state else moved_in)[name] = x + sign * h
            forces.append(self._mooring(moved_in, moved_out)[1]["force"][:, list(statics.STATIC_DOFS)])
        return np.nan_to_num((forces[0] - forces[1]) / (2.0 * h[:, None]))

    def solve_linear(self, d_outputs, d_residuals, mode):
        """The 3x3 state Jacobian of each design (from ``linearize``), solved per design;
        a singular one (no equilibrium: flagged) gives zero."""
        jac = self._state_jac if mode == "fwd" else np.swapaxes(self._state_jac, 1, 2)
        src, dst = (d_residuals, d_outputs) if mode == "fwd" else (d_outputs, d_residuals)
        rhs = np.stack([src[name] for name, _, _ in _STATES], axis=1)
        ok = np.isfinite(jac).all(axis=(1, 2)) & (np.abs(np.linalg.det(jac)) > 0)
        sol = np.zeros_like(rhs)
        sol[ok] = np.linalg.solve(jac[ok], rhs[ok][..., None])[..., 0]
        for col, (name, _, _) in enumerate(_STATES):
            dst[name] = sol[:, col]

    def guess_nonlinear(self, inputs, outputs, residuals):
        """Start Newton from the linear offset with the zero-offset stiffness."""
        self._guess(inputs, outputs, slice(None))

    def _guess(self, inputs, outputs, sel):
        zero = np.zeros_like(inputs["radius"])
        _, res = self._mooring(inputs, {"surge": zero, "heave": zero, "pitch": zero}, sel)
        x0 = statics.linear_guess(stiffness0=np.nan_to_num(res["stiffness"]),
                                  c_hydro=inputs["c_hydro"][sel], thrust=inputs["thrust"][0],
                                  moment=inputs["moment"][0])
        for col, (name, _, bound) in enumerate(_STATES):
            outputs[name][sel] = np.clip(x0[:, col], -bound, bound)
