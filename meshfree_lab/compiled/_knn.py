"""k-nearest-node distances and the support rule of ``mls.knn_support``, compiled by Numba.

The nodes are sorted into cells of about two nodes each (the counting sort of ``_search``);
each query scans rings of cells around its own until the k-th smallest distance found is
shorter than the distance to the unscanned cells.  It returns the k-th distance of every query
and, for the support rule, raises ``reach[J]`` to |x_J − x| for every node J no farther from
x than that k-th distance (ties included, within ``TIE``), which is the rule the NumPy path
computes from the k-d tree (``tests/test_compiled.py``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from meshfree_lab.compiled._search import box, sorted_by_cell

#: a node counts as tied with the k-th nearest within this relative distance
TIE = 1e-12
#: nodes per cell on average
PER_CELL = 2.0
#: the cell list declines (the k-d tree takes over) when a cell holds more nodes than this
MAX_PER_CELL = 64
#: and when a query lies farther than this many cells outside the nodes' box
MAX_OUTSIDE_CELLS = 16.0
# the scan compares squared distances (one square root per kept node, not per candidate):
# the tie tolerance and the rounding margin of the ring test, squared
_TIE_SQUARED = (1.0 + TIE) ** 2
_MARGIN_SQUARED = (1.0 - 1e-9) ** 2


@nb.njit(cache=True)
def _scan(xq, xs, k, cell, lo, shape, start, kth, reach, update, cand_s, cand_d):
    """k-th distance of every query into ``kth``; with ``update``, raise ``reach`` (see module).

    Queries and nodes come sorted by cell, and ``kth`` and ``reach`` are in that order too:
    every array is then read and written nearly in sequence.  ``best`` and ``cand_d`` hold
    squared distances; the distances written are their square roots, the numbers
    ``math.sqrt`` of the same sum gives.
    """
    best = np.empty(k)
    own = np.empty(3, np.int64)
    for a in range(xq.shape[0]):
        for d in range(3):
            own[d] = min(max(int(math.floor((xq[a, d] - lo[d]) / cell)), 0), shape[d] - 1)
        n_best = 0
        n_cand = 0
        ring = 0
        while True:
            l0, h0 = max(own[0] - ring, 0), min(own[0] + ring, shape[0] - 1)
            l1, h1 = max(own[1] - ring, 0), min(own[1] + ring, shape[1] - 1)
            l2, h2 = max(own[2] - ring, 0), min(own[2] + ring, shape[2] - 1)
            for c0 in range(l0, h0 + 1):
                for c1 in range(l1, h1 + 1):
                    for c2 in range(l2, h2 + 1):
                        far = max(abs(c0 - own[0]), abs(c1 - own[1]), abs(c2 - own[2]))
                        if far != ring:
                            continue  # scanned in an earlier ring
                        c = (c0 * shape[1] + c1) * shape[2] + c2
                        for s in range(start[c], start[c + 1]):
                            t0 = xs[s, 0] - xq[a, 0]
                            t1 = xs[s, 1] - xq[a, 1]
                            t2 = xs[s, 2] - xq[a, 2]
                            r = t0 * t0 + t1 * t1 + t2 * t2  # squared
                            cand_s[n_cand] = s
                            cand_d[n_cand] = r
                            n_cand += 1
                            if n_best < k or r < best[n_best - 1]:
                                q = n_best if n_best < k else k - 1
                                while q > 0 and best[q - 1] > r:
                                    best[q] = best[q - 1]
                                    q -= 1
                                best[q] = r
                                if n_best < k:
                                    n_best += 1
            # every node closer than `covered` lies in the cells scanned so far
            covered = np.inf
            for d in range(3):
                if own[d] - ring > 0:
                    covered = min(covered, xq[a, d] - (lo[d] + (own[d] - ring) * cell))
                if own[d] + ring < shape[d] - 1:
                    covered = min(covered, lo[d] + (own[d] + ring + 1) * cell - xq[a, d])
            if covered == np.inf:
                break  # the whole grid is scanned
            # the margin covers the rounding of the cell index of a node on a cell boundary
            if n_best == k and best[k - 1] * _TIE_SQUARED < covered * covered * _MARGIN_SQUARED:
                break
            ring += 1
        kth[a] = math.sqrt(best[k - 1])
        if update:
            limit = best[k - 1] * _TIE_SQUARED
            for c in range(n_cand):
                if cand_d[c] <= limit:
                    s = cand_s[c]
                    r = math.sqrt(cand_d[c])
                    if r > reach[s]:
                        reach[s] = r


class _Grid:
    """The nodes sorted into cells (about two per cell), padded to three coordinates."""

    def __init__(self, nodes):
        n, dim = nodes.shape
        self.dim = dim
        self.lo = np.zeros(3)
        self.lo[:dim], self.hi = box(nodes)
        extent = np.maximum(self.hi - self.lo[:dim], 0.0)
        volume = float(np.prod(extent[extent > 0])) if np.any(extent > 0) else 1.0
        used = max(int(np.sum(extent > 0)), 1)
        self.cell = (PER_CELL * volume / n) ** (1.0 / used) if n > 1 else 1.0
        if not self.cell > 0 or not np.isfinite(self.cell):
            self.cell = 1.0
        self.shape = np.ones(3, dtype=np.int64)
        self.shape[:dim] = np.floor(extent / self.cell).astype(np.int64) + 1
        self.order, self.start, self.xs = sorted_by_cell(nodes, self.cell, self.lo, self.shape)
        self.crowded = int(np.diff(self.start).max()) > MAX_PER_CELL

    def queries(self, points):
        """(points sorted cell by cell and padded to three coordinates, their order), or None
        if some lie too far outside the nodes' box for the rings to stay small."""
        reach = MAX_OUTSIDE_CELLS * self.cell
        if np.any(points < self.lo[: self.dim] - reach) or np.any(points > self.hi + reach):
            return None
        q_order, _, xq = sorted_by_cell(points, self.cell, self.lo, self.shape)
        return xq, q_order


