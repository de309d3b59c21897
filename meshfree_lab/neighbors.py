"""Radius neighbour search with a k-d tree, returned as flat pair arrays.

Every meshfree operator in the workbook starts here: the pairs (i, j) of an
evaluation point x_i and a node x_j closer than the support radius, and the
displacement ``dx = x_j - x_i``.  The search is O(N log N) through
``scipy.spatial.cKDTree``; no dense N × N distance matrix is ever formed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from meshfree_lab import compiled
from meshfree_lab._checks import real_array

__all__ = ["Pairs", "find_pairs", "as_points", "per_node_radius"]


def as_points(x, name="points", dim=None):
    """Return ``x`` as a float array of shape (N, dim), with clear errors.

    A 1D array of length N is read as N points on a line (shape (N, 1)).
    """
    arr = real_array(x, name, finite=False)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ValueError(f"{name} must have shape (N, dim); got an array of shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains non-finite coordinates (NaN or inf)")
    if dim is not None and arr.shape[1] != dim:
        raise ValueError(f"{name} has dimension {arr.shape[1]} but {dim} was expected")
    return arr


def per_node_radius(radius, n, name="radius", what="one per node"):
    """``radius`` as an array of shape (n,): a scalar is repeated; values must be positive.

    Raises ``ValueError`` naming ``name`` for a wrong shape or a non-positive or
    non-finite value.
    """
    rad = real_array(radius, name, finite=False)
    if rad.ndim == 0:
        rad = np.full(n, float(rad))
    elif rad.shape != (n,):
        raise ValueError(
            f"{name} must be a scalar or have shape ({n},) ({what}), got shape {rad.shape}"
        )
    if not np.all(np.isfinite(rad)) or np.any(rad <= 0):
        raise ValueError(f"{name} must be positive and finite (check h or rho)")
    return rad


@dataclass(frozen=True, init=False)
class Pairs:
    """Neighbour pairs between evaluation points and nodes, sorted by (i, j).

    Attributes
    ----------
    i : ndarray of int, shape (P,)
        Index of the evaluation point.  Pairs built from row offsets (``indptr``) form it
        on first access (8 bytes per pair that a caller using ``indptr`` never writes).
    j : ndarray of int, shape (P,)
        Index of the node.
    dx : ndarray, shape (P, dim)
        Displacement x_nodes[j] - x_eval[i] (node minus evaluation point).
    r : ndarray, shape (P,)
        Distance |dx|.
    n_eval, n_nodes : int
        Numbers of evaluation points and nodes (the shape of the operators).
    indptr : ndarray of int, shape (n_eval + 1,)
        The pairs of point i are ``indptr[i]:indptr[i + 1]`` (formed on first access when
        the pairs were given by ``i``).

    Parameters
    ----------
    i, j, dx, r, n_eval, n_nodes
        As the attributes; ``i`` may be ``None`` when ``indptr`` is given.
    indptr : ndarray of int, shape (n_eval + 1,), optional
    """

    j: np.ndarray
    dx: np.ndarray
    r: np.ndarray
    n_eval: int
    n_nodes: int

    def __init__(self, i, j, dx, r, n_eval, n_nodes, *, indptr=None):
        if i is None and indptr is None:
            raise ValueError("give the point index i of every pair, or the row offsets indptr")
        fields = {"j": j, "dx": dx, "r": r, "n_eval": n_eval, "n_nodes": n_nodes}
        for name, value in {**fields, "_i": i, "_indptr": indptr}.items():
            object.__setattr__(self, name, value)  # frozen: set once, here

    @property
    def i(self):
        if self._i is None:
            point = np.arange(self.n_eval, dtype=np.int64)
            object.__setattr__(self, "_i", np.repeat(point, np.diff(self._indptr)))
        return self._i

    @property
    def indptr(self):
        if self._indptr is None:
            offsets = np.zeros(self.n_eval + 1, dtype=np.int64)
            np.cumsum(np.bincount(self._i, minlength=self.n_eval), out=offsets[1:])
            object.__setattr__(self, "_indptr", offsets)
        return self._indptr

    def __len__(self):
        return int(self.j.size)

    def counts(self):
        """Number of neighbours of every evaluation point, shape (n_eval,)."""
        return np.diff(self.indptr)

    def matrix(self, values):
        """CSR matrix of shape (n_eval, n_nodes) with ``values[p]`` at (i[p], j[p])."""
        values = np.asarray(values, dtype=float)
        if values.shape != self.j.shape:
            raise ValueError(f"values must have shape {self.j.shape}, got {values.shape}")
        return sp.csr_matrix((values, self.j, self.indptr), shape=(self.n_eval, self.n_nodes))


def find_pairs(x_eval, x_nodes, radius, *, eval_radius=None):
    """All pairs (i, j) with |x_nodes[j] - x_eval[i]| < R.

    Parameters
    ----------
    x_eval : array_like, shape (n_eval, dim)
        Evaluation points x_i.
    x_nodes : array_like, shape (n_nodes, dim)
        Nodes (particles) x_j.
    radius : float or array_like, shape (n_nodes,)
        Support radius, one scalar or one per node ("scatter": R = radius[j]).
        Pass ``None`` when ``eval_radius`` is given.
    eval_radius : array_like, shape (n_eval,), optional
        One radius per evaluation point instead ("gather": R = eval_radius[i]).

    Returns
    -------
    Pairs
        Sorted by i, then j.  The inequality is strict: a node exactly on the
        rim of a compactly supported kernel has zero weight and is left out.
    """
    x_eval = as_points(x_eval, "x_eval")
    x_nodes = as_points(x_nodes, "x_nodes")
    if x_eval.shape[1] != x_nodes.shape[1]:
        raise ValueError(
            f"x_eval has dimension {x_eval.shape[1]} but x_nodes has "
            f"{x_nodes.shape[1]}; pass points of the same dimension"
        )
    n_eval, n_nodes = len(x_eval), len(x_nodes)

    if (radius is None) == (eval_radius is None):
        raise ValueError("give exactly one of radius (per node or scalar) and eval_radius")
    if eval_radius is not None:
        rad = real_array(eval_radius, "eval_radius", finite=False)
        if rad.shape != (n_eval,):
            raise ValueError(f"eval_radius must have shape ({n_eval},), got {rad.shape}")
        rad = per_node_radius(rad, n_eval, "eval_radius", "one per evaluation point")
    else:
        rad = per_node_radius(radius, n_nodes, "radius")

    gather = eval_radius is not None
    if compiled.use_for(points=n_eval + n_nodes):
        from meshfree_lab.compiled._search import radius_pairs

        found = radius_pairs(x_eval, x_nodes, rad, gather)
        if found is not None:
            indptr, j, dx, r = found
            return Pairs(None, j, dx, r, n_eval, n_nodes, indptr=indptr)
    if n_eval and n_nodes and rad.min() == rad.max() and _same_points(x_eval, x_nodes):
        i, j, counts = _self_pairs(x_nodes, float(rad[0]))
    else:
        i, j, counts = _class_pairs(x_eval, x_nodes, rad, gather)
    # column by column from contiguous copies: a repeat and a take, no 2D gather
    dx = np.empty((x_eval.shape[1], i.size))
    r = np.zeros(i.size)
    for d in range(x_eval.shape[1]):
        np.subtract(
            np.take(np.ascontiguousarray(x_nodes[:, d]), j),
            np.repeat(np.ascontiguousarray(x_eval[:, d]), counts),
            out=dx[d],
        )
        r += dx[d] * dx[d]
    np.sqrt(r, out=r)
    dx = dx.T  # (P, dim), each coordinate contiguous
    if rad.size and rad.min() == rad.max():
        keep = r < rad[0]  # strict: the rim has zero weight (the tree returns r <= R)
    else:
        keep = r < (rad[i] if gather else rad[j])
    if not np.all(keep):
        i, j, dx, r = i[keep], j[keep], dx[keep], r[keep]
    return Pairs(i, j, dx, r, n_eval, n_nodes)


def _same_points(a, b):
    """True when the evaluation points are the nodes (same array or equal values)."""
    return a is b or (a.shape == b.shape and np.array_equal(a, b))


def _sorted_pairs(i, j, n_eval, n_nodes):
    """(i, j) sorted by i, then j, and the count per i, through scipy's CSR conversion (C
    speed, unlike lexsort)."""
    order = sp.csr_matrix((np.ones(i.size, dtype=np.int8), (i, j)), shape=(n_eval, n_nodes))
    order.sort_indices()
    counts = np.diff(order.indptr)
    i = np.repeat(np.arange(n_eval, dtype=np.int64), counts)
    return i, order.indices.astype(np.int64), counts


def _self_pairs(x, radius):
    """Sorted (i, j) with |x_i − x_j| <= radius for one point set and one radius, and counts.

    The k-d tree's ``query_pairs`` finds each unordered pair once (a < b), about four
    times faster than ``sparse_distance_matrix``, which finds both orders; the pairs are
    mirrored and the diagonal added.
    """
    n = len(x)
    index = np.int32 if n < 2**31 - 1 else np.int64  # scipy's CSR takes int32 without a copy
    ab = cKDTree(x).query_pairs(radius, output_type="ndarray").astype(index)
    diag = np.arange(n, dtype=index)
    i = np.concatenate([ab[:, 0], ab[:, 1], diag])
    j = np.concatenate([ab[:, 1], ab[:, 0], diag])
    del ab
    return _sorted_pairs(i, j, n, n)


def _class_pairs(x_eval, x_nodes, rad, gather):
    """Sorted (i, j) with |x_nodes[j] − x_eval[i]| <= R (per node, or per point if gather),
    and the count per i.

    Each class of radii within a factor 2 is searched at its own largest radius: one
    search at the global maximum would return (R_max/R_min)^dim too many candidates when
    the radius varies (a density jump in SPH, graded nodes in MLS).
    """
    n_eval, n_nodes = len(x_eval), len(x_nodes)
    rows, cols = [], []
    if n_eval and n_nodes:
        tree_fixed = cKDTree(x_nodes if gather else x_eval)
        for members in _radius_classes(rad):
            pts = (x_eval if gather else x_nodes)[members]
            coo = cKDTree(pts).sparse_distance_matrix(
                tree_fixed, float(rad[members].max()), output_type="coo_matrix"
            )
            keep = coo.data < rad[members][coo.row]
            a, b = members[coo.row[keep]], coo.col[keep]
            rows.append(a if gather else b)
            cols.append(b if gather else a)
    i = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    j = np.concatenate(cols) if cols else np.zeros(0, dtype=np.int64)
    return _sorted_pairs(i, j, n_eval, n_nodes)


def _radius_classes(rad):
    """Index arrays of the points whose radii lie within a factor 2 of each other."""
    level = np.floor(np.log2(rad / rad.min())).astype(np.int64)
    order = np.argsort(level, kind="stable")
    bounds = np.flatnonzero(np.diff(level[order])) + 1
    return np.split(order, bounds)
