"""Remainder of the slowly converging waterline sum of :mod:`.wall` (oscillatory Kummer).

What: per hull, weights ``omega_n`` on the last modes of the truncated waterline sum
``sum_{n<=N} t_n`` such that ``sum_n omega_n t_n`` estimates the tail ``sum_{n>N} t_n``.
Why: the terms fall only like ``n^-5/3`` (the ``(s - u)^-1/3`` edge velocity projects on
``Z_n`` like ``n^-2/3``, and ``1/R_n' ~ -h / (n pi)``) and oscillate like
``cos(n pi d / h + phi)`` (``cos(k_n h) ~ (-1)^n`` times ``cos(k_n s - phi)``); for shallow
drafts (``d / h`` of 0.015) they do not oscillate over hundreds of modes and a taper cannot
sum them. The terms are fitted (least squares over the window) by
``n^-beta (A cos n theta + B sin n theta)``, ``theta = pi d / h`` and ``beta`` the
asymptotic powers of the two edge families and their first corrections (5/3, 2, 7/3, 8/3),
and the fitted model summed exactly from ``N + 1`` to infinity (the Lerch-type sums
``sum n^-beta e^{i n theta}``: directly up to ``N + M`` and the rest by Euler's
transformation of ``sum f(n) z^n``, ``z^M / (1 - z) [f + z/(1-z) Df + (z/(1-z))^2 D^2 f]``).
The weights are frequency and order independent, so the kernel only multiplies each
term by ``1 + omega_n``. As :func:`.series.remainder_window` (Kummer's method, one
non-oscillating power) but with a known oscillation: Knopp, Theory and Application of
Infinite Series (1951), sections 33 and 144 (Euler's transformation).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

POWERS = np.array([5.0 / 3.0, 2.0, 7.0 / 3.0, 8.0 / 3.0])
N_DIRECT = 600


@njit(cache=True)
def lerch_tails(theta, n_first, powers, n_direct, out):
    """``out[i, b] = sum_{n >= n_first} n^-powers[b] exp(i n theta[i])`` (complex)."""
    for i in range(theta.size):
        z = complex(math.cos(theta[i]), math.sin(theta[i]))
        for b in range(powers.size):
            beta = powers[b]
            zn = z ** n_first
            acc = 0.0 + 0.0j
            for n in range(n_first, n_first + n_direct):
                acc += zn * n ** -beta
                zn *= z
            m = n_first + n_direct
            f0, f1, f2 = m ** -beta, (m + 1.0) ** -beta, (m + 2.0) ** -beta
            q = z / (1.0 - z)
            acc += zn / (1.0 - z) * (f0 + q * (f1 - f0) + q * q * (f2 - 2.0 * f1 + f0))
            out[i, b] = acc


def tail_factors(draft, depth, n_modes, window):
    """``1 + omega_n`` (nh, n_modes) for the modes ``n = 1..n_modes`` (the ``window`` last
    ones carry the remainder, see the module docstring); ``window = 0``: all ones."""
    d = np.atleast_1d(np.asarray(draft, float))
    theta = np.pi * d / np.broadcast_to(np.asarray(depth, float), d.shape)
    fac = np.ones((d.size, n_modes))
    if window <= 0:
        return fac
    n = np.arange(n_modes - window + 1, n_modes + 1, dtype=float)
    tails = np.empty((d.size, POWERS.size), complex)
    lerch_tails(theta, n_modes + 1, POWERS, N_DIRECT, tails)
    scale = (n / n_modes)[None, :, None] ** -POWERS[None, None, :]      # (1, L, B)
    ang = n[None, :, None] * theta[:, None, None]
    basis = np.concatenate([scale * np.cos(ang), scale * np.sin(ang)], axis=2)   # (nh, L, 2B)
    # tails of the scaled basis (n / N)^-beta cos, sin (n theta): N^beta times the Lerch sums
    rhs = np.concatenate([tails.real, tails.imag], axis=1) * np.tile(float(n_modes) ** POWERS, 2)
    fac[:, n_modes - window:] += np.einsum("hlb,hb->hl", np.linalg.pinv(basis).transpose(0, 2, 1), rhs)
    return fac
