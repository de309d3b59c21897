"""The whole fast MLS build in two compiled passes: points and nodes in, operators out.

``mls.shape_functions`` (``method="fast"``) on the NumPy path writes the pairs (i, j, dx, r),
then the window values, the scales and the shape functions, each a pass over pair-sized
arrays.  Here the evaluation points are visited cell by cell, twice: ``_visit`` finds each
point's neighbours in the cell list of ``_search`` (the same test r < support·ρ_J, the same
arithmetic, so the same pairs) and records them as 4-byte cell-list indices; ``_build`` sorts
each point's neighbours by node index, evaluates the window, solves the point's least-squares
problem with ``_mls.solve_point`` and writes the node indices and the Ψ^[α] straight into the
rows of the operators.  About 48 bytes per pair are written instead of about 130.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from meshfree_lab.compiled._mls import _FLAGS, new_work, solve_point
from meshfree_lab.compiled._prefetch import prefetch_write
from meshfree_lab.compiled._search import SHORT_ROW, _beyond_reach, _cell_range, scatter_grid

#: the windows this pass can evaluate: their ``profile`` codes
KIM_KIM, WENDLAND_C2 = 0, 1
#: neighbour lists are padded to a multiple of this with zero-weight rows
PAD = 4
#: the rows of the point this many places ahead in the visit are prefetched for writing
AHEAD = 3


@nb.njit(cache=True, inline="always")
def _profile(kind, j, q):
    """f(q) of the window, q < 1: (1 − q)^j (Kim–Kim) or (1 − q)⁴(1 + 4q) (Wendland C2),
    by products (a power call per pair would cost as much as the search)."""
    s = 1.0 - q
    if kind == KIM_KIM:
        v = s
        for _ in range(j - 1):
            v *= s
        return v
    s2 = s * s
    return s2 * s2 * (1.0 + 4.0 * q)


# A separate function called from Python, without fast-math: the search must make the NumPy
# path's decisions r < R bit for bit.  Inlined into a fast-math loop, t0² + t1² + t2² would be
# contracted into fused multiply-adds and pairs on the rim would move.
@nb.njit(cache=True)
def _visit(xq, xs, rad_s, reach, cell, lo, shape, start, cellmax, hits, per_query, qa, pos):
    """The neighbours of the queries from ``qa`` on, in visiting order, into ``hits`` from
    ``pos`` on (cell-list indices s, int32) and ``per_query`` (their number per query), as
    ``_search._scan`` decides them.  Stops before a query whose pairs would not fit; returns
    (next query, next position)."""
    n = xq.shape[0]
    room = hits.size
    while qa < n:
        l0, h0 = _cell_range(xq[qa, 0], reach, lo[0], cell, shape[0])
        l1, h1 = _cell_range(xq[qa, 1], reach, lo[1], cell, shape[1])
        l2, h2 = _cell_range(xq[qa, 2], reach, lo[2], cell, shape[2])
        k = pos
        for c0 in range(l0, h0 + 1):
            for c1 in range(l1, h1 + 1):
                for c2 in range(l2, h2 + 1):
                    c = (c0 * shape[1] + c1) * shape[2] + c2
                    if start[c] == start[c + 1]:
                        continue
                    if _beyond_reach(xq, qa, c0, c1, c2, lo, cell, cellmax[c]):
                        continue
                    for s in range(start[c], start[c + 1]):
                        t0 = xs[s, 0] - xq[qa, 0]
                        t1 = xs[s, 1] - xq[qa, 1]
                        t2 = xs[s, 2] - xq[qa, 2]
                        rr = t0 * t0 + t1 * t1 + t2 * t2
                        big = rad_s[s]
                        if rr < big * big * 1.000001:
                            if math.sqrt(rr) < big:
                                if k == room:
                                    return qa, pos  # full: the caller grows hits
                                hits[k] = s
                                k += 1
        per_query[qa] = k - pos
        pos = k
        qa += 1
    return qa, pos


@nb.njit(cache=True, fastmath=_FLAGS)
def _build(
    xq, q_order, xs, ids, hits, per_query, rho_s, amp_s, w_s, rho_uniform, dim, kind, j_exp,
    exps, cols, fac, deg, indptr, indices, vals, cond,
):  # fmt: skip
    """The rows of ``_visit``'s pairs, query by query: sorted by node index, their window
    values, the point's solve; the node indices and Ψ^[α] written at indptr[a] (``indices``,
    ``vals``), κ_F per point."""
    n = q_order.size
    n_alpha = cols.size
    width = 1
    for qa in range(n):
        width = max(width, per_query[qa])
    width = -(-width // PAD) * PAD
    buf_j = np.empty(width, np.int64)
    buf_s = np.empty(width, np.int64)
    perm = np.empty(width, np.int64)
    dx = np.empty((dim, width))
    phi = np.empty(width)
    work = new_work(exps, n_alpha, width)
    first = 0
    for qa in range(n):
        a = q_order[qa]
        kk = per_query[qa]
        if qa + AHEAD < n:  # the rows written AHEAD points from now: their first, middle
            # and last element (a row of up to 24 values spans at most three cache lines)
            later = q_order[qa + AHEAD]
            r0, r1 = indptr[later], indptr[later + 1] - 1
            prefetch_write(indices, r0)
            prefetch_write(indices, r1)
            prefetch_write(cond, later)
            for al in range(n_alpha):
                prefetch_write(vals[al], r0)
                prefetch_write(vals[al], (r0 + r1) // 2)
                prefetch_write(vals[al], r1)
        for p in range(kk):
            buf_s[p] = hits[first + p]
            buf_j[p] = ids[buf_s[p]]
        first += kk
        # the row sorted by node index (the operators' column order): an insertion sort
        # of (j, s) for the usual short rows, a merge sort for long ones
        if kk <= SHORT_ROW:
            for p in range(1, kk):
                key_j, key_s = buf_j[p], buf_s[p]
                q = p
                while q > 0 and buf_j[q - 1] > key_j:
                    buf_j[q], buf_s[q] = buf_j[q - 1], buf_s[q - 1]
                    q -= 1
                buf_j[q], buf_s[q] = key_j, key_s
        else:
            perm[:kk] = np.argsort(buf_j[:kk], kind="mergesort")
            buf_j[:kk], buf_s[:kk] = buf_j[perm[:kk]], buf_s[perm[:kk]]
        total_rho = 0.0
        for p in range(kk):
            s = buf_s[p]
            rr = 0.0
            for d in range(dim):
                dx[d, p] = xs[s, d] - xq[qa, d]
                rr += dx[d, p] * dx[d, p]
            h = rho_s[s]
            # r only sets the window's value here (``_visit`` decided the pairs)
            value = amp_s[s] * _profile(kind, j_exp, math.sqrt(rr) / h)
            phi[p] = value * w_s[s] if w_s.size else value
            total_rho += h
        s_a = rho_uniform if rho_uniform > 0 else (total_rho / kk if kk else 1.0)
        # padded to a multiple of PAD neighbours with zero-weight rows, which add exact zeros
        # to every sum: loops of a few fixed lengths run faster than of ragged ones
        padded = -(-kk // PAD) * PAD
        for p in range(kk, padded):
            phi[p] = 0.0
            for d in range(dim):
                dx[d, p] = 0.0
        cond[a] = solve_point(dx[:, :padded], phi[:padded], s_a, exps, cols, fac, deg, work)
        psi = work[3]
        row = indptr[a]
        for p in range(kk):
            indices[row + p] = buf_j[p]
        for al in range(n_alpha):
            out = vals[al]
            for p in range(kk):
                out[row + p] = psi[al, p]


class _Plan:
    """The inputs of ``_visit`` and ``_build`` for one build (see ``plan``)."""

    def __init__(self, grid, rho, dim, window, weights):
        xq, q_order, xs, order, rad_s, _, _, reach, cell, lo, shape, start, cellmax = grid
        self.visit_args = (xq, xs, rad_s, reach, cell, lo, shape, start, cellmax)
        self.xq, self.q_order, self.xs, self.order = xq, q_order, xs, order
        self.rho_s = np.ascontiguousarray(rho[order])
        self.w_s = (
            np.zeros(0) if weights is None else np.ascontiguousarray(weights[order], dtype=float)
        )
        self.rho_uniform = float(rho[0]) if np.all(rho == rho[0]) else -1.0
        self.kind, self.j_exp, c_dim = window
        self.amp_s = c_dim / self.rho_s**dim  # the window's C/ρⁿ per node, as ``Kernel`` forms it
        self.dim = dim

    def visit(self):
        """(hits, per_query): every query's neighbours from ``_visit``, its buffer grown as
        needed."""
        n_eval = self.xq.shape[0]
        hits = np.empty(max(1024, 24 * n_eval), np.int32)
        per_query = np.empty(n_eval, np.int64)
        qa, pos = _visit(*self.visit_args, hits, per_query, 0, 0)
        while qa < n_eval:  # more pairs than room: grow, and go on from the query that stopped
            hits = np.concatenate([hits[:pos], np.empty(hits.size, np.int32)])
            qa, pos = _visit(*self.visit_args, hits, per_query, qa, pos)
        return hits[:pos], per_query

    def build(self, hits, per_query, exps, cols, fac, deg, indptr, indices, vals, cond):
        """``_build`` on this plan's points into the given outputs."""
        _build(
            self.xq, self.q_order, self.xs, self.order, hits, per_query, self.rho_s,
            self.amp_s, self.w_s, self.rho_uniform, self.dim, self.kind, self.j_exp, exps,
            cols, fac, deg, indptr, indices, vals, cond,
        )  # fmt: skip


