"""The neighbour list of the SPH dynamics: a Verlet list with a skin, and its work arrays.

``NeighborCache`` finds the candidate pairs of a particle set (real particles and the ghosts
of its boundary) once, by a sort and binary searches on a line and with a k-d tree in 2D and
3D (O(N log N)), and keeps them while the particles have moved less than the skin allows.
At every evaluation it places them at the current positions (``_Neighbours``: the pair
indices and x_a − x_b, r_ab one contiguous array per axis) for the fused pass of
``meshfree_lab.sph.model``.

The pair-sized arrays of an evaluation (the geometry, the kernel values and the
temporaries of the pass) are lent by two pools of work arrays (``_Scratch``) that the
cache owns and keeps between evaluations: one of the pair count's length, one of a block's.
Once warm, an evaluation allocates no pair-sized array.  ``NeighborCache`` is imported
from ``meshfree_lab.sph.model`` or ``meshfree_lab.sph.integrate``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from meshfree_lab.neighbors import Pairs, find_pairs
from meshfree_lab.validation import deprecated_alias, real_scalar

__all__ = ["NeighborCache", "NeighbourCache"]

_REAL, _FLAG = np.dtype(np.float64), np.dtype(bool)


class _Scratch:
    """Work arrays of one length, lent in turn and kept between passes.

    ``reset(length)`` starts a pass over arrays of ``length`` elements: every array is free
    again.  ``real()`` and ``flag()`` lend the next free float64 or bool array, a view of the
    first ``length`` elements of a buffer that survives the pass (uninitialised: the borrower
    writes it whole).  ``release(mark)`` frees again what was lent since ``mark()``.  A
    buffer is allocated only when a pass needs more arrays, or longer ones, than any pass
    before; from then on a pass of the same shape allocates nothing.
    """

    def __init__(self):
        self._capacity, self.length = 0, -1
        self._reals, self._flags = [], []  # buffers of the capacity
        self._real_views, self._flag_views = [], []  # their first ``length`` elements
        self._next_real = self._next_flag = 0

    def reset(self, length):
        """Start a pass over arrays of ``length`` elements; returns the pool."""
        if length > self._capacity:  # with headroom: a rebuilt list is often a little longer
            self._reals, self._flags = [], []
            self._capacity, self.length = length + length // 8, -1
        if length != self.length:
            self.length = length
            self._real_views = [buffer[:length] for buffer in self._reals]
            self._flag_views = [buffer[:length] for buffer in self._flags]
        self._next_real = self._next_flag = 0
        return self

    def real(self):
        """A free float64 work array, shape (length,)."""
        k = self._next_real
        self._next_real = k + 1
        if k == len(self._real_views):
            self._reals.append(np.empty(self._capacity))
            self._real_views.append(self._reals[k][: self.length])
        return self._real_views[k]

    def flag(self):
        """A free bool work array, shape (length,)."""
        k = self._next_flag
        self._next_flag = k + 1
        if k == len(self._flag_views):
            self._flags.append(np.empty(self._capacity, dtype=bool))
            self._flag_views.append(self._flags[k][: self.length])
        return self._flag_views[k]

    def mark(self):
        """The state of the pool, for ``release``."""
        return self._next_real, self._next_flag

    def release(self, mark):
        """Free again the arrays lent since ``mark`` (they must no longer be used)."""
        self._next_real, self._next_flag = mark


def _gather(values, index, out):
    """``values[index]`` written into ``out`` (no temporary), shape (P,)."""
    # mode="clip": the indices are valid; the default "raise" buffers ``out``
    return values.take(index, out=out, mode="clip")


def _pair_radius(support, h_a, h_b, rule):
    """``equations.pair_support`` for arrays the model has checked already, shape (P,)."""
    if rule == "mean":
        return support * 0.5 * (h_a + h_b)
    if rule == "kernel-mean":
        return support * np.maximum(h_a, h_b)
    return support * h_b


def _ranges(lo, hi):
    """(owner k, integer) for every integer of the ranges [lo_k, hi_k), owners ascending."""
    counts = hi - lo
    owner = np.repeat(np.arange(len(lo)), counts)
    first = np.cumsum(counts) - counts
    return owner, np.arange(int(counts.sum())) - np.repeat(first - lo, counts)


def _within(centres, reach, points, pad):
    """Pairs (c, p) with |centres_c − points_p| < reach_c, sorted by c, and their distances.

    One sort of ``points`` and two binary searches: the points within reach of a centre are
    one run of the sorted points (``pad`` widens the runs by the rounding of x ± reach; the
    distance test is exact).
    """
    order = np.argsort(points, kind="stable")
    ranked = points[order]
    lo = np.searchsorted(ranked, centres - reach - pad, side="left")
    hi = np.searchsorted(ranked, centres + reach + pad, side="right")
    c, at = _ranges(lo, hi)
    p = order[at]
    r = np.abs(centres[c] - points[p])
    keep = r < reach[c]
    return c[keep], p[keep], r[keep]


def _line_pairs(x, x_all, gather, scatter, symmetric):
    """Candidate pairs on a line: |x_a − x_b| < gather_a or < scatter_b, self pairs left out.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Real particles.
    x_all : ndarray, shape (n_all,)
        All particles (real then ghost); the first n are ``x``.
    gather : ndarray, shape (n,)
    scatter : ndarray, shape (n_all,)
        Equal to ``gather`` on the real particles.
    symmetric : bool
        True: each pair of real particles once, as (a, b) with a < b, and every pair of a
        real particle a and a ghost b (the pairs within max(gather_a, scatter_b)).  False:
        every ordered pair (a, b) with |x_a − x_b| < scatter_b (the paper's hⱼ rule).

    Returns
    -------
    a, b : ndarray of int, shape (P,)
    """
    n = len(x)
    pad = 1e-12 * (np.abs(x_all).max() + scatter.max())
    if not symmetric:
        b, a, _ = _within(x_all, scatter, x, pad)
        keep = a != b
        return a[keep], b[keep]
    # a real pair within gather of either end is found from that end; found from both
    # ends (r < gatherₐ and r < gather_b) it is kept once, as (min, max)
    i, j, r = _within(x, gather, x_all, pad)
    real = j < n
    up = real & (i < j)
    down = real & (i > j)
    down[down] = ~(r[down] < gather[j[down]])
    ghost = ~real
    # a ghost whose reach exceeds the real particle's: found from the ghost's side
    g, k, r_g = _within(x_all[n:], scatter[n:], x, pad)
    extra = ~(r_g < gather[k])
    a = np.concatenate([i[up], j[down], i[ghost], k[extra]])
    b = np.concatenate([j[up], i[down], j[ghost], g[extra] + n])
    return a, b


class _Neighbours:
    """The candidate pairs of one evaluation, without self pairs, with their geometry.

    With a symmetric pair rule ("mean", "kernel-mean") every pair of real particles is
    held once, as (a, b) with a < b, and a pair of a real particle a and a ghost b once;
    with the paper's hⱼ ("printed"), Wᵢⱼ ≠ Wⱼᵢ and every ordered pair is held.

    Attributes
    ----------
    a : ndarray of int, shape (P,)
        Real particle a, ascending.
    b : ndarray of int, shape (P,)
        Particle b among the real then ghost particles.
    bb : ndarray of int, shape (P,)
        The real particle b stands for (itself, or a ghost's source).
    symmetric : bool
        Whether the terms are added to b too.
    real : ndarray of bool, shape (P,)
        b is a real particle (its term is added to it when ``symmetric``).
    second : ndarray of int, shape (P,)
        b where its term is added to it, n (a discarded bin) for a ghost.
    xab : list of dim ndarrays, shape (P,)
        x_a − x_b, one contiguous array per axis.
    r : ndarray, shape (P,)
    part : slice
        Where these pairs sit in the whole list (a block's share of it).
    pair_work, block_work : _Scratch
        Work arrays of the pair count's length (reset by ``place``: what is lent from it
        lives until the next placement) and of a block's length (reset by ``scratch``).
    """

    def __init__(self, a, b, bb, symmetric, src, flip, n, pair_work, block_work):
        self.a, self.b, self.bb, self.symmetric = a, b, bb, symmetric
        self.real = b < n
        self.second = np.where(self.real, b, n)
        self.src, self.flip, self.n = src, flip, n
        self.xab, self.r, self.x_all = None, None, None
        self.part = slice(None)
        self.pair_work, self.block_work = pair_work, block_work

    def blocks(self, size):
        """The pairs as consecutive blocks of at most ``size`` (views, no copies)."""
        if len(self.a) <= size:
            return [self]
        out = []
        for start in range(0, len(self.a), size):
            part = slice(start, start + size)
            blk = object.__new__(_Neighbours)
            blk.a, blk.b, blk.bb = self.a[part], self.b[part], self.bb[part]
            blk.real, blk.second = self.real[part], self.second[part]
            blk.xab, blk.r = [x[part] for x in self.xab], self.r[part]
            blk.symmetric, blk.src, blk.flip, blk.n = self.symmetric, self.src, self.flip, self.n
            blk.x_all, blk.part = self.x_all, part
            blk.pair_work, blk.block_work = self.pair_work, self.block_work
            out.append(blk)
        return out

    def scratch(self):
        """The block work arrays, all free, for a pass over these pairs (``_Scratch``)."""
        return self.block_work.reset(len(self.a))

    def sum(self, term, factor_b, factor_a=None):
        """Σ over the pairs of each real particle, shape (n,).

        Particle a gets ``term · factor_b`` (factor_b: what b contributes, e.g. m_b) and,
        when the list is symmetric, particle b gets ``term · factor_a``.  The products are
        formed in the block work arrays (inside a pass begun by ``scratch``).
        """
        work = self.block_work
        mark = work.mark()
        to_a = np.multiply(term, factor_b, out=work.real())
        to_b = np.multiply(term, factor_a, out=work.real()) if self.symmetric else None
        out = self.add(to_a, to_b)
        work.release(mark)
        return out

    def add(self, to_a, to_b=None):
        """Σ over the pairs of each real particle of ``to_a`` (added to a) and, when the list
        is symmetric, of ``to_b`` (added to b), shape (n,)."""
        n = self.n
        out = np.bincount(self.a, weights=to_a, minlength=n)
        if self.symmetric:
            out += np.bincount(self.second, weights=to_b, minlength=n + 1)[:n]
        return out

    def all_velocities(self, v):
        """Velocities of the real then ghost particles, one array per axis, shape (n_all,)."""
        return [
            np.concatenate([v[:, k], v[self.src, k] * self.flip[:, k]]) for k in range(v.shape[1])
        ]

    def place(self, x, x_all):
        """Set the geometry for positions ``x`` (n, dim) and ``x_all`` (n_all, dim).

        Resets ``pair_work``: x_a − x_b and r_ab are lent from it.
        """
        dim = x.shape[1]
        self.x_all = x_all
        work = self.pair_work.reset(len(self.a))
        self.xab = []
        self.xab = [_gather(x[:, k], self.a, work.real()) for k in range(dim)]
        self.r = work.real()
        mark = work.mark()
        other = work.real()
        for k in range(dim):
            self.xab[k] -= _gather(x_all[:, k], self.b, other)
        if dim == 1:
            np.abs(self.xab[0], out=self.r)
        else:
            r2 = np.multiply(self.xab[0], self.xab[0], out=self.r)
            for k in range(1, dim):
                r2 += np.multiply(self.xab[k], self.xab[k], out=other)
            np.sqrt(r2, out=r2)
        work.release(mark)


class NeighborCache:
    """Neighbour pairs with a skin (a Verlet list), rebuilt only when they may be stale.

    At a rebuild the candidate pairs are those with rᵢⱼ < Rᵢⱼ + skin, Rᵢⱼ the pair's
    interaction radius (``equations.pair_support``: κ h̄ᵢⱼ for the default pair rule,
    κ the kernel support), found by a sort and binary searches on a line
    (``_line_pairs``), in 2D and 3D by the k-d tree's ``query_pairs`` (each unordered pair
    once; when h varies by more than a factor 2, ``meshfree_lab.neighbors.find_pairs``); ghosts
    are generated for a layer κ max h + skin wide and afterwards only re-placed from
    their sources.  The list stays exact (contains every pair with rᵢⱼ < Rᵢⱼ) while
    2 maxᵢ|xᵢ − xᵢ⁽ᵇᵘⁱˡᵈ⁾| + κ maxᵢ(hᵢ − hᵢ⁽ᵇᵘⁱˡᵈ⁾) < skin.  Between rebuilds the
    candidates are used as they are: a candidate beyond Rᵢⱼ has Wᵢⱼ = ∇ᵢWᵢⱼ = 0 (the
    kernel's compact support), so it adds exact zeros to every sum and the result is
    that of a fresh search to round-off (the terms of a sum may come in another order).
    A rebuild wraps periodic positions back into the box (``state.x`` in place); between
    rebuilds particles may sit slightly outside it, which the fixed image shifts account
    for.  The cache owns the work arrays of the evaluations that use it (``_Scratch``),
    so a run that keeps one cache allocates its pair-sized arrays once.

    Parameters
    ----------
    skin : float or None
        Absolute skin; ``None`` (default) uses 0.4 κ minᵢ hᵢ of the build in 1D and
        0.15 κ minᵢ hᵢ in 2D and 3D (the fastest runs of the Sod tube at N = 2880 and
        of the Taylor–Green vortex at nx = 50 in ``benchmarks/``: a wider skin adds
        candidates, whose arithmetic costs more than the builds it saves, a 1D build
        being a sort, a 2D one a k-d tree search).  0 rebuilds at every call.
    """

    def __init__(self, skin=None):
        if skin is not None and not real_scalar(skin, "skin") >= 0:
            raise ValueError(f"skin must be >= 0 (a distance), got {skin}")
        self.skin = skin
        self.rebuilds = 0
        self._x0 = None
        # the work arrays of the evaluations, kept across rebuilds of the list
        self._pair_work, self._block_work = _Scratch(), _Scratch()

    def _valid(self, x, h):
        if self._x0 is None or self._skin == 0.0 or x.shape != self._x0.shape:
            return False
        d = np.sqrt(np.max(np.einsum("ik,ik->i", x - self._x0, x - self._x0)))
        dh = max(float(np.max(h - self._h0)), 0.0)
        return 2.0 * d + self._support * dh < self._skin

    def _rebuild(self, model, state, h):
        support = model.kernel.support
        state.x = x = model.boundary.wrap(state.x)
        n = len(x)
        self._support = support
        if self.skin is None:
            self._skin = (0.4 if x.shape[1] == 1 else 0.15) * support * float(h.min())
        else:
            self._skin = float(self.skin)
        width = support * float(h.max()) + self._skin
        src, flip, self._place = model.boundary.ghost_map(x, width)
        x_all = np.concatenate([x, self._place(x)])
        src_all = np.concatenate([np.arange(n), src])
        h_all = h[src_all]
        symmetric = model.pair_h != "printed"
        if x.shape[1] == 1:
            # every pair rule's radius is at most κ max(hₐ, h_b)
            reach = support * h_all + self._skin
            a, b = _line_pairs(x[:, 0], x_all[:, 0], reach[:n], reach, symmetric)
            r = np.abs(x[a, 0] - x_all[b, 0])
        elif symmetric and float(h.max()) <= 2.0 * float(h.min()):
            # each unordered pair once from the k-d tree (about 4 times faster than the
            # ordered search); pairs of two ghosts are dropped
            ab = cKDTree(x_all).query_pairs(width, output_type="ndarray")
            a, b = ab[:, 0], ab[:, 1]
            keep = a < n
            a, b = a[keep], b[keep]
            d = x[a] - x_all[b]
            r = np.sqrt(np.einsum("pk,pk->p", d, d))
        else:
            cand = find_pairs(x, x_all, width)
            i, j = cand.i, cand.j
            # no self pairs; a real pair once (a < b) when the pair kernel is symmetric
            keep = (j >= n) | (i < j) if symmetric else i != j
            a, b, r = i[keep], j[keep], cand.r[keep]
        keep = r < _pair_radius(support, h_all[a], h_all[b], model.pair_h) + self._skin
        a, b = a[keep], b[keep]
        self._nb = _Neighbours(
            a, b, src_all[b], symmetric, src, flip, n, self._pair_work, self._block_work
        )
        self._x0, self._h0 = x.copy(), h.copy()
        self.rebuilds += 1

    def neighbours(self, model, state, h):
        """The candidate pairs (``_Neighbours``) placed at the current positions."""
        if not self._valid(state.x, h):
            self._rebuild(model, state, h)
        x = state.x
        self._nb.place(x, np.concatenate([x, self._place(x)]))
        return self._nb

    def pairs(self, model, state, h):
        """(pairs, ghost source, ghost flip, all positions) for the current state.

        ``pairs`` holds exactly the pairs within the rule's interaction radius.
        """
        nb = self.neighbours(model, state, h)
        n, x, x_all = nb.n, state.x, nb.x_all
        mirror = nb.real if nb.symmetric else np.zeros(len(nb.a), dtype=bool)
        own = np.arange(n)
        i = np.concatenate([nb.a, nb.b[mirror], own])
        j = np.concatenate([nb.b, nb.a[mirror], own])
        order = np.lexsort((j, i))
        i, j = i[order], j[order]
        dx = x_all[j] - x[i]
        r = np.sqrt(np.einsum("pk,pk->p", dx, dx))
        h_all = h[np.concatenate([own, nb.src])]
        keep = r < _pair_radius(model.kernel.support, h_all[i], h_all[j], model.pair_h)
        pairs = Pairs(i[keep], j[keep], dx[keep], r[keep], n, len(x_all))
        return pairs, nb.src, nb.flip, x_all


#: the former spelling, kept for old code
NeighbourCache = deprecated_alias(NeighborCache, "NeighbourCache")
