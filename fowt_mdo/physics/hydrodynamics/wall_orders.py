"""Compiled (numba) kernels of the wall elevation (:mod:`.wall`): the azimuthal orders.

- :func:`hankel_orders`: ``H_m^(2)``, ``H_m^(2)'`` and the order count (compiled, it was a
  quarter of the run time in numpy);
- :func:`assemble`: the elevation at every target frequency, exact MacCamy-Fuchs terms
  times the (interpolated) gap factors of the solved frequencies.

``cache=True``: the compiled code is stored in ``__pycache__`` (delete it after moving this
module).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def assemble(ka, h0, h1, idx, wt, ratio, m_tol, out):
    """``out[i, j] = sum_m e_m(k a) r_m`` at every target frequency ``j`` of hull ``i``:
    ``e_m = eps_m i^m (-2 i / (pi k a H_m^(2)'(k a)))`` the MacCamy-Fuchs term of order m at
    ``theta = pi`` (exact at the target), ``r_m = sum_c wt[j, c] ratio[i, idx[j] + c, m]``
    the locally (4-point Lagrange) interpolated gap factor ``psi_m / psi_m^MF`` of the nodes
    (1 above the orders stored). Orders: up to the first ``m > k a`` whose ``|e_m|`` is below
    ``m_tol`` (as :func:`.wall.azimuthal_count`). ``h0``, ``h1``: ``H_0^(2)``, ``H_1^(2)`` at ``k a``;
    ``H_m^(2)`` by upward recurrence (dominated by ``Y_m``, which it keeps accurate)."""
    n_h, n_w = ka.shape
    n_m = ratio.shape[2]
    for i in range(n_h):
        for j in range(n_w):
            x = ka[i, j]
            hm1, hm = h0[i, j], h1[i, j]        # H_{m-1}, H_m at m = 1
            total = 0.0 + 0.0j
            phase = 1.0 + 0.0j                   # i^m
            m = 0
            while True:
                if m == 0:
                    hp = -h1[i, j]
                else:
                    hp = hm1 - m / x * hm
                if not (abs(hp) < 1e300):        # overflow: the terms are long negligible
                    break
                e = (2.0 if m > 0 else 1.0) * phase * (-2.0j / (math.pi * x * hp))
                if m < n_m:
                    r = 0.0 + 0.0j
                    for c in range(4):
                        r += wt[j, c] * ratio[i, idx[j] + c, m]
                else:
                    r = 1.0 + 0.0j
                total += e * r
                if (m > x and abs(e) < m_tol) or m > 10000:
                    break
                if m > 0:
                    hm1, hm = hm, 2.0 * m / x * hm - hm1
                phase *= 1.0j
                m += 1
            out[i, j] = total


@njit(cache=True)
def hankel_orders(ka, h0, h1, m_tol, hm, hp, m_top):
    """``H_m^(2)(k a)``, ``H_m^(2)'(k a)`` for m = 0..M (``hm``, ``hp`` (nh, nc, M+1), zero
    after an overflow) by upward recurrence from ``h0``, ``h1``, and the order count
    ``m_top`` (nh, nc) of :func:`.wall.azimuthal_count` (first ``m > k a`` whose
    MacCamy-Fuchs term ``4 / (pi k a |H_m'|)`` is below ``m_tol``; at least 1)."""
    n_h, n_c, n_m = hm.shape
    for i in range(n_h):
        for j in range(n_c):
            x = ka[i, j]
            hm[i, j, 0] = h0[i, j]
            if n_m > 1:
                hm[i, j, 1] = h1[i, j]
            hp[i, j, 0] = -h1[i, j]
            top = -1
            for m in range(n_m):
                if m >= 2:
                    hm[i, j, m] = 2.0 * (m - 1) / x * hm[i, j, m - 1] - hm[i, j, m - 2]
                if m >= 1:
                    hp[i, j, m] = hm[i, j, m - 1] - m / x * hm[i, j, m]
                big = not (abs(hp[i, j, m]) < 1e300)
                if big:
                    for mm in range(m, n_m):
                        hm[i, j, mm] = 0.0
                        hp[i, j, mm] = 0.0
                if top < 0 and m > x and (big or 4.0 / (math.pi * x * abs(hp[i, j, m])) < m_tol):
                    top = m
                if big:
                    break
            m_top[i, j] = max(top, 1) if top >= 0 else n_m - 1