def knn_reach(nodes, x_eval, k):
    """The support rule's ``reach`` of every node, or ``None`` (the caller uses the tree).

    Parameters
    ----------
    nodes : ndarray, shape (n_nodes, dim), dim ≤ 3
    x_eval : ndarray, shape (n_eval, dim) or None (the nodes themselves)
    k : int, 1 ≤ k ≤ n_nodes

    Returns
    -------
    ndarray, shape (n_nodes,) or None
        max(d_k(x_J), max{|x_J − x_i| : |x_J − x_i| ≤ (1 + TIE) d_k(x_i)}) per node J, d_k
        the distance to the k-th nearest node and x_i the evaluation points.
    """
    n, dim = nodes.shape
    if dim > 3 or n == 0:
        return None
    grid = _Grid(nodes)
    if grid.crowded:
        return None
    on_eval = None if x_eval is None else grid.queries(x_eval)
    if x_eval is not None and on_eval is None:
        return None
    cand_s, cand_d = np.empty(n, np.int64), np.empty(n)
    args = (grid.xs, k, grid.cell, grid.lo, grid.shape, grid.start)
    reach = np.zeros(n)  # in the grid's order of the nodes
    kth = np.empty(n)
    # the nodes, sorted as the grid holds them, are their own queries: their k-th distances
    # (and, without x_eval, the rule's second term)
    _scan(grid.xs, *args, kth, reach, x_eval is None, cand_s, cand_d)
    if x_eval is not None:
        _scan(on_eval[0], *args, np.empty(len(x_eval)), reach, True, cand_s, cand_d)
    out = np.empty(n)
    out[grid.order] = np.maximum(reach, kth)  # max is order-free: the terms in either order
    return out
