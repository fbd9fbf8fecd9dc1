"""Batched matched-eigenfunction solver: many truncated cylinders on one frequency grid.

The same formulation, series, truncations and tail corrections as
:func:`fowt_mdo.physics.hydrodynamics.analytic.solve` (see its module docstring), vectorised over a
leading hull axis:

- hulls are grouped by water depth; within a group every hull has the same mode counts,
  so the dispersion roots, the mode normalisations ``c_n``, ``sin k_n h``, ``cos k_n h``, the
  Lagrange weights of the interpolated outer tail and the Hurwitz-zeta factors of the
  series remainders are computed once per depth (:class:`_DepthTables`);
- hulls are processed in chunks of about :data:`CHUNK_POINTS` (hull, mode, frequency)
  points, and within a chunk the evanescent points of every section of the outer series
  (head: every frequency; near and far tails: Chebyshev nodes in ``nu``) in blocks of
  :data:`BLOCK_POINTS`: the edge transforms of ``k_n s``, the ``K_m`` ratios of ``k_n a``
  (:mod:`.bessel_batch`) and the block's Gram sums, so no array of all points is formed;
  one compiled loop over the points does all of it (:mod:`.kernels`; the numpy version
  :func:`_section_grams_numpy` is kept as its tested reference);
- the depth tables are cached on (frequency grid, depth, options): ~3 ms a call, a third of
  a single-hull solve;
- the Galerkin systems of all (hull, frequency) pairs of a chunk are solved together:
  their matrix is ``R + i gamma u u^T``, ``R`` real (outer minus inner Gram), the rank-one
  imaginary part from the propagating mode, so real solves and the Sherman-Morrison
  formula replace complex ones (:func:`.linalg_batch.solve_galerkin`, LAPACK); the heave
  system's constant inner mode is
  eliminated as a bordered block.

Measured (300 hulls, 80 frequencies, 200 m, 2-core AMD EPYC): 2.6 ms CPU per hull before the
compiled solves and Gram passes (:mod:`.kernels`: 0.36 s of the 0.64 s, the solves 0.065 s),
~2.3 ms after; one hull 6.6 -> 5.9 ms (the machine shared, +-5 %). One hull was then
dominated by numpy calls outside the kernel (~1.5 us each, whatever their size); compiled
since, the same operations in the same order: the power series of the edge transforms and of the
propagating mode's ``I_mu`` (:mod:`.series_kernels`), the lane tables of the section kernel
(:func:`.kernels.section_grams_hulls`) and the inner series' vectors and ``I_1/I_0``
(:func:`.kernels.inner_vectors`): one hull 5.85 -> 3.65 ms (median of 400, runs interleaved
with HEAD's), the batch 2.28 -> 2.1 ms CPU per hull. Left in numpy: the post-solve
reductions of :func:`_heave` and :func:`_surge_pitch` (~0.5 ms), whose summation order
would change.

Agreement with :func:`.analytic.solve`: the Galerkin systems have condition numbers ~1e12,
and ``solve`` itself moves by up to ~8e-9 of a coefficient's band maximum when the radius
changes by one ulp (depth 200 m; ~1e-11 at 60 m). The batched results differ from it by
about as much (worst 1e-8, median 3e-10; ``tests/test_hydro_analytic.py``); the inner
series, whose bottom-row sums cancel to 1e-7 of their terms, is evaluated in the reference's
operation order for that reason. Memory: ~15-25 MB of work arrays per chunk whatever the
number of hulls, plus the outputs (0.7 kB per hull and frequency): 78 MB traced peak for
1000 hulls x 80 frequencies.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import special

from fowt_mdo.physics.hydrodynamics import bessel_batch, edge, eigen, kernels
from fowt_mdo.physics.hydrodynamics.analytic import (
    HEAD_FACTOR,
    N_EDGE,
    N_SERIES,
    N_TAIL_NODES,
    _chebyshev_nodes,
    _edge_decay,
    _lagrange,
    series_options,
)
from fowt_mdo.physics.hydrodynamics.inner_batch import _inner_grams, _inner_grams_numpy  # noqa: F401
from fowt_mdo.physics.hydrodynamics.linalg_batch import solve_galerkin

logger = logging.getLogger(__name__)

#: (hull, mode, frequency) points per chunk of hulls: bounds the work arrays (~100 bytes a
#: point: ~25 MB) and amortises the per-chunk numpy calls (smaller chunks measured slower)
CHUNK_POINTS = 2**18
#: points per block of the elementwise kernels: keeps numpy's temporaries below the
#: allocator's mmap threshold (128 kB), above which they cost several times more
BLOCK_POINTS = 12288


@dataclass(frozen=True)
class _Section:
    """Evanescent modes of one part of the outer series at one depth: ``rows`` frequencies
    (the grid, or Chebyshev nodes in ``nu``) times ``modes`` consecutive modes, flattened."""

    rows: int
    modes: int
    k: np.ndarray          # (rows * modes,) wavenumbers
    inv_k: np.ndarray
    c: np.ndarray          # normalisations c_n
    sin_h: np.ndarray      # sin k h, cos k h
    cos_h: np.ndarray
    amplitude: np.ndarray  # (families, rows * modes): c sqrt(2/pi) k^-(lam + 1/2)
    k_min: float


@dataclass(frozen=True)
class _DepthTables:
    """Hull-independent data of one depth."""

    depth: float
    opts: dict
    sections: tuple        # head (every frequency), near and far tails (at nodes)
    lagrange: tuple        # (n_w, nodes) weights of the near and far sections
    far_window: tuple      # (start, n^decay (K, n_win), n_win as float) of the outer remainder
    far_zeta: np.ndarray   # (K, K) zeta(beta, N + 1)
    inner_window: tuple    # the same for the inner series
    inner_zeta: np.ndarray
    k0: np.ndarray         # (n_w,) propagating wavenumbers
    c0: np.ndarray


def _section(k, h):
    lam = np.array(edge.FAMILIES)
    flat = k.ravel()
    c = 1.0 / np.sqrt(0.5 * h + np.sin(2.0 * flat * h) / (4.0 * flat))
    amplitude = c * np.sqrt(2.0 / np.pi) * flat ** -(lam[:, None] + 0.5)
    return _Section(rows=k.shape[0], modes=k.shape[1], k=flat, inv_k=1.0 / flat, c=c,
                    sin_h=np.sin(flat * h), cos_h=np.cos(flat * h), amplitude=amplitude,
                    k_min=float(flat.min()))


def _remainder_window(index, decay):
    """Window (last quarter of the series) and Hurwitz-zeta factors of the remainder estimate
    of :func:`.analytic._gram_with_remainder` for mode numbers ``index``."""
    start = 3 * index.size // 4
    n_win = index[start:].astype(float)
    zeta = special.zeta(decay[:, None] + decay[None, :] + 1.0, index[-1] + 1.0)
    return (start, n_win ** decay[:, None], n_win), zeta


def _depth_tables(nu, h, opts):
    n_edge, n_series = opts["n_edge"], opts["n_series"]
    n_head = max(opts["n_modes"], int(np.ceil(HEAD_FACTOR * nu.max() * h / np.pi)))
    n_far = min(max(4 * n_head, n_head + 64), n_series - 64)
    near = _chebyshev_nodes(nu.max(), opts["n_tail_nodes"])
    far = _chebyshev_nodes(nu.max(), 3)
    ks = [eigen.evanescent_wavenumbers(nu, h, n_head),
          eigen.evanescent_wavenumbers(near, h, n_far - n_head, first=n_head + 1),
          eigen.evanescent_wavenumbers(far, h, n_series - n_far, first=n_far + 1)]
    far_window, far_zeta = _remainder_window(np.arange(n_far + 1, n_series + 1),
                                             np.concatenate([_edge_decay(n_edge), [1.0, 1.0]]))
    inner_window, inner_zeta = _remainder_window(
        np.arange(1, n_series), np.concatenate([_edge_decay(n_edge), [1.0, 1.0, 2.0]]))
    k0 = eigen.propagating_wavenumber(nu, h)
    tanh_h = np.tanh(k0 * h)
    sech_h = 2.0 * np.exp(-k0 * h) / (1.0 + np.exp(-2.0 * k0 * h))
    return _DepthTables(
        depth=h, opts=opts, sections=tuple(_section(k, h) for k in ks),
        lagrange=(_lagrange(nu, near), _lagrange(nu, far)),
        far_window=far_window, far_zeta=far_zeta, inner_window=inner_window,
        inner_zeta=inner_zeta, k0=k0, c0=1.0 / np.sqrt(0.5 * h * sech_h**2 + tanh_h / (2.0 * k0)))


@lru_cache(maxsize=8)
def _cached_depth_tables(nu_bytes, h, opts_items):
    """:func:`_depth_tables` cached on (grid, depth, options): ~3 ms a call, the whole cost
    of a single-hull call's ~10 ms that does not depend on the hull (the tables are only
    read, never written)."""
    return _depth_tables(np.frombuffer(nu_bytes), h, dict(opts_items))


def _blocks(n_hulls, rows, modes, size):
    """(hull slice, row slice) pairs covering (n_hulls, rows) in blocks of ~size points, each
    contiguous in C order: whole rows of several hulls, or some rows of one hull."""
    if rows * modes <= size:
        step = max(1, size // (rows * modes))
        return [(slice(h, min(h + step, n_hulls)), slice(0, rows)) for h in range(0, n_hulls, step)]
    step = max(1, size // modes)
    return [(slice(h, h + 1), slice(r, min(r + step, rows))) for h in range(n_hulls)
            for r in range(0, rows, step)]


def _block_points(sec, rs, a, s, h, counts, work, series):
    """Mode vectors ``b_n = [V_p, wall0, wall1]`` and the same weighted by ``1/R_n'``,
    ``[b_n[:P] / R_n'(m=0), b_n / R_n'(m=1)]``, of the rows ``rs`` of a section for the hulls
    (a, s), written to the work arrays; returned as views (nc, rows, P+2, modes) and
    (nc, rows, 2P+2, modes)."""
    n_p = sum(counts)
    shape = (a.size, sec.rows, sec.modes)
    k, c, inv_k = (arr.reshape(shape[1:])[rs] for arr in (sec.k, sec.c, sec.inv_k))
    sb, ab = s[:, None, None], a[:, None, None]
    x = sb * k
    v, weighted = (w[:, :x.shape[0], :x.shape[1]] for w in work)
    trig = np.sin(x), np.cos(x)
    amps = [amp.reshape(shape[1:])[rs] * s[:, None, None] ** (0.5 - lam)   # c s (k s)^-(lam+1/2)
            for amp, lam in zip(sec.amplitude, edge.FAMILIES)]
    bessel_batch.cosine_transform(x, counts, trig, inv_k / sb, amps, c * sb, v[:n_p], series)
    sin_x, cos_x = trig
    sin_h, cos_h = sec.sin_h.reshape(shape[1:])[rs], sec.cos_h.reshape(shape[1:])[rs]
    np.multiply(c * (sin_h - sin_x), inv_k, out=v[n_p])
    np.multiply(c, ((h - sb) * sin_x + (cos_h - cos_x) * inv_k) * inv_k, out=v[n_p + 1])
    xa = ab * k
    r = bessel_batch.k1_over_k0(xa)
    np.multiply(v[:n_p], ab / (-xa * r), out=weighted[:n_p])
    np.multiply(v, ab / (-xa / r - 1.0), out=weighted[n_p:])
    return np.moveaxis(v, 0, 2), np.moveaxis(weighted, 0, 2)


def _section_grams(tab, sec, a, s, tail):
    """Gram sums ``sum_n b_n b_n^T / R_n'`` of one section, m = 0 (P x P) and m = 1
    ((P+2) square), each (nc, rows, K, K); the far tail (``tail``) with its remainder.

    One compiled call (:func:`.kernels.section_grams_hulls`) forms the lane tables and the
    power-series values (:func:`_section_series`) and sums: ~25 numpy calls fewer, 0.1 ms
    per section of a single-hull solve."""
    counts = tab.opts["n_edge"]
    consts = _kernel_constants(counts)
    n_p = consts[1].size
    grams = [np.empty((a.size * sec.rows, n, n)) for n in (n_p, n_p + 2)]
    given = _EMPTY
    if a.min() * sec.k_min < 2.0 ** (bessel_batch._FIT_OCTAVES[0] - 1):   # kernels docstring
        given = bessel_batch.k1_over_k0(a[:, None] * sec.k).ravel()
    if tail:
        start, n_pow, n_win = tab.far_window
        tail_args = (start, n_pow, n_pow * n_win, tab.far_zeta)
    else:
        tail_args = consts[-1]
    kernels.section_grams_hulls(
        a, s, tab.depth, s[:, None] ** (0.5 - consts[0]), sec.rows, sec.k, sec.inv_k, sec.c,
        sec.sin_h, sec.cos_h, sec.amplitude, sec.modes, *consts[2:-1], given, *tail_args, *grams)
    return [g.reshape(a.size, sec.rows, *g.shape[1:]) for g in grams]


_EMPTY = np.empty(0)


@lru_cache(maxsize=4)
def _kernel_constants(counts):
    """Hull-independent arguments of :func:`.kernels.section_grams`."""
    lam = np.array(edge.FAMILIES)
    sign = np.where(np.arange(10) % 4 < 2, 1.0, -1.0)
    hankel = np.array([[bessel_batch._hankel_coefficients(mu, 10) * sign for mu in (f, f + 1.0)]
                       for f in edge.FAMILIES])
    phi = (0.5 * lam + 0.25) * np.pi
    n_k = sum(counts) + 2
    table, lams, n_per, two_pow = bessel_batch._series_constants(counts, edge._N_SERIES)
    return (lam, edge._family_constants(counts)[2], n_per, lams, edge._family_constants(counts)[2],
            hankel, np.stack([np.cos(phi), np.sin(phi)], 1), table, two_pow,
            bessel_batch._ratio_table("k").T.copy(),
            np.array(bessel_batch._ratio_coefficients(1.0, 1.0)),
            np.array(bessel_batch._ratio_coefficients(0.0, 1.0)),
            (-1, np.ones((n_k, 1)), np.ones((n_k, 1)), np.ones((n_k, n_k))))   # no remainder


def _section_grams_numpy(tab, sec, a, s, tail):
    """:func:`_section_grams` in numpy: blocks of points, BLAS products (the reference the
    compiled kernel is tested against; ~2 ms per hull slower)."""
    counts = tab.opts["n_edge"]
    n_p = sum(counts)
    grams = [np.empty((a.size, sec.rows, n, n)) for n in (n_p, n_p + 2)]
    blocks = _blocks(a.size, sec.rows, sec.modes, BLOCK_POINTS)
    hs, rs = blocks[0]
    block = (hs.stop - hs.start, rs.stop - rs.start, sec.modes)
    work = (np.empty((n_p + 2,) + block), np.empty((2 * n_p + 2,) + block))
    index, values = _section_series(sec, a, s, counts)
    for hs, rs in blocks:
        first = (hs.start * sec.rows + rs.start) * sec.modes       # block's points, C order
        last = ((hs.stop - 1) * sec.rows + rs.stop) * sec.modes
        i0, i1 = np.searchsorted(index, [first, last])
        vs, ws = _block_points(sec, rs, a[hs], s[hs], tab.depth, counts, work,
                               (index[i0:i1] - first, values[:, i0:i1]))
        for g, lo, hi in ((grams[0], 0, n_p), (grams[1], n_p, None)):
            left, right = ws[:, :, lo:hi], vs[:, :, :g.shape[-1]]
            if tail:
                g[hs, rs] = _tail_gram(left, right, tab.far_window, tab.far_zeta)
            else:
                np.matmul(left, np.swapaxes(right, -1, -2), out=g[hs, rs])
    return grams


def _section_series(sec, a, s, counts):
    """Flat indices (C order over (nc, points)) of the arguments ``k s < 12`` of a section and
    their edge transforms by the power series, computed for the whole chunk at once (numpy:
    the reference path; the compiled one forms them in :func:`.kernels.section_grams_hulls`)."""
    x = s[:, None] * sec.k
    index = np.flatnonzero(x < edge._X_SERIES)
    scale = (sec.c * s[:, None]).ravel()[index]
    return index, bessel_batch._series_transform_numpy(x.ravel()[index], counts, scale)


def _outer_grams(tab, a, s):
    """Outer Gram matrices of the evanescent series: m = 0 (P x P) and m = 1 (P+2 square),
    each (nc, n_w, K, K); head exact, tails interpolated from their nodes, remainder added."""
    head, near, far = (_section_grams(tab, sec, a, s, tail=i == 2)
                       for i, sec in enumerate(tab.sections))
    weights = np.concatenate(tab.lagrange, axis=1)                    # (n_w, nodes)
    for m in (0, 1):                     # head += sum_j l_j(nu) G(node j)
        nodes = np.concatenate([near[m], far[m]], axis=1)                # (nc, nodes, K, K)
        head[m] += (weights @ nodes.reshape(nodes.shape[0], nodes.shape[1], -1)).reshape(head[m].shape)
    return head


def _tail_gram(weighted, vectors, window, zeta):
    """Gram sum of the far tail plus the remainder estimate of
    :func:`.analytic._gram_with_remainder`, from the weighted and plain vectors (..., K, n)."""
    start, n_pow, n_win = window
    n_k = vectors.shape[-2]
    right = vectors[..., start:] * n_pow[:n_k]
    coef = ((weighted[..., start:] * (n_pow[:n_k] * n_win)) @ np.swapaxes(right, -1, -2)) / n_win.size
    return weighted @ np.swapaxes(vectors, -1, -2) + coef * zeta[:n_k, :n_k]


def _propagating(tab, w, g, a, s):
    """Propagating mode: ``b_0`` (nc, n_w, P+2), ``1/R_0'`` and ``beta`` (incident forcing) for
    m = 0 and 1, each (nc, n_w)."""
    counts = tab.opts["n_edge"]
    h, k0, c0 = tab.depth, tab.k0, tab.c0
    sc = s[:, None]
    d = h - sc
    xs, xh = k0 * sc, k0 * h
    tanh_h = np.tanh(xh)
    sh_s = np.exp(xs - xh) * (1.0 - np.exp(-2.0 * xs)) / (1.0 + np.exp(-2.0 * xh))
    one_minus_ch = np.expm1(-k0 * (h + sc)) * np.expm1(-k0 * d) / (1.0 + np.exp(-2.0 * xh))
    b0 = np.empty(xs.shape + (sum(counts) + 2,))
    trans = bessel_batch.cosh_transform(xs.ravel(), np.broadcast_to(xh, xs.shape).ravel(), counts)
    b0[..., :-2] = (c0 * sc)[..., None] * trans.T.reshape(b0[..., :-2].shape)
    b0[..., -2] = c0 * (tanh_h - sh_s) / k0
    b0[..., -1] = c0 * (d * sh_s / k0 - one_minus_ch / k0**2)
    xa = k0 * a[:, None]
    j0, j1, dlog = bessel_batch.outgoing_wave_functions(xa)
    inv_r0 = [a[:, None] / dl for dl in dlog]
    jm, jpm = (j0, j1), (-j1, j0 - j1 / xa)
    alpha = (1j * g / (w * c0), 2.0 * g / (w * c0))
    beta = [alpha[m] * (jm[m] - k0 * jpm[m] * inv_r0[m]) for m in (0, 1)]
    return b0, inv_r0, beta


def _heave(a, s, b0, inv_r0, beta, g_out, inner, counts):
    """m = 0 radiation and diffraction: ``int phi n_3 dS`` (nc, n_w, 2)."""
    n_p = sum(counts)
    g_in, e0 = inner
    u = b0[..., :n_p]
    m0, m2 = s[:, None] * edge.moments(counts, 0), s[:, None] ** 3 * edge.moments(counts, 2)
    rhs_h = ((m2 - (0.5 * a * a)[:, None] * m0) / (2.0 * s[:, None]))[:, None, :]
    cols = np.stack(np.broadcast_arrays(rhs_h, e0[:, None, :n_p]), axis=-1)
    y, z_u = solve_galerkin(g_out, g_in, inv_r0.real, inv_r0.imag, u, cols)
    y_h, z = y[..., 0], y[..., 1]
    y_d = -beta[..., None] * z_u
    e0p = e0[:, None, :n_p]
    ez = np.sum(e0p * z, axis=-1)
    b_h = (e0[:, None, n_p + 1] - np.sum(e0p * y_h, axis=-1)) / ez
    b_d = -np.sum(e0p * y_d, axis=-1) / ez
    coef = np.stack([y_h + b_h[..., None] * z, y_d + b_d[..., None] * z], axis=-1)
    bottom = np.einsum("cp,cwpr->cwr", g_in[:, n_p, :n_p], coef)
    bottom += e0[:, None, n_p, None] * np.stack([b_h, b_d], axis=-1)
    bottom[..., 0] += ((s * s * a * a / 2.0 - a**4 / 8.0) / (2.0 * s))[:, None]
    return -2.0 * np.pi * bottom


def _surge_pitch(a, s, b0, inv_r0, beta, g_out, inner, counts):
    """m = 1 radiation (surge, pitch) and diffraction: ``int phi n_1 dS``, ``int phi n_5 dS``,
    each (nc, n_w, 3)."""
    n_p = sum(counts)
    iw = [n_p, n_p + 1]                     # wall rows of the outer Gram
    ib, iqp = n_p, n_p + 2                  # bottom and pitch-Q rows of the inner Gram
    g_in, _ = inner
    u = b0[..., :n_p]
    m0, m2 = s[:, None] * edge.moments(counts, 0), s[:, None] ** 3 * edge.moments(counts, 2)
    ac, sc = a[:, None], s[:, None]
    pitch = (-(ac * m2 - ac**3 / 4.0 * m0) / (2.0 * sc) - g_in[:, :n_p, iqp])[:, None, :]
    cols = np.stack([-g_out[..., :n_p, iw[0]], pitch - g_out[..., :n_p, iw[1]]], axis=-1)
    y, z_u = solve_galerkin(g_out, g_in, inv_r0.real, inv_r0.imag, u, cols)
    shift = inv_r0[..., None] * b0[..., iw]                            # (nc, n_w, 2)
    coef = np.stack([y[..., 0] - shift[..., None, 0] * z_u, y[..., 1] - shift[..., None, 1] * z_u,
                     -beta[..., None] * z_u], axis=-1)                 # (nc, n_w, P, 3)
    rows = g_out[..., iw, :] + inv_r0[..., None, None] * b0[..., iw, None] * b0[..., None, :]
    forcing = np.stack([rows[..., iw[0]], rows[..., iw[1]], b0[..., iw] * beta[..., None]], axis=-1)
    wall = rows[..., :n_p] @ coef + forcing                            # (nc, n_w, 2, 3)
    bottom = np.einsum("cp,cwpr->cwr", g_in[:, ib, :n_p], coef)
    bottom[..., 1] -= g_in[:, None, ib, iqp]
    bottom[..., 1] += (-(s * s * a**4 / 4.0 - a**6 / 24.0) / (2.0 * s))[:, None]
    n1 = np.pi * a[:, None, None] * wall[..., 0, :]
    n5 = np.pi * a[:, None, None] * wall[..., 1, :] + np.pi * bottom
    return n1, n5


def _coefficients(w, rho, n1, n3, n5):
    """Assemble A, B (nc, n_w, 6, 6) and X (nc, n_w, 6) as :func:`.analytic.solve`."""
    radiation = np.zeros(n1.shape[:2] + (6, 6), complex)
    radiation[..., 2, 2] = n3[..., 0]
    radiation[..., 0, 0], radiation[..., 0, 4] = n1[..., 0], n1[..., 1]
    radiation[..., 4, 0], radiation[..., 4, 4] = n5[..., 0], n5[..., 1]
    radiation[..., 1, 1], radiation[..., 3, 3] = radiation[..., 0, 0], radiation[..., 4, 4]
    radiation[..., 1, 3], radiation[..., 3, 1] = -radiation[..., 0, 4], -radiation[..., 4, 0]
    impedance = -rho * radiation
    force = np.zeros(n1.shape[:2] + (6,), complex)
    force[..., 0], force[..., 2], force[..., 4] = n1[..., 2], n3[..., 1], n5[..., 2]
    return impedance.real, -w[:, None, None] * impedance.imag, 1j * w[:, None] * rho * force


def _solve_chunk(tab, w, g, rho, a, s):
    """A, B, X of the hulls (radius ``a``, gap ``s``) of one chunk at the depth of ``tab``."""
    counts = tab.opts["n_edge"]
    outer = _outer_grams(tab, a, s)
    inner = _inner_grams(tab, a, s)
    b0, inv_r0, beta = _propagating(tab, w, g, a, s)
    n3 = _heave(a, s, b0, inv_r0[0], beta[0], outer[0], inner[0], counts)
    n1, n5 = _surge_pitch(a, s, b0, inv_r0[1], beta[1], outer[1], inner[1], counts)
    return _coefficients(w, rho, n1, n3, n5)


def solve_batch(radius, draft, depth, omega, *, rho, g, n_modes=None, n_edge=N_EDGE,
                n_series=N_SERIES, n_tail_nodes=N_TAIL_NODES, chunk_points=CHUNK_POINTS):
    """Added mass, radiation damping and exciting force of many truncated vertical cylinders.

    Parameters
    ----------
    radius, draft, depth : array_like, broadcast to shape (n,)
        ``a``, ``d``, ``h`` [m] of every hull, ``0 < d < h`` (not checked here: see
        :func:`fowt_mdo.physics.hydrodynamics.check_hull`).
    omega : ndarray, shape (n_w,)
        positive wave frequencies [rad/s], common to all hulls.
    rho, g : float
        water density [kg/m^3], gravity [m/s^2].
    n_modes, n_edge, n_series, n_tail_nodes
        truncation options, as in :func:`fowt_mdo.physics.hydrodynamics.analytic.solve`.
    chunk_points : int
        about how many (hull, mode, frequency) points are processed at once (work arrays
        ~100 bytes a point; at least one hull per chunk).

    Returns
    -------
    A : ndarray (n, n_w, 6, 6)
    B : ndarray (n, n_w, 6, 6)
    X : ndarray (n, n_w, 6) complex
        as :func:`.analytic.solve` for every hull (to its rounding noise, see the module
        docstring).
    """
    a, d, h = (np.ravel(v).astype(float) for v in np.broadcast_arrays(radius, draft, depth))
    w = np.asarray(omega, dtype=float)
    nu = w * w / g
    n, n_w = a.size, w.size
    added_mass, damping = np.empty((n, n_w, 6, 6)), np.empty((n, n_w, 6, 6))
    force = np.empty((n, n_w, 6), complex)
    for h_value in np.unique(h):
        hulls = np.flatnonzero(h == h_value)
        opts = series_options(nu.max(), float(h_value), n_modes=n_modes, n_edge=n_edge,
                              n_series=n_series, n_tail_nodes=n_tail_nodes)
        tab = _cached_depth_tables(nu.tobytes(), float(h_value), tuple(sorted(opts.items())))
        step = max(1, int(chunk_points) // (sum(sec.k.size for sec in tab.sections)
                                             + opts["n_series"]))
        logger.debug("depth %g m: %d hulls in chunks of %d, options %s", h_value, hulls.size,
                     step, opts)
        for start in range(0, hulls.size, step):
            sel = hulls[start:start + step]
            s = float(h_value) - d[sel]
            added_mass[sel], damping[sel], force[sel] = _solve_chunk(tab, w, g, rho, a[sel], s)
    return added_mass, damping, force
