"""The Kim–Kim fast MLS derivatives, one evaluation point at a time, compiled by Numba.

The arithmetic is that of ``mls._fast_blocked`` (CholeskyQR2 of √Φ P_m, section 4 of the
paper): with the rows a_I = √Φ_I P_m(ξ_I) of the point's neighbours I,

    M = Σ a_I a_Iᵀ = R₁ᵀR₁,   b_I = T₁ᵀ a_I (T₁ = R₁⁻¹),   G = Σ b_I b_Iᵀ = R₂ᵀR₂,
    Ψ^[α]_I = (α!/s^|α|) √Φ_I b_Iᵀ T₂ (T₁T₂)ᵀ e_α,

so that no step applies M⁻¹ and the error grows like ε κ(√Φ P), not its square.  The
bound κ_F(√Φ P D) = sqrt(k Σ_j M_jj ‖row j of R⁻¹‖²) is returned per point; a pivot that
is not positive gives ``inf`` (the caller refuses the point and names it).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

_FLAGS = {"reassoc", "contract"}  # no 'nnan'/'ninf': a failed pivot must stay inf


# The (k, k) work matrices live in one array ``square`` and are addressed by these slots
# rather than by views: a view is a new array whose reference count is raised and dropped on
# every call, which cost about a tenth of the solve.
_M, _G, _R, _T1, _T2, _T = 0, 1, 2, 3, 4, 5


@nb.njit(cache=True, fastmath=_FLAGS, inline="always")
def _gram_upper(rows, kk, square, slot, k):
    """Upper triangle of rows[:, :kk] rows[:, :kk]ᵀ into square[slot] (k × k)."""
    for a in range(k):
        for b in range(a, k):
            acc = 0.0
            for q in range(kk):
                acc += rows[a, q] * rows[b, q]
            square[slot, a, b] = acc


@nb.njit(cache=True, fastmath=_FLAGS, inline="always")
def _cholesky_inverse(square, m, r, t, k, pivot):
    """The upper triangles of R with RᵀR = square[m] (upper triangle read) into square[r] and
    of T = R⁻¹ into square[t], 1/R_jj into ``pivot``; False if a pivot failed.  The lower
    triangles are neither written nor read."""
    ok = True
    for j in range(k):
        acc = square[m, j, j]
        for p in range(j):
            acc -= square[r, p, j] * square[r, p, j]
        if not acc > 0.0:
            ok = False
            acc = 1.0
        root = math.sqrt(acc)
        square[r, j, j] = root
        pivot[j] = 1.0 / root
        for b in range(j + 1, k):
            acc = square[m, j, b]
            for p in range(j):
                acc -= square[r, p, j] * square[r, p, b]
            square[r, j, b] = acc * pivot[j]
    for i in range(k - 1, -1, -1):
        square[t, i, i] = pivot[i]
        for q in range(i + 1, k):
            acc = 0.0
            for p in range(i + 1, q + 1):
                acc += square[r, i, p] * square[t, p, q]
            square[t, i, q] = -acc * pivot[i]
    return ok


def fast_derivatives(indptr, dx, phi, scale, exps, cols, fac, deg):
    """Ψ^[α] for every pair and κ_F per point (arguments as ``_fast_derivatives``).

    Returns
    -------
    vals : list of ndarray, shape (P,) each
        Ψ^[α] of the pairs, one array per α.
    cond : ndarray, shape (n,)
    """
    vals = tuple(np.empty(phi.size) for _ in range(cols.size))
    cond = np.empty(indptr.size - 1)
    _fast_derivatives(indptr, dx, phi, scale, exps, cols, fac, deg, vals, cond)
    return list(vals), cond


@nb.njit(cache=True, fastmath=_FLAGS)
def _fast_derivatives(indptr, dx, phi, scale, exps, cols, fac, deg, vals, cond):
    """Ψ^[α] for every pair and κ_F per point, written into ``vals`` and ``cond``.

    Parameters
    ----------
    indptr : int64 (n + 1,)
        Pairs of point i are indptr[i]:indptr[i + 1] (sorted by i).
    dx : float64 (dim, P)
        Displacements x_I − x of the pairs.
    phi : float64 (P,)
        Window values Φ_I (times w_I).
    scale : float64 (n,)
        Reference scale s of every point (ξ_I = dx / s).
    exps : int64 (k, dim)
        Exponents of the monomials of P_m.
    cols, fac, deg : (n_alpha,)
        Column of e_α in P_m, α! and |α| of every requested derivative.
    vals : tuple of n_alpha float64 arrays (P,), output (separate arrays: an operator built
        on a row of one 2D array would be copied by scipy; Numba compiles, and caches, one
        version per number of derivatives)
    cond : float64 (n,), output
    """
    n = indptr.size - 1
    width = 0
    for i in range(n):
        width = max(width, indptr[i + 1] - indptr[i])
    work = new_work(exps, cols.size, width)
    for i in range(n):
        lo, hi = indptr[i], indptr[i + 1]
        cond[i] = solve_point(dx[:, lo:hi], phi[lo:hi], scale[i], exps, cols, fac, deg, work)
        for al in range(cols.size):
            out = vals[al]
            for q in range(hi - lo):
                out[lo + q] = work[3][al, q]


@nb.njit(cache=True)
def new_work(exps, n_alpha, width):
    """The per-point work arrays of ``solve_point`` for rows of up to ``width`` neighbours:
    (a_rows, b_rows (k, width), root (width,), psi (n_alpha, width), powers (dim, m + 1,
    width), the six (k, k) matrices M, G, R, T₁, T₂, T in ``square`` (6, k, k), image
    (k, n_alpha), pivot (k,))."""
    k, dim = exps.shape
    order = 0
    for c in range(k):
        total = 0
        for d in range(dim):
            total += exps[c, d]
        order = max(order, total)
    square = np.empty((6, k, k))
    return (
        np.empty((k, width)),
        np.empty((k, width)),
        np.empty(width),
        np.empty((n_alpha, width)),
        np.empty((dim, order + 1, width)),
        square,
        np.empty((k, n_alpha)),
        np.empty(k),
    )


@nb.njit(cache=True, fastmath=_FLAGS)
def solve_point(dx, phi, s_i, exps, cols, fac, deg, work):
    """Ψ^[α] of one point's neighbours into ``psi[:, :kk]`` of ``work``; returns κ_F (``inf`` if a
    pivot failed).

    dx (dim, kk) are the neighbours' displacements, phi (kk,) their window values, s_i the
    point's reference scale, ``work`` the arrays of ``new_work``; the other arguments as in
    ``_fast_derivatives``.  Every sum starts from its first term rather than from a zeroed
    array (zeroing loops become library calls, a few per point).
    """
    kk = phi.size
    k, dim = exps.shape
    n_alpha = cols.size
    a_rows, b_rows, root, psi, powers, square, image, pivot = work
    order = powers.shape[1] - 1
    inv_s = 1.0 / s_i
    # the rows a_I = √Φ_I P_m(ξ_I), ξ_I = dx_I / s, one monomial at a time over the
    # neighbours (unit-stride loops the compiler vectorises)
    for q in range(kk):
        root[q] = math.sqrt(phi[q])
    for d in range(dim if order > 0 else 0):  # m = 0: the basis is the constant alone
        for q in range(kk):
            powers[d, 1, q] = dx[d, q] * inv_s
        for e in range(2, order + 1):
            for q in range(kk):
                powers[d, e, q] = powers[d, e - 1, q] * powers[d, 1, q]
    for c in range(k):
        for q in range(kk):
            a_rows[c, q] = root[q]
        for d in range(dim):
            e = exps[c, d]
            if e:
                for q in range(kk):
                    a_rows[c, q] *= powers[d, e, q]
    # pass 1: M = AᵀA, T₁ = R₁⁻¹
    _gram_upper(a_rows, kk, square, _M, k)
    ok = _cholesky_inverse(square, _M, _R, _T1, k, pivot)
    # pass 2: B = A T₁ (rows b_I), G = BᵀB, T₂ = R₂⁻¹
    for c in range(k):
        coef = square[_T1, 0, c]
        for q in range(kk):
            b_rows[c, q] = a_rows[0, q] * coef
        for a in range(1, c + 1):
            coef = square[_T1, a, c]
            for q in range(kk):
                b_rows[c, q] += a_rows[a, q] * coef
    _gram_upper(b_rows, kk, square, _G, k)
    ok = _cholesky_inverse(square, _G, _R, _T2, k, pivot) and ok
    # T = T₁T₂ = R⁻¹ (upper triangular) and κ_F² = k Σ_a M_aa ‖row a of T‖²
    total = 0.0
    for a in range(k):
        row = 0.0
        for b in range(a, k):
            acc = 0.0
            for c in range(a, b + 1):
                acc += square[_T1, a, c] * square[_T2, c, b]
            square[_T, a, b] = acc
            row += acc * acc
        total += square[_M, a, a] * row
    c_i = math.sqrt(k * total)
    # image_α = T₂ (row cols[α] of T)ᵀ (α!/s^|α|): G⁻¹T₁ᵀ e_α, scaled
    for al in range(n_alpha):
        col = cols[al]
        f = fac[al]
        for _ in range(deg[al]):
            f *= inv_s
        for a in range(k):
            acc = 0.0
            for b in range(max(a, col), k):  # T is upper triangular: T[col, b] = 0 for b < col
                acc += square[_T2, a, b] * square[_T, col, b]
            image[a, al] = acc * f
    for al in range(n_alpha):
        coef = image[0, al]
        for q in range(kk):
            psi[al, q] = b_rows[0, q] * coef
        for a in range(1, k):
            coef = image[a, al]
            for q in range(kk):
                psi[al, q] += b_rows[a, q] * coef
        for q in range(kk):
            psi[al, q] *= root[q]
    return c_i if (ok and math.isfinite(c_i)) else np.inf
