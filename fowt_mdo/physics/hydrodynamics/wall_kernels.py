"""Compiled (numba) kernels of the wall elevation (:mod:`.wall`): every azimuthal order.

- :func:`transforms`: the edge basis's cosine transforms ``T_p(x) = int_0^1 q_p(t) cos(x t) dt``
  (:mod:`.edge`): power series below ``x = 12``, Hankel's expansion of the two lowest
  orders of each family above (10 terms below ``x = 60``, 6 above) and the upward
  recurrence ``J_{mu+1} = (2 mu / x) J_mu - J_{mu-1}``, as :func:`.edge.cosine_transform`;
- :func:`inner_grams`: per hull and order, the inner Gram ``sum_l W_pl W_ql / rho_l'``
  with ``1/rho_l' = a / (m + x I_{m+1}(x)/I_m(x))``, ``x = l pi a / s``, the ratios by the
  downward recurrence ``t_{m-1} = 1 / (2 m / x + t_m)`` started from Amos's bound
  ``x / (m + 1/2 + sqrt((m + 3/2)^2 + x^2))`` twenty orders above the last one needed;
- :func:`outer_solve`: per hull and frequency, the outer Gram sums of every order (the
  modes' products tabled once per frequency, each order's sums then a product with its
  weights ``1 / R_n'``: 2.1 instead of 4.2 us an order, results within 5e-11), the
  ratios ``K_{m+1}/K_m`` by the (stable) upward recurrence from ``K_1/K_0``, the Galerkin
  solve (Gaussian elimination with partial pivoting, complex) and the potential on the
  waterline ``r = a, z = 0`` of every order (the caller divides by MacCamy-Fuchs's);
- the azimuthal orders' Hankel functions and the assembly of the elevation at every
  target frequency are in :mod:`.wall_orders`.

Both Gram sums are closed by the Kummer-type remainder of :func:`.series.remainder_window`
(every entry ~ ``C n^-beta``, ``C`` the mean of ``n^beta`` times the terms over the last
quarter). ``cache=True``: the compiled code is stored in ``__pycache__`` (delete it after
moving this module).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def transforms(x, cx, sx, cphi, sphi, lams, counts, first, ratios, pref, hank, out):
    """``T_p(x)`` of every basis function into ``out`` (P,); ``cx``, ``sx``: ``cos x``,
    ``sin x`` (shared with the caller: the phases ``chi = x - (mu/2 + 1/4) pi`` of Hankel's
    expansion follow by angle addition, ``cphi``, ``sphi`` (F, 2) the cos, sin of
    ``(mu/2 + 1/4) pi``; P and Q summed by Horner's rule in ``-(1/8x)^2``); ``first``,
    ``ratios``: the power-series factors of
    :func:`.edge._series_coefficients`; ``hank`` (F, 2, 10): the Hankel-expansion
    coefficients of orders ``lam`` and ``lam + 1``. Terms of the expansion: 10 below x = 20,
    then 7, 5, 4 (x >= 40, 100): the first left out is below 1e-8 of the leading one."""
    if x < 12.0:
        x2 = x * x
        col = 0
        for f in range(counts.size):
            lam = lams[f]
            scale = 2.0 ** -lam
            for p in range(counts[f]):
                term = first[col]
                total = term
                for k in range(ratios.shape[0]):
                    term *= x2 * ratios[k, col]
                    total += term
                out[col] = total * (0.5 * x) ** (2 * p) * scale * pref[col]
                col += 1
        return
    n_terms = 10 if x < 20.0 else (7 if x < 40.0 else (5 if x < 100.0 else 4))
    inv_x = 1.0 / x
    inv8x = 0.125 * inv_x
    amp = math.sqrt(2.0 / math.pi * inv_x)
    log_x = math.log(x)
    col = 0
    for f in range(counts.size):
        lam = lams[f]
        z = -inv8x * inv8x
        n_even, n_odd = (n_terms + 1) // 2, n_terms // 2
        j_prev, j_cur = 0.0, 0.0
        for j in range(2):
            p_sum = hank[f, j, 2 * (n_even - 1)]
            for i in range(n_even - 2, -1, -1):
                p_sum = p_sum * z + hank[f, j, 2 * i]
            q_sum = hank[f, j, 2 * n_odd - 1]
            for i in range(n_odd - 2, -1, -1):
                q_sum = q_sum * z + hank[f, j, 2 * i + 1]
            q_sum *= inv8x
            cos_chi = cx * cphi[f, j] + sx * sphi[f, j]
            sin_chi = sx * cphi[f, j] - cx * sphi[f, j]
            val = amp * (p_sum * cos_chi - q_sum * sin_chi)
            if j == 0:
                j_prev = val
            else:
                j_cur = val
        scale = math.exp(-lam * log_x)
        out[col] = j_prev * scale * pref[col]
        mu = lam + 1.0
        for p in range(1, counts[f]):
            for _ in range(2):
                nxt = 2.0 * mu * inv_x * j_cur - j_prev
                j_prev, j_cur = j_cur, nxt
                mu += 1.0
            out[col + p] = j_prev * scale * pref[col + p]
        col += counts[f]


@njit(cache=True)
def _i_ratios(x, m_top, t):
    """``t[m] = I_{m+1}(x)/I_m(x)``, m = 0..m_top, by downward recurrence."""
    m0 = m_top + 20
    cur = x / (m0 + 0.5 + math.sqrt((m0 + 1.5) ** 2 + x * x))
    for m in range(m0, 0, -1):
        cur = 1.0 / (2.0 * m / x + cur)
        if m - 1 <= m_top:
            t[m - 1] = cur
    return t


@njit(cache=True)
def inner_grams(a, s, m_max, table, decay, zeta, w_start, gram, pitch):
    """Inner Gram (nh, M+1, P, P) of orders 0..m_max[i] (the constant mode of m = 0 left
    out) and the pitch vector ``sum_l W_pl P_l / rho_l'`` (nh, P) of m = 1.
    ``table`` (L, P): ``T_p(l pi)``; ``zeta`` (P, P): ``zeta(beta, L)``; ``w_start``:
    first mode of the remainder window."""
    n_l, n_p = table.shape
    t = np.empty(m_max.max() + 2)
    win = np.zeros((m_max.max() + 1, n_p, n_p))
    pw = np.empty(n_p)
    for i in range(a.size):
        ai, si = a[i], s[i]
        norm0, norm = math.sqrt(si), math.sqrt(0.5 * si)
        top = m_max[i]
        gram[i] = 0.0
        win[:] = 0.0
        pitch[i] = 0.0
        for mm in range(1, top + 1):             # l = 0 mode, (r/a)^m, rho' = m/a
            for p in range(n_p):
                for q in range(n_p):
                    gram[i, mm, p, q] += si * si * table[0, p] * table[0, q] / norm0**2 * ai / mm
        p0 = -(si**3 / 3.0 - 0.75 * ai * ai * si) / (2.0 * si * norm0)
        for p in range(n_p):
            pitch[i, p] += si * table[0, p] / norm0 * p0 * ai
        for l in range(1, n_l):
            x = l * math.pi * ai / si
            _i_ratios(x, max(top, 1), t)
            for p in range(n_p):
                pw[p] = l ** decay[p]
            for mm in range(top + 1):
                wgt = ai / (mm + x * t[mm]) * si * si / (norm * norm)
                for p in range(n_p):
                    wp = table[l, p] * wgt
                    for q in range(p, n_p):
                        gram[i, mm, p, q] += wp * table[l, q]
                        if l >= w_start:
                            win[mm, p, q] += wp * table[l, q] * pw[p] * pw[q] * l
            pl = -si * si * (1.0 - 2.0 * (l % 2)) / ((l * math.pi) ** 2 * norm)
            wgt = ai / (1.0 + x * t[1]) * si / norm * pl
            for p in range(n_p):
                pitch[i, p] += table[l, p] * wgt
        for mm in range(top + 1):
            for p in range(n_p):
                for q in range(p, n_p):
                    gram[i, mm, p, q] += win[mm, p, q] / (n_l - w_start) * zeta[p, q]
                    gram[i, mm, q, p] = gram[i, mm, p, q]


@njit(cache=True)
def _solve(mat, rhs, n, n_rhs):
    """Gaussian elimination with partial pivoting of the leading ``n`` x ``n`` block of
    ``mat`` for the first ``n_rhs`` columns of ``rhs`` (both overwritten; solution in rhs)."""
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(mat[r, c]) > abs(mat[piv, c]):
                piv = r
        if piv != c:
            for k in range(n):
                mat[c, k], mat[piv, k] = mat[piv, k], mat[c, k]
            for k in range(n_rhs):
                rhs[c, k], rhs[piv, k] = rhs[piv, k], rhs[c, k]
        inv = 1.0 / mat[c, c]
        for r in range(c + 1, n):
            f = mat[r, c] * inv
            if f != 0.0:
                for k in range(c, n):
                    mat[r, k] -= f * mat[c, k]
                for k in range(n_rhs):
                    rhs[r, k] -= f * rhs[c, k]
    for c in range(n - 1, -1, -1):
        for k in range(n_rhs):
            acc = rhs[c, k]
            for j in range(c + 1, n):
                acc -= mat[c, j] * rhs[j, k]
            rhs[c, k] = acc / mat[c, c]


@njit(cache=True)
def outer_solve(a, s, h, kn, cn, cos_h, sin_h, taper, k1k0, m_top, v0, f0, w0, inc, c0,
                g_in, t_inner0, pitch_in, m0, m2, decay, zeta, w_start, n_gram, lams, counts,
                first, ratios, pref, hank, terms, rad):
    """Per hull ``i`` and frequency ``j``: orders 0..m_top[i, j] of the diffraction problem
    and the heave (m = 0), surge and pitch (m = 1) radiation problems; writes
    ``terms[i, j, m] = psi_m(a, h)`` (see :mod:`.wall`; orders above ``m_top`` untouched)
    and ``rad[i, j] = psi`` of heave, surge, pitch per unit velocity.
    The Gram sums use the first ``n_gram`` modes (Kummer remainder over ``w_start..n_gram``:
    they converge like the edge decay, fast); the slowly converging waterline sum and the
    m = 1 right-hand sides use all the modes of ``kn`` (cheap: O(P) per mode and order)."""
    n_w, n_n = kn.shape
    n_p = pref.size
    vv = np.empty((n_n, n_p))
    ff = np.empty((n_n, 2))
    fs = np.empty((n_n, 2))
    zh = np.empty(n_n)
    rk = np.empty(n_n)
    tp = np.empty(n_p)
    pw = np.empty((n_n, n_p))
    n_pq = n_p * (n_p + 1) // 2
    pp = np.empty(n_pq, np.int64)
    qq = np.empty(n_pq, np.int64)
    c = 0
    for p in range(n_p):
        for q in range(p, n_p):
            pp[c], qq[c] = p, q
            c += 1
    prod = np.empty((n_gram, n_pq))        # vv_p vv_q of the Gram's modes
    prod_w = np.empty((n_gram, n_pq))      # the same with the remainder's n^beta (n + 1)
    vz = np.empty((n_n, n_p))              # vv_p Z_n(h) of the waterline sum
    xa = np.empty(n_n)
    wg = np.empty(n_n)
    gsum = np.empty(n_pq)
    wsum = np.empty(n_pq)
    gram = np.empty((n_p, n_p))
    win = np.empty((n_p, n_p))
    ev = np.empty(n_p)
    s1 = np.empty((n_p, 2))
    e1 = np.empty(2)
    mat = np.empty((n_p + 1, n_p + 1), np.complex128)
    rhs = np.empty((n_p + 1, 3), np.complex128)
    cphi = np.empty((lams.size, 2))
    sphi = np.empty((lams.size, 2))
    for f in range(lams.size):
        for jj in range(2):
            cphi[f, jj] = math.cos((0.5 * (lams[f] + jj) + 0.25) * math.pi)
            sphi[f, jj] = math.sin((0.5 * (lams[f] + jj) + 0.25) * math.pi)
    for p in range(n_p):
        for n in range(w_start, n_gram):
            pw[n, p] = (n + 1.0) ** decay[p]
    for i in range(a.size):
        ai, si = a[i], s[i]
        di = h - si
        sq = math.sqrt(si)
        for j in range(n_w):
            for n in range(n_n):
                k = kn[j, n]
                sks, cks = math.sin(k * si), math.cos(k * si)
                transforms(k * si, cks, sks, cphi, sphi, lams, counts, first, ratios, pref, hank, tp)
                for p in range(n_p):
                    vv[n, p] = si * cn[j, n] * tp[p]
                ff[n, 0] = cn[j, n] * (sin_h[j, n] - sks) / k
                ff[n, 1] = cn[j, n] * (di * sks / k + (cos_h[j, n] - cks) / (k * k))
                fs[n, 0] = cn[j, n] * sin_h[j, n] / k          # parts that do not oscillate
                fs[n, 1] = cn[j, n] * cos_h[j, n] / (k * k)    # with n at the surface
                zh[n] = cn[j, n] * cos_h[j, n] * taper[i, n]
                rk[n] = k1k0[i, j, n]
                xa[n] = k * ai
                for p in range(n_p):
                    vz[n, p] = vv[n, p] * zh[n]
                if n < n_gram:
                    for c in range(n_pq):
                        prod[n, c] = vv[n, pp[c]] * vv[n, qq[c]]
                    if n >= w_start:
                        for c in range(n_pq):
                            prod_w[n, c] = prod[n, c] * pw[n, pp[c]] * pw[n, qq[c]] * (n + 1.0)
            for m in range(m_top[i, j] + 1):
                s1[:] = 0.0
                e1[:] = 0.0
                # the weights 1 / R_n' of the order: K_{m+1}/K_m by the upward recurrence
                for n in range(n_n):
                    if m > 0:
                        rk[n] = 1.0 / rk[n] + 2.0 * m / xa[n]
                    wg[n] = ai / (m - xa[n] * rk[n])
                # the sums over the modes as products with the per-frequency tables
                gsum[:] = 0.0
                wsum[:] = 0.0
                ev[:] = 0.0
                for n in range(n_gram):
                    for c in range(n_pq):
                        gsum[c] += wg[n] * prod[n, c]
                for n in range(w_start, n_gram):
                    for c in range(n_pq):
                        wsum[c] += wg[n] * prod_w[n, c]
                for n in range(n_n):
                    for p in range(n_p):
                        ev[p] += wg[n] * vz[n, p]
                for c in range(n_pq):
                    gram[pp[c], qq[c]] = gsum[c]
                    win[pp[c], qq[c]] = wsum[c]
                if m == 1:
                    for n in range(n_n):
                        wgt = wg[n]
                        zn = cn[j, n] * cos_h[j, n]
                        for c in range(2):
                            e1[c] += wgt * (zh[n] * (ff[n, c] - fs[n, c]) + zn * fs[n, c])
                            if n == n_n - 1:          # remainder of the ~n^-3 surface part
                                e1[c] += 0.5 * n_n * wgt * zn * fs[n, c]
                            for p in range(n_p):
                                s1[p, c] += wgt * vv[n, p] * ff[n, c]
                wm = w0[i, j, m]
                for p in range(n_p):
                    for q in range(p, n_p):
                        gpq = gram[p, q] + win[p, q] / (n_gram - w_start) * zeta[p, q]
                        mat[p, q] = gpq - g_in[i, m, p, q] + wm * v0[i, j, p] * v0[i, j, q]
                        mat[q, p] = mat[p, q]
                    rhs[p, 0] = -inc[i, j, m] * v0[i, j, p]
                n_sys, n_rhs = n_p, 1
                if m == 0:
                    n_sys, n_rhs = n_p + 1, 2
                    for p in range(n_p):
                        wp0 = sq * t_inner0[p]
                        mat[p, n_p] = -wp0
                        mat[n_p, p] = wp0
                        rhs[p, 1] = (si**3 * m2[p] - 0.5 * ai * ai * si * m0[p]) / (2.0 * si)
                    mat[n_p, n_p] = 0.0
                    rhs[n_p, 0] = 0.0
                    rhs[n_p, 1] = -ai / (2.0 * sq)
                elif m == 1:
                    n_rhs = 3
                    for p in range(n_p):
                        rhs[p, 1] = -(s1[p, 0] + wm * v0[i, j, p] * f0[i, j, 0])
                        rhs[p, 2] = (-(ai * si**3 * m2[p] - 0.25 * ai**3 * si * m0[p]) / (2.0 * si)
                                     - pitch_in[i, p] - (s1[p, 1] + wm * v0[i, j, p] * f0[i, j, 1]))
                _solve(mat, rhs, n_sys, n_rhs)
                for c in range(n_rhs):
                    dot, top = 0.0 + 0.0j, 0.0 + 0.0j
                    for p in range(n_p):
                        dot += v0[i, j, p] * rhs[p, c]
                        top += ev[p] * rhs[p, c]
                    if c == 0:
                        terms[i, j, m] = inc[i, j, m] * c0[j] + c0[j] * wm * dot + top
                    elif m == 0:
                        rad[i, j, 0] = c0[j] * wm * dot + top
                    else:
                        rad[i, j, c] = c0[j] * wm * (dot + f0[i, j, c - 1]) + top + e1[c - 1]