def plan(x_eval, nodes, rho, support, window, weights):
    """The cell list and per-node window data of a build, or ``None`` (arguments as
    ``fast_operators``): the cell list declines (see ``_search.scatter_grid``) or the node
    count does not fit int32 indices."""
    if len(nodes) >= 2**31 - 1:
        return None
    grid = scatter_grid(x_eval, nodes, support * rho, False)
    if grid is None:
        return None
    return _Plan(grid, rho, x_eval.shape[1], window, weights)


def fast_operators(x_eval, nodes, rho, support, window, weights, exps, cols, fac, deg):
    """The fast Ψ^[α] of every pair as CSR parts, or ``None`` (the caller takes the NumPy path).

    Parameters
    ----------
    x_eval : ndarray, shape (n_eval, dim); nodes : ndarray, shape (n_nodes, dim)
    rho : ndarray, shape (n_nodes,)
        Window radii ρ_J (node J sees x when |x_J − x| < support · ρ_J).
    support : float
    window : (kind, j, C)
        ``KIM_KIM`` or ``WENDLAND_C2``, the Kim–Kim exponent, the normalisation C (the
        window is C/ρⁿ f(r/ρ)).
    weights : ndarray, shape (n_nodes,) or None
        Node weights w_J (multiply Φ).
    exps, cols, fac, deg
        As ``_mls._fast_derivatives``.

    Returns
    -------
    (indices, indptr, vals, cond, counts) or None
        int32 column indices (P,), indptr (n_eval + 1,), a list of n_alpha value arrays (P,),
        κ_F (n_eval,) (``inf`` where a pivot failed) and the neighbour counts (n_eval,).
        ``None`` when ``plan`` declines.
    """
    todo = plan(x_eval, nodes, rho, support, window, weights)
    if todo is None:
        return None
    hits, per_query = todo.visit()
    indptr, counts = row_offsets(todo.q_order, per_query, hits.size)
    indices = np.empty(hits.size, np.int32)
    vals = tuple(np.empty(hits.size) for _ in range(cols.size))
    cond = np.empty(len(x_eval))
    todo.build(hits, per_query, exps, cols, fac, deg, indptr, indices, vals, cond)
    return indices, indptr, list(vals), cond, counts


def row_offsets(q_order, per_query, n_pairs):
    """(indptr, counts) of the operators from the neighbour counts in visiting order:
    int32 offsets below 2³¹ pairs, (n_eval + 1,), and counts (n_eval,) in point order."""
    counts = np.empty(per_query.size, dtype=np.int64)
    counts[q_order] = per_query
    indptr = np.zeros(per_query.size + 1, dtype=np.int32 if n_pairs < 2**31 - 1 else np.int64)
    np.cumsum(counts, out=indptr[1:])
    return indptr, counts
