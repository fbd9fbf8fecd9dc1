"""Build the OpenMDAO problem of one mooring class (the model every interface shares)."""

from __future__ import annotations

import contextlib
import functools
import logging

import numpy as np
import openmdao.api as om

from fowt_mdo.constants import N_RESOLVED, WIND_SPEED, default_omega, resolved_base_omega
from fowt_mdo.physics import conventions

logger = logging.getLogger(__name__)
#: said once, at INFO, when numba starts compiling (a fresh install, an upgraded numba)
COMPILING = "compiling the numerical kernels (once per installation, ~30 s)..."


def build_problem(*, mooring, num_designs=1, omega=None, hydro_backend="analytic",
                  spectrum="pm", tp=None, reports=False, comm=None, physics="best",
                  wind_speed=WIND_SPEED, grid_points=N_RESOLVED, **options) -> om.Problem:
    """An ``om.Problem`` whose model is :class:`fowt_mdo.components.group.FOWTGroup` (not set up).

    ``physics``: ``"best"`` (default) or ``"thesis"`` (:mod:`fowt_mdo.physics.conventions`);
    ``options``: its overrides (``rotor``, ``grid``, ``natural_frequencies``, ``wall_wave``,
    ``cd_side``, ``cd_keel``, ``stability_convention``) and the other criteria options
    (``pitch_sigma``, ``static_pitch_classes``); ``wind_speed`` [m/s] of the rotor's
    operating point; ``grid_points`` of a resolved grid. ``omega``: the common frequency
    grid [rad/s]; default the uniform 80 points of the thesis's grid
    (:func:`fowt_mdo.constants.default_omega`), or with the resolved grid its 60-point base
    (:func:`fowt_mdo.constants.resolved_base_omega`), which the coefficients are solved on.
    ``comm``: the problem's communicator; None: :func:`fowt_mdo.optimise.mpi.model_comm`
    (``MPI.COMM_SELF`` on every rank under ``mpirun``, a serial one otherwise, so that an
    installed mpi4py does not initialise MPI in every process).
    """
    from fowt_mdo.components.group import FOWTGroup
    from fowt_mdo.optimise import mpi as driver_mpi

    load_compiled_kernels()
    chosen = conventions.resolve(physics, **{k: options.pop(k) for k in list(options)
                                             if k in conventions.CHOICES})
    if omega is not None:
        w = np.asarray(omega, float)
    else:
        w = resolved_base_omega() if chosen["grid"] == "resolved" else default_omega()
    group = FOWTGroup(num_designs=int(num_designs), mooring=mooring, omega=w,
                      hydro_backend=hydro_backend, spectrum=spectrum,
                      tp=None if tp is None else float(tp), wind_speed=float(wind_speed),
                      grid_points=int(grid_points), **chosen, **options)
    return om.Problem(model=group, reports=reports,
                      comm=driver_mpi.model_comm() if comm is None else comm)


@functools.cache
def load_compiled_kernels() -> None:
    """Load the compiled hydrodynamic and catenary kernels into this process, once.

    numba loads a kernel's cached machine code at its first call (on a fresh install it
    compiles them first and caches the result next to the modules). Doing that when a
    problem is built puts it with the other set-up costs (imports, ``setup``) instead of
    inside the first evaluation, where it would make the first generation of an
    optimisation, and every rank's share of it under ``mpirun``, look slower than it is
    (the measurements: ``benchmarks/history_study.md``). One tiny evaluation of each path,
    through the same functions the model calls. When numba has to compile (its cache is
    cold or stale), :data:`COMPILING` is logged first (rank 0 only under ``mpirun``), so
    that a first run does not sit silent for half a minute.
    """
    from fowt_mdo.optimise import mpi as driver_mpi
    from fowt_mdo.physics.hydrodynamics import batch_coefficients
    from fowt_mdo.physics.mooring import system as mooring

    notice = contextlib.nullcontext() if driver_mpi.is_worker() else announce_compilation()
    with notice:
        batch_coefficients([10.0], [20.0], [200.0], default_omega(8))
        for kind in ("tlp", "slack"):
            length = 180.0 if kind == "tlp" else 400.0
            mooring.at_offset(kind, radius=np.array([10.0]), draft=np.array([20.0]),
                              depth=np.array([200.0]),
                              angle_deg=np.array([90.0 if kind == "tlp" else 45.0]),
                              line_length=np.array([length]), offset=np.zeros((1, 6)))


@contextlib.contextmanager
def announce_compilation(message: str = COMPILING):
    """Log ``message`` once, at INFO, if numba starts compiling a function in the block.

    numba broadcasts ``"numba:compile"`` only when it compiles (a cache miss), not when it
    loads machine code from its cache, so a warm start stays silent.
    """
    from numba.core import event

    class Notice(event.Listener):
        said = False

        def on_start(self, ev):
            if not self.said:
                self.said = True
                logger.info(message)

        def on_end(self, ev):
            pass

    with event.install_listener("numba:compile", Notice()):
        yield
