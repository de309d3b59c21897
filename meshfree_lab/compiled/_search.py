"""Cell-list radius search compiled by Numba (see ``meshfree_lab.compiled``).

The nodes are sorted into square cells (a counting sort); the evaluation points are visited
cell by cell, so that consecutive queries read the same few cells from the cache, and each
point's pairs are written to its own row, sorted by node index.  A first pass counts the
pairs of every point, so the output is allocated once at its exact size.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: a scatter search declines (the k-d tree takes over) beyond this spread of the radii
MAX_RADIUS_SPREAD = 8.0
#: and when the cells had to grow beyond this factor to keep their number bounded
MAX_CELL_GROWTH = 4.0
#: rows up to this length are sorted by insertion, longer ones by a merge sort
SHORT_ROW = 64


@nb.njit(cache=True)
def _cell_ids(x, cell, lo, shape):
    n, dim = x.shape
    cid = np.empty(n, np.int64)
    for p in range(n):
        c = 0
        for d in range(3):
            v = 0
            if d < dim:
                v = min(max(int((x[p, d] - lo[d]) / cell), 0), shape[d] - 1)
            c = c * shape[d] + v
        cid[p] = c
    return cid


@nb.njit(cache=True)
def _counting_sort(cid, ncell):
    """(order, start): the points of cell c are order[start[c]:start[c + 1]], ascending."""
    start = np.zeros(ncell + 1, np.int64)
    for p in range(cid.size):
        start[cid[p] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(cid.size, np.int64)
    for p in range(cid.size):
        order[fill[cid[p]]] = p
        fill[cid[p]] += 1
    return order, start


def box(points):
    """(lo, hi) of the points per axis, shape (dim,) each: one reduction per column (NumPy's
    along axis 0 of an (N, dim) array is about ten times slower; ``nodes._bounding_box`` is
    the same outside ``compiled``, which imports nothing of the rest of the package)."""
    lo = np.array([points[:, d].min() for d in range(points.shape[1])])
    hi = np.array([points[:, d].max() for d in range(points.shape[1])])
    return lo, hi


def sorted_by_cell(points, cell, lo, shape):
    """(order, start, padded): points sorted cell by cell (the points of cell c are
    order[start[c]:start[c + 1]]) and, in that order, padded with zeros to three coordinates
    (the compiled loops then have a fixed length), shape (N, 3)."""
    order, start = _counting_sort(_cell_ids(points, cell, lo, shape), int(np.prod(shape)))
    padded = np.zeros((len(points), 3))
    padded[:, : points.shape[1]] = points[order]
    return order, start, padded


@nb.njit(cache=True, inline="always")
def _gap(xa, box, cell):
    return max(box - xa, xa - box - cell, 0.0)


@nb.njit(cache=True, inline="always")
def _beyond_reach(xq, qa, c0, c1, c2, lo, cell, largest):
    """True when the cell (c0, c1, c2) lies farther from query qa than ``largest``."""
    g0 = _gap(xq[qa, 0], lo[0] + c0 * cell, cell)
    g1 = _gap(xq[qa, 1], lo[1] + c1 * cell, cell)
    g2 = _gap(xq[qa, 2], lo[2] + c2 * cell, cell)
    return g0 * g0 + g1 * g1 + g2 * g2 > largest * largest * (1.0 + 1e-9)


@nb.njit(cache=True, inline="always")
def _cell_range(xa, reach, lo, cell, n_cells):
    # the widening covers the rounding of xa ± reach: a cell too many, never one too few
    reach = reach * (1.0 + 1e-9)
    c_lo = max(int(math.floor((xa - reach - lo) / cell)), 0)
    c_hi = min(int(math.floor((xa + reach - lo) / cell)), n_cells - 1)
    return c_lo, c_hi


@nb.njit(cache=True)
def _scan(
    xq,
    q_order,
    xs,
    ids,
    rad_s,
    rad_q,
    gather,
    reach_s,
    cell,
    lo,
    shape,
    start,
    cellmax,
    indptr,
    j_out,
    dx_out,
    r_out,
    fill,
    buf_j,
    buf_dx,
    buf_r,
    perm,
):
    """Count (``fill`` False: into indptr[a + 1]) or write the pairs of every query point.

    Pair (a, b) is kept when r < R, R = rad_q[a] (gather) or rad_s[b] (scatter); the
    displacement is xs[b] − x_a (x_a = xq[qa], a = q_order[qa]) and r = sqrt(Σ_d dx_d²),
    summed over d in order.
    """
    dim = dx_out.shape[0]
    for qa in range(q_order.size):
        a = q_order[qa]
        reach = rad_q[a] if gather else reach_s
        l0, h0 = _cell_range(xq[qa, 0], reach, lo[0], cell, shape[0])
        l1, h1 = _cell_range(xq[qa, 1], reach, lo[1], cell, shape[1])
        l2, h2 = _cell_range(xq[qa, 2], reach, lo[2], cell, shape[2])
        k = 0
        for c0 in range(l0, h0 + 1):
            for c1 in range(l1, h1 + 1):
                for c2 in range(l2, h2 + 1):
                    c = (c0 * shape[1] + c1) * shape[2] + c2
                    s0, s1 = start[c], start[c + 1]
                    if s0 == s1:
                        continue
                    # skip a cell whose largest radius cannot reach the point
                    if not gather and _beyond_reach(xq, qa, c0, c1, c2, lo, cell, cellmax[c]):
                        continue
                    for s in range(s0, s1):
                        t0 = xs[s, 0] - xq[qa, 0]
                        t1 = xs[s, 1] - xq[qa, 1]
                        t2 = xs[s, 2] - xq[qa, 2]
                        rr = t0 * t0 + t1 * t1 + t2 * t2  # unused coordinates are 0: exact
                        big = rad_q[a] if gather else rad_s[s]
                        if rr < big * big * 1.000001:
                            r = math.sqrt(rr)
                            if r < big:
                                if fill:
                                    buf_j[k] = ids[s]
                                    buf_r[k] = r
                                    for d in range(dim):
                                        buf_dx[d, k] = xs[s, d] - xq[qa, d]
                                k += 1
        if not fill:
            indptr[a + 1] = k
            continue
        # sort the row by node index, then write it once: insertion sort for the usual
        # short rows, a merge sort (O(k log k)) for long ones
        if k <= SHORT_ROW:
            for p in range(k):
                perm[p] = p
            for p in range(1, k):
                q = p
                while q > 0 and buf_j[perm[q - 1]] > buf_j[perm[q]]:
                    perm[q - 1], perm[q] = perm[q], perm[q - 1]
                    q -= 1
        else:
            perm[:k] = np.argsort(buf_j[:k], kind="mergesort")
        row = indptr[a]
        for p in range(k):
            src = perm[p]
            j_out[row + p] = buf_j[src]
            r_out[row + p] = buf_r[src]
            for d in range(dim):
                dx_out[d, row + p] = buf_dx[d, src]


@nb.njit(cache=True)
def _cell_max(rad_s, start):
    ncell = start.size - 1
    out = np.zeros(ncell)
    for c in range(ncell):
        for s in range(start[c], start[c + 1]):
            out[c] = max(out[c], rad_s[s])
    return out


def scatter_grid(x_eval, x_nodes, rad, gather):
    """The cell list of a radius search, or ``None`` when a cell list would be slow.

    Parameters as ``radius_pairs``.  Returns the arguments of ``_scan`` before ``indptr``:
    (xq, q_order, xs, order, rad_s, rad_q, gather, reach, cell, lo, shape, start, cellmax),
    the evaluation points sorted cell by cell (padded to three coordinates) and that order, the nodes
    sorted by cell (padded) and their original indices, the radii (sorted with the nodes in a
    scatter search), the largest radius, the cells and each cell's largest radius.
    """
    n_eval, dim = x_eval.shape
    n_nodes = len(x_nodes)
    if dim > 3 or n_eval == 0 or n_nodes == 0:
        return None
    r_med, r_max = float(np.median(rad)), float(rad.max())
    if not gather and r_max > MAX_RADIUS_SPREAD * r_med:
        return None
    cell0 = r_med if gather else max(r_med, r_max / 3.0)
    lo = np.zeros(3)
    lo[:dim], hi = box(x_nodes)
    extent = hi - lo[:dim]
    cell = cell0
    while float(np.prod(np.floor(extent / cell) + 1.0)) > 2.0 * n_nodes + 8:
        cell *= 1.25  # at most about two cells per node
        if cell > MAX_CELL_GROWTH * cell0:
            return None
    shape = np.ones(3, dtype=np.int64)
    shape[:dim] = np.floor(extent / cell).astype(np.int64) + 1
    order, start, xs = sorted_by_cell(x_nodes, cell, lo, shape)
    if x_eval is x_nodes or (x_eval.shape == x_nodes.shape and np.array_equal(x_eval, x_nodes)):
        q_order, xq = order, xs  # the nodes are the evaluation points: one sort serves both
    else:
        q_order, _, xq = sorted_by_cell(x_eval, cell, lo, shape)  # read in visiting order
    if gather:
        rad_s, cellmax, rad_q, reach = np.zeros(0), np.zeros(0), np.ascontiguousarray(rad), 0.0
    else:
        rad_s = np.ascontiguousarray(rad[order])
        cellmax, rad_q, reach = _cell_max(rad_s, start), np.zeros(0), r_max
    return xq, q_order, xs, order, rad_s, rad_q, gather, reach, cell, lo, shape, start, cellmax


def radius_pairs(x_eval, x_nodes, rad, gather):
    """All (i, j) with |x_nodes[j] − x_eval[i]| < R, sorted by (i, j), or ``None``.

    Parameters
    ----------
    x_eval : ndarray, shape (n_eval, dim), dim ≤ 3
    x_nodes : ndarray, shape (n_nodes, dim)
    rad : ndarray, shape (n_nodes,) (scatter, R = rad[j]) or (n_eval,) (``gather``, R = rad[i])
    gather : bool

    Returns
    -------
    (indptr, j, dx, r) or None
        As ``neighbors.find_pairs`` builds them: the pairs of point i are indptr[i]:indptr[i+1]
        (int64, (n_eval + 1,)), j int64 (P,), dx (P, dim) with each coordinate contiguous,
        r (P,); the point index i of each pair is not written (``Pairs.i`` forms it on demand).  ``None`` when a cell list would
        be slow for these points (radii spread more than ``MAX_RADIUS_SPREAD`` in a scatter
        search, or points so unevenly spread that the cells had to grow); the caller then
        uses the k-d tree.
    """
    args = scatter_grid(x_eval, x_nodes, rad, gather)
    if args is None:
        return None
    n_eval, dim = x_eval.shape
    indptr = np.zeros(n_eval + 1, dtype=np.int64)
    none_i, none_f, none_d = np.zeros(0, np.int64), np.zeros(0), np.zeros((dim, 0))
    _scan(*args, indptr, none_i, none_d, none_f, False, none_i, none_d, none_f, none_i)
    counts = indptr[1:].copy()
    np.cumsum(counts, out=indptr[1:])
    n_pairs = int(indptr[-1])
    width = int(counts.max()) if n_eval else 0
    j = np.empty(n_pairs, dtype=np.int64)
    dx = np.empty((dim, n_pairs))
    r = np.empty(n_pairs)
    _scan(
        *args, indptr, j, dx, r, True,
        np.empty(width, np.int64), np.empty((dim, width)), np.empty(width), np.empty(width, np.int64),
    )  # fmt: skip
    return indptr, j, dx.T, r
