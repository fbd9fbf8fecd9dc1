"""Seeded irregular waves: elevation, exciting force and drag-strip kinematics in time.

A wave record of period ``T`` is the sum of components at ``w_k = k dw``, ``dw = 2 pi / T``,
over the frequency domain's band (:data:`fowt_mdo.constants.OMEGA_MIN` to ``OMEGA_MAX``),
with the deterministic amplitudes ``a_k = sqrt(2 S(w_k) dw)`` of the spectrum
(:func:`fowt_mdo.physics.waves.spectrum`) and phases drawn uniformly from
``numpy.random.default_rng(seed)`` (the random-phase model, e.g. Tucker et al. 1984; the
same seed gives the same record bit for bit). Every linear quantity ``q`` with transfer
function ``H_q(w)`` per unit wave amplitude is then ``Re sum_k H_q(w_k) a_k e^{i(w_k t + p_k)}``
(``Re[. e^{iwt}]``, the crest at x = 0 as in the hydrodynamics), evaluated by one inverse
real FFT on the record's time grid. Over one full period the record's variance of ``q`` is
exactly ``sum_k |H_q|^2 a_k^2 / 2``, the frequency domain's integral on the record's own
grid: there is no sampling variance, only the difference between that sum and the
integral (smaller the longer the record).

Transfer functions: the exciting force ``X(w)`` of the cylinder solver (cubic spline of its
fit grid, :mod:`.retardation`), the undisturbed velocities at the side strips and the keel
(:func:`fowt_mdo.physics.drag.wave_velocities`, the frequency domain's own geometry).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from fowt_mdo.constants import OMEGA_MAX, OMEGA_MIN
from fowt_mdo.physics import drag, waves


@dataclass(frozen=True)
class WaveRecord:
    """One record on the time grid ``t`` (n,) of step ``dt`` over its period ``duration``:
    ``elevation`` (n,) at x = 0, ``force`` (n, 3) exciting force in surge, heave, pitch,
    ``strip_velocity`` (n, q) at the drag strips, ``keel_velocity`` (n,); the components
    ``omega`` (k,), ``amplitude`` (k,), ``phase`` (k,)."""

    t: np.ndarray
    dt: float
    duration: float
    elevation: np.ndarray
    force: np.ndarray
    strip_velocity: np.ndarray
    keel_velocity: np.ndarray
    omega: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray


def components(*, duration, spectrum="pm", hs, tp=None, seed, band=(OMEGA_MIN, OMEGA_MAX)):
    """Frequencies, amplitudes and seeded phases of a record of period ``duration`` [s]."""
    if not (np.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration!r}")
    if not (np.isfinite(hs) and hs >= 0):
        raise ValueError(f"hs must be a non-negative wave height [m], got {hs!r}")
    dw = 2.0 * np.pi / duration
    k = np.arange(int(np.ceil(band[0] / dw)), int(np.floor(band[1] / dw)) + 1)
    if k.size == 0:
        raise ValueError(f"duration {duration:g} s puts no component in the band {band} rad/s")
    w = k * dw
    amp = (np.sqrt(2.0 * waves.spectrum(spectrum, w, hs=hs, tp=tp) * dw) if hs > 0
           else np.zeros(w.size))
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, w.size)
    return k, w, amp, phase


def synthesise(k, transfer, amplitude, phase, n_samples):
    """``Re sum H a e^{i(w t + p)}`` on ``n_samples`` equal steps of one period: ``transfer``
    (n_k, ...) complex at the integer harmonics ``k``; returns (n_samples, ...)."""
    if 2 * int(k.max()) >= n_samples:
        raise ValueError(f"{n_samples} samples do not resolve harmonic {int(k.max())} "
                         "(the time step is too long for the band)")
    spec = np.zeros((n_samples // 2 + 1,) + transfer.shape[1:], complex)
    c = transfer * (amplitude * np.exp(1j * phase)).reshape((-1,) + (1,) * (transfer.ndim - 1))
    spec[k] = c
    return np.fft.irfft(spec, n=n_samples, axis=0) * (n_samples / 2.0)


def wave_record(*, duration, dt, hydro_omega, excitation, draft, depth, hs,
                spectrum="pm", tp=None, seed) -> WaveRecord:
    """The record of one design (module docstring): ``excitation`` (n_w, 3) complex on
    ``hydro_omega``; ``dt`` must divide ``duration``."""
    n = int(round(duration / dt))
    if n < 2 or abs(n * dt - duration) > 1e-9 * duration:
        raise ValueError(f"dt {dt!r} s must divide the duration {duration!r} s")
    k, w, amp, phase = components(duration=duration, spectrum=spectrum, hs=hs, tp=tp, seed=seed)
    x = CubicSpline(hydro_omega, excitation, axis=0)(w)
    kw = waves.wavenumber(w, depth)
    zq, _ = drag.side_strips(np.array([draft]))
    u, wz = drag.wave_velocities(w[None], kw[None], np.array([depth]), zq, np.array([draft]))
    eta = synthesise(k, np.ones(w.size, complex), amp, phase, n)
    return WaveRecord(np.arange(n) * dt, float(dt), float(duration), eta,
                      synthesise(k, x, amp, phase, n), synthesise(k, u[0], amp, phase, n),
                      synthesise(k, wz[0], amp, phase, n), w, amp, phase)
