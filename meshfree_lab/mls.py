"""Moving least squares (MLS / MLSRK) shape functions and their derivatives (sections 3.1 and 4).

Notation and conventions (kept everywhere in the workbook)
-----------------------------------------------------------
* Points are ``(N, dim)``.  ``x`` is an evaluation point, ``x_I`` a node.
* ``rho`` is the support radius of the window, a scalar or **one value per node**:
  the window of node I is Φ_{ρ_I}(x_I − x) = window(|x_I − x|, ρ_I), i.e.
  ρ_I⁻ⁿ Φ(|x_I − x|/ρ_I) up to the kernel's normalisation constant (which cancels
  in every MLS formula), with support ``window.support * rho_I``.  Scatter
  convention: node I "sees" x when |x_I − x| < window.support · ρ_I.
* The polynomial basis is shifted to the evaluation point and scaled by one
  **reference scale per evaluation point**, s(x):

      P_m(ξ_I),   ξ_I = (x_I − x) / s(x),   s(x) = mean of ρ_J over the neighbours of x

  (s = ρ for a scalar ρ).  A single scale per evaluation point is what keeps the
  basis a basis of polynomials in x_I; a per-node scale (x_I − x)/ρ_I would mix
  differently scaled monomials and destroy reproduction.  Because P(ξ/s) = D_s P(ξ)
  with the diagonal D_s = diag(s^−|β|), every shape function below is independent
  of the choice of s: s only makes M(x) dimensionless and well conditioned.
* Monomials are unnormalised, P_β(ξ) = ξ^β, in the graded order of
  ``basis_exponents`` (2D, m = 2: 1, ξ, η, ξ², ξη, η²).

The moment matrix (section 3.1 and 4; weights w_I = 1 unless ``node_weights`` is given)

    M(x) = Σ_I P_m(ξ_I) P_mᵀ(ξ_I) Φ_{ρ_I}(x_I − x) w_I                   (k × k, k = (n+m)!/(n! m!))

The MLS shape function (α = 0, section 3.1) and Kim & Kim's fast derivatives (section 4)

    Ψ_I^[α](x) = (α! / s^|α|) e_αᵀ M⁻¹(x) P_m(ξ_I) Φ_{ρ_I}(x_I − x) w_I.

With the shift (x_I − x) — as printed in section 4 — the coefficient of the monomial
ξ^α of the local Taylor fit is s^|α| ∂^α u(x)/α!, so Ψ^[α] reproduces ∂^α u exactly for
every polynomial u of degree ≤ m, with the *positive* sign for odd |α|.  With the
shift (x − x_I) of section 3.1 the odd derivatives would carry a factor (−1)^|α|.

``method="exact"`` differentiates the MLS function Ψ_I^[0] itself:
Ψ_I(x) = pᵀ((x − x̄)/s) A⁻¹(x) p((x_I − x̄)/s) Φ_I(x) at a frozen centre x̄, with
∂A⁻¹ = −A⁻¹(∂A)A⁻¹, and x̄ = x set after differentiation (Ψ does not depend on x̄).
It needs a window differentiable at the evaluation point: the Kim–Kim window
(1 − |X|)^j has slope −j at the origin, so its exact derivatives do not exist where
x coincides with a node; ``shape_functions`` then raises ``ValueError`` (the fast
method is meant for that case).  Away from the nodes the exact derivatives of that window
exist, but its Hessian contains f'(r)/r, which grows like j/r near every node: use a C¹+
window (``WendlandC2``, ``QuarticSpline``, ``CubicSpline``) with ``method="exact"``.
Exact derivatives are provided up to second order.

The stable solve
----------------
Forming M = PᵀWP and inverting it squares the condition number of the weighted
least-squares problem min ‖√W (P a − u)‖ behind every Ψ: pycompadre's two-neighbour
test (window weights 0.11 and 1e-8, ``tests/test_peer_pycompadre.py``) has
κ₂(√W P D) = 2.0e3 but cond₂(M) = 7.7e6, and the normal equations reproduced its linear
data with value and slope errors of 1.8e-10 and 3.2e-9 (RMS over its 10 targets).
``shape_functions`` therefore never applies M⁻¹.  Per evaluation
point it factorises A = √W P as A = Q R by two Cholesky–QR passes (CholeskyQR2, Fukaya,
Nakatsukasa, Yanagisawa & Yamamoto 2014): pass 1 takes M = R₁ᵀR₁ from the cheap
moments and changes the basis to b_I = R₁⁻ᵀ P_m(ξ_I); pass 2 sums the Gram matrix
G = Σ_I b_I b_Iᵀ Φ_I w_I of that basis *from b itself* and factorises it, G = R₂ᵀR₂.
G equals I up to ε κ₂(M), while its own rounding error is ε, so every later step
works with a matrix of condition ≈ 1: Ψ_I^[α] = (α!/s^|α|) (G⁻¹ R₁⁻ᵀ e_α)ᵀ b_I Φ_I w_I
(the same function as above, R = R₂R₁).  Polynomial reproduction then holds to
ε κ₂(√W P), not ε κ₂(√W P)².  The exact derivatives are taken in the basis b too, with
∂G = Σ b bᵀ ∂Φ summed from b (see ``_exact``); the constant is b's first component up to
the exact factor R₁⁻¹[0, 0], so derivative rows sum to zero to round-off.  Everything
is vectorised over the evaluation points (``meshfree_lab.small_linalg``).

Checks and cost
---------------
Every evaluation point needs at least k neighbours, and its neighbours must be
P_m-unisolvent (no non-zero polynomial of degree ≤ m vanishes at all of them): M is
always symmetric positive semi-definite, and definite exactly then (the paper's
"positive definite, hence invertible" is an erratum; see ``book/05``).  Points that
fail raise ``ValueError`` naming the point.  So do points whose least-squares problem
is ill-conditioned: the measure is κ₂(√W P D), D scaling the columns to unit norm
(``lsq_condition``), whose square is cond₂ of the scaled moment matrix D M D; points
with κ₂(√W P D)² above ``COND_MAX`` = 1e12 are refused with the point and the number
(checked through the bound κ_F = ‖AD‖_F‖(AD)⁺‖_F from R, and κ₂ from the singular
values of R D where the bound exceeds the threshold).  The work is batched: one
neighbour search, the C(n+2m, n) distinct moments Σ_I ξ_I^γ Φ_I by segment sums over
the pairs (sorted by evaluation point), M_ab = μ_{β_a+β_b}, the change of basis and the
k(k+1)/2 entries of G by segment sums, two batched Cholesky factorisations, and per
pair one dot product per α.  The fast derivatives of ``shape_functions`` do the same
arithmetic block by block (``_fast_blocked``): the points are grouped by neighbour count,
so that a block's neighbour lists form dense (b, K, k) arrays and every sum over neighbours
is a batched matrix product; a point above ``cond_max`` sends the call to the per-pair path,
which names it.  ``benchmarks/bench_mls.py`` times it against the normal-equations solve.
For large inputs, with Numba installed, the whole fast build runs as compiled passes
(``compiled._build``: the same pairs, the same CholeskyQR2, operators equal to round-off);
a point it cannot accept goes back to the NumPy path, which refuses it by name.
Supports for scattered nodes: ``knn_support`` (every point seen by its k nearest nodes,
all of them when several are tied at the k-th distance).  Operators of linear combinations
of derivatives, such as the Laplacian Σ_d D[2e_d]: ``combine`` (on the shared pattern of
one call's operators, without a sparse sum).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from meshfree_lab import compiled
from meshfree_lab._checks import positive_int, real_scalar
from meshfree_lab.kernels import Kernel, KimKimWindow, WendlandC2
from meshfree_lab.neighbors import Pairs, as_points, find_pairs, per_node_radius
from meshfree_lab.nodes import _bounding_box, spatial_order
from meshfree_lab.small_linalg import _cholesky_upper, _inv_upper
from meshfree_lab.validation import integer, real_array

__all__ = [
    "DEFAULT_DERIVATIVES",
    "COND_MAX",
    "basis_exponents",
    "basis_size",
    "polynomial_basis",
    "multi_indices",
    "shape_functions",
    "rk_shape_functions",
    "moment_matrices",
    "moment_condition",
    "lsq_condition",
    "knn_support",
    "apply",
    "combine",
]

#: value, gradient and Hessian in 2D: the default ``derivatives`` of ``shape_functions``
DEFAULT_DERIVATIVES = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))

#: moment matrices with a (2-norm) condition number above this are refused
COND_MAX = 1e12


# ---------------------------------------------------------------------------------------------
# polynomial basis
# ---------------------------------------------------------------------------------------------
def _check_dim(dim):
    return integer(dim, "dim", allowed=(1, 2, 3), must="1, 2 or 3")


def _check_order(order):
    order = integer(order, "order", lo=0, must="a non-negative integer polynomial degree m")
    if order > 6:
        raise ValueError(f"order={order} is not supported (use m <= 6; the paper uses m = 2)")
    return int(order)


def basis_size(dim, order):
    """k = (n + m)! / (n! m!), the number of monomials of degree ≤ m in n variables."""
    dim, order = _check_dim(dim), _check_order(order)
    return math.comb(dim + order, dim)


def basis_exponents(dim, order):
    """Exponents β of the monomials ξ^β of degree ≤ m, in graded order.

    Degree by degree; within a degree in decreasing lexicographic order, so that
    2D, m = 2 gives (0,0), (1,0), (0,1), (2,0), (1,1), (0,2) — the order of the
    paper's vector P_m = (1, x, y, x², xy, y²).

    Returns
    -------
    ndarray of int, shape (k, dim)
    """
    return _exponents(_check_dim(dim), _check_order(order))


def _exponents(dim, order):
    """``basis_exponents`` without the public order cap (the moments need degree 2m)."""
    out = []
    for deg in range(order + 1):
        layer = [c for c in itertools.product(range(deg, -1, -1), repeat=dim) if sum(c) == deg]
        out.extend(sorted(layer, reverse=True))
    return np.array(out, dtype=np.int64).reshape(-1, dim)


def multi_indices(dim, max_order):
    """All multi-indices α with |α| ≤ max_order as tuples (graded order)."""
    max_order = integer(max_order, "max_order", lo=0, must="a non-negative integer")
    if max_order > 6:
        raise ValueError(f"max_order={max_order} is not supported (use max_order <= 6)")
    return [tuple(int(v) for v in row) for row in basis_exponents(dim, max_order)]


def polynomial_basis(xi, order):
    """Monomials P_m(ξ) = (ξ^β) for β in ``basis_exponents``.

    Parameters
    ----------
    xi : array_like, shape (P, dim)
        Scaled shifted coordinates, e.g. (x_I − x)/s.
    order : int
        Degree m.

    Returns
    -------
    ndarray, shape (P, k)
    """
    xi = real_array(xi, "xi")
    if xi.ndim != 2:
        raise ValueError(f"xi must have shape (P, dim), got {xi.shape}")
    exps = basis_exponents(xi.shape[1], order)
    order = int(exps.sum(axis=1).max())
    # powers[d][e] = xi[:, d] ** e, built by repeated products
    powers = []
    for d in range(xi.shape[1]):
        col = [np.ones(len(xi))]
        for _ in range(order):
            col.append(col[-1] * xi[:, d])
        powers.append(col)
    out = np.empty((len(xi), len(exps)))
    for c, beta in enumerate(exps):
        v = powers[0][beta[0]]
        for d in range(1, xi.shape[1]):
            v = v * powers[d][beta[d]]
        out[:, c] = v
    return out


# ---------------------------------------------------------------------------------------------
# shared preparation: pairs, scales, basis, window values, moment matrices
# ---------------------------------------------------------------------------------------------
@dataclass
class _Context:
    pairs: Pairs
    counts: np.ndarray  # (n_eval,) neighbours per evaluation point
    starts: np.ndarray | None  # segment starts of the sorted pairs (None if an empty segment)
    dim: int
    order: int
    exps: np.ndarray  # (k, dim) basis exponents, degree <= m
    exps2: np.ndarray  # (K2, dim) moment exponents, degree <= 2m
    sum_index: np.ndarray  # (k, k): row of exps2 holding β_a + β_b
    scale: np.ndarray  # (n_eval,) reference scale s(x)
    rho_pair: np.ndarray  # (P,) rho of the node of each pair
    powers: list | None  # powers[d][e] = ξ_d ** e, arrays (P,) (None until _fill_basis)
    basis: np.ndarray | None  # (k, P): ξ_I^β, contiguous per monomial (None until _fill_basis)
    phi: np.ndarray  # (P,) window values Φ_{ρ_I}(x_I − x)
    window: Kernel
    x_eval: np.ndarray
    nodes: np.ndarray
    pair_weight: np.ndarray | None = None  # (P,) w_I of eq. (16) per pair, None for 1
    _csr_index: tuple | None = None  # (indices, indptr) shared by the operators of ``matrix``

    def monomial(self, beta):
        """ξ^β for every pair, shape (P,) (may be a view of a cached power: do not modify)."""
        v = None
        for d in range(self.dim):
            if beta[d]:
                p = self.powers[d][beta[d]]
                v = p if v is None else v * p
        return self.powers[0][0] if v is None else v

    def segsum(self, values):
        """Σ over the pairs of each evaluation point: (P,) -> (n_eval,)."""
        if self.starts is not None:
            return np.add.reduceat(values, self.starts)
        return np.bincount(self.pairs.i, weights=values, minlength=self.pairs.n_eval)

    def moments(self, weight):
        """Σ_I P_m(ξ_I) P_mᵀ(ξ_I) weight_I per evaluation point, shape (n_eval, k, k).

        Uses M_ab = μ_{β_a+β_b}: only the (n+2m choose n) distinct moments are summed.
        """
        return np.ascontiguousarray(np.moveaxis(self.moments_last(weight), 2, 0))

    def moments_last(self, weight):
        """``moments`` as a batch-last stack, shape (k, k, n_eval)."""
        mu = np.empty((len(self.exps2), self.pairs.n_eval))
        for g, gamma in enumerate(self.exps2):
            mu[g] = self.segsum(weight * self.monomial(gamma))
        return mu[self.sum_index]

    def matrix(self, values):
        """CSR operator (n_eval, n_nodes) with values[p] at (i_p, j_p) (pairs sorted by i, j).

        The index arrays are built once and shared by every operator of the context, in the
        narrowest dtype scipy accepts (int32 below 2³¹ entries), so that no operator copies them.
        """
        if self._csr_index is None:
            wide = max(len(self.pairs), self.pairs.n_nodes) >= 2**31 - 1
            dtype = np.int64 if wide else np.int32
            indptr = np.zeros(self.pairs.n_eval + 1, dtype=dtype)
            np.cumsum(self.counts, out=indptr[1:])
            self._csr_index = (self.pairs.j.astype(dtype, copy=False), indptr)
        indices, indptr = self._csr_index
        shape = (self.pairs.n_eval, self.pairs.n_nodes)
        out = sp.csr_matrix((values, indices, indptr), shape=shape)
        out.has_sorted_indices = True
        return out

    def pair_dot(self, coef, vec):
        """Per pair p: coef[i_p] · vec[:, p] for coef (n_eval, k) and vec (k, P)."""
        coef_t = np.ascontiguousarray(np.asarray(coef).T)
        out = np.repeat(coef_t[0], self.counts)
        out *= vec[0]
        tmp = np.empty_like(out)
        for c in range(1, len(coef_t)):
            np.multiply(np.repeat(coef_t[c], self.counts), vec[c], out=tmp)
            out += tmp
        return out


def _check_window(window, dim):
    if window is None:
        return KimKimWindow(dim, j=4)
    if not isinstance(window, Kernel):
        raise TypeError(
            f"window must be a meshfree_lab.kernels.Kernel (e.g. KimKimWindow({dim}, j=4)), "
            f"got {type(window).__name__}"
        )
    if window.dim != dim:
        raise ValueError(
            f"window is a {window.dim}D kernel but the points are {dim}D; "
            f"construct it with dim={dim}"
        )
    return window


def _check_rho(rho, n_nodes):
    return per_node_radius(rho, n_nodes, "rho", "one support radius per node")


def _inputs(x_eval, nodes, rho, order, window, node_weights=None):
    """The checked inputs of every MLS function: (x_eval (n_eval, dim), nodes (n_nodes, dim),
    dim, order, window, rho (n_nodes,), node weights (n_nodes,) or None)."""
    nodes = as_points(nodes, "nodes")
    dim = _check_dim(nodes.shape[1])
    x_eval = real_array(x_eval, "x_eval", finite=False)
    if x_eval.ndim == 1 and dim == 1:
        x_eval = x_eval[:, None]
    if x_eval.ndim != 2 or x_eval.shape[1] != dim:
        raise ValueError(
            f"x_eval must have shape (n_eval, {dim}) to match nodes of shape {nodes.shape}, "
            f"got {x_eval.shape}"
        )
    x_eval = as_points(x_eval, "x_eval", dim=dim)
    order = _check_order(order)
    window = _check_window(window, dim)
    rho = _check_rho(rho, len(nodes))
    weights = None
    if node_weights is not None:
        weights = np.asarray(node_weights, dtype=float)
        if (
            weights.shape != (len(nodes),)
            or not np.all(np.isfinite(weights))
            or np.any(weights <= 0)
        ):
            raise ValueError(
                f"node_weights must be positive and finite with shape ({len(nodes)},) "
                f"(the w_I of eq. 16, e.g. nodal volumes), got shape {weights.shape}"
            )
    return x_eval, nodes, dim, order, window, rho, weights


def _prepare(
    x_eval,
    nodes,
    rho,
    order,
    window,
    *,
    check_counts=True,
    node_weights=None,
    fill_basis=True,
    checked=None,
):
    """The shared context of the MLS functions; ``checked`` is ``_inputs``'s result when the
    caller has already checked the arguments (the others are then not read)."""
    if checked is None:
        checked = _inputs(x_eval, nodes, rho, order, window, node_weights)
    x_eval, nodes, dim, order, window, rho, weights = checked
    pairs = find_pairs(x_eval, nodes, window.support * rho)
    exps = basis_exponents(dim, order)
    k = len(exps)
    counts = pairs.counts()
    if check_counts and np.any(counts < k):
        bad = int(np.flatnonzero(counts < k)[0])
        raise ValueError(
            f"evaluation point {bad} at {x_eval[bad].tolist()} has {int(counts[bad])} neighbour(s) "
            f"inside the window support but the degree-{order} basis in {dim}D needs at least {k} "
            f"({int(np.sum(counts < k))} point(s) affected); increase rho or lower order"
        )
    starts = None
    if len(pairs) and np.all(counts > 0):
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    rho_pair = rho[pairs.j]
    if rho.size == 0 or np.all(rho == rho[0]):
        scale = np.full(len(x_eval), float(rho[0]) if rho.size else 1.0)
    else:
        sum_rho = np.bincount(pairs.i, weights=rho_pair, minlength=len(x_eval))
        scale = np.where(counts > 0, sum_rho / np.maximum(counts, 1), 1.0)
    exps2 = _exponents(dim, 2 * order)
    lookup = {tuple(e): g for g, e in enumerate(exps2.tolist())}
    sum_index = np.array([[lookup[tuple(a + b)] for b in exps] for a in exps], dtype=np.int64)
    phi = window(pairs.r, rho_pair)
    pair_weight = None
    if weights is not None:
        pair_weight = weights[pairs.j]
        phi = phi * pair_weight
    ctx = _Context(
        pairs,
        counts,
        starts,
        dim,
        order,
        exps,
        exps2,
        sum_index,
        scale,
        rho_pair,
        None,
        None,
        phi,
        window,
        x_eval,
        nodes,
        pair_weight,
    )
    if fill_basis:
        _fill_basis(ctx)
    return ctx


def _fill_basis(ctx):
    """The per-pair powers ξ_d^e (e ≤ 2m) and monomials P_m(ξ_I) of ``ctx``, in place."""
    pairs, counts = ctx.pairs, ctx.counts
    xi = pairs.dx / np.repeat(ctx.scale, counts)[:, None]
    ctx.powers = []
    for d in range(ctx.dim):
        col = [np.ones(len(xi))]
        x_d = np.ascontiguousarray(xi[:, d])
        for _ in range(2 * ctx.order):
            col.append(col[-1] * x_d if len(col) > 1 else x_d)
        ctx.powers.append(col)
    ctx.basis = np.empty((len(ctx.exps), len(pairs)))
    for c, beta in enumerate(ctx.exps):
        ctx.basis[c] = ctx.monomial(beta)
    return ctx


def _condition(m):
    """2-norm condition numbers of a batch of symmetric matrices (inf if not positive definite)."""
    if len(m) == 0:
        return np.zeros(0)
    lam = np.linalg.eigvalsh(m)
    lo, hi = lam[:, 0], lam[:, -1]
    with np.errstate(divide="ignore", invalid="ignore"):
        cond = np.where(lo > 0, hi / np.where(lo > 0, lo, 1.0), np.inf)
    return cond


def _raise_bad_moments(ctx, m, bad, cond_f, cond_max):
    idx = np.flatnonzero(bad)
    cond2 = _condition(m[idx])
    first = int(idx[0])
    worst = int(idx[np.argmax(cond2)])
    raise ValueError(
        f"moment matrix M(x) is singular or ill-conditioned at {idx.size} evaluation point(s); "
        f"first: point {first} at {ctx.x_eval[first].tolist()} with cond2(M) = {cond2[0]:.3e} "
        f"(threshold cond_max = {cond_max:.1e}; worst: point {worst}, cond2 = {cond2.max():.3e}). "
        f"Its {int(ctx.counts[first])} neighbours are not P_{ctx.order}-unisolvent "
        f"(e.g. collinear, or on a conic for m = 2): increase rho, perturb the nodes or lower order"
    )


@dataclass
class _Factor:
    """The MLS least-squares problem of every evaluation point, factorised stably.

    With A = √W P D the weighted basis matrix of a point (rows I, columns the monomials,
    D any column scaling), two Cholesky–QR passes give R with A = Q R, QᵀQ = I to
    round-off (see ``_factorise``).  What the operators need is kept in the form that
    never multiplies two factors of the conditioning: the basis b_I = T₁ᵀ P_m(ξ_I) of the
    first pass (T₁ = R₁⁻¹, so b is close to orthonormal: its Gram matrix G ≈ I), G⁻¹, and
    the images G⁻¹ T₁ᵀ e_β of the monomials.
    """

    basis: np.ndarray  # (k, P): b_I = T₁ᵀ P_m(ξ_I) per pair, contiguous per component
    t2: np.ndarray  # (n, k, k): T₂ = R₂⁻¹, G = Σ_I b_I b_Iᵀ Φ_I w_I = R₂ᵀR₂
    image: np.ndarray  # (n, k, k): column β is G⁻¹ T₁ᵀ e_β, so e_βᵀ M⁻¹ P_m(ξ_I) = image_βᵀ b_I
    cond: np.ndarray  # (n,): κ_F(√W P D) ≥ κ₂(√W P D), D scaling the columns to unit norm

    @property
    def gram_inv(self):
        """G⁻¹ = T₂T₂ᵀ, shape (n, k, k) (only the exact derivatives need it)."""
        return self.t2 @ np.swapaxes(self.t2, 1, 2)


def _transform_basis(ctx, t1):
    """b_c = Σ_{a ≤ c} T₁[a, c] P_a(ξ_I) per pair, T₁ batch-last upper triangular; shape (k, P)."""
    k = len(ctx.exps)
    out = np.empty((k, len(ctx.pairs)))
    tmp = np.empty(len(ctx.pairs))
    for c in range(k):
        acc = out[c]
        acc[:] = np.repeat(t1[0, c], ctx.counts)  # P_0 = 1
        for a in range(1, c + 1):
            np.multiply(np.repeat(t1[a, c], ctx.counts), ctx.basis[a], out=tmp)
            acc += tmp
    return out


def _gram(ctx, basis, weight):
    """Σ_I b_I b_Iᵀ weight_I per evaluation point, batch-last, shape (k, k, n_eval)."""
    k = len(basis)
    g = np.empty((k, k, ctx.pairs.n_eval))
    bw = np.empty(basis.shape[1])
    prod = np.empty(basis.shape[1])
    for c in range(k):
        np.multiply(basis[c], weight, out=bw)
        for d in range(c, k):
            np.multiply(bw, basis[d], out=prod)
            g[c, d] = ctx.segsum(prod)
            g[d, c] = g[c, d]
    return g


def _first(stack):
    """Batch-last (k, k, n) → batch-first (n, k, k), contiguous (for ``@`` on the stack)."""
    return np.ascontiguousarray(np.moveaxis(stack, 2, 0))


def _lsq_condition_exact(r, colnorm):
    """κ₂(R D) = κ₂(√W P D) from the triangular factor, D = diag(1/colnorm), shape (n,)."""
    if len(r) == 0:
        return np.zeros(0)
    with np.errstate(all="ignore"):
        sv = np.linalg.svd(r / colnorm[:, None, :], compute_uv=False)
        cond = sv[:, 0] / sv[:, -1]
    return np.where(np.isfinite(cond) & (sv[:, -1] > 0), cond, np.inf)


def _two_passes(ctx):
    """The two Cholesky–QR passes of ``_factorise``; factors batch-last, (k, k, n_eval).

    Returns the column norms of √W P (n_eval, k), R₁, T₁ = R₁⁻¹, the pass-1 flags, the
    basis b (k, P), R₂ and the pass-2 flags.
    """
    m = ctx.moments_last(ctx.phi)
    k = len(ctx.exps)
    colnorm = np.sqrt(np.maximum(m[np.arange(k), np.arange(k)].T, np.finfo(float).tiny))
    r1, ok1 = _cholesky_upper(m)
    t1 = _inv_upper(r1)
    with np.errstate(all="ignore"):
        basis = _transform_basis(ctx, t1)
        r2, ok2 = _cholesky_upper(_gram(ctx, basis, ctx.phi))
    return colnorm, r1, t1, ok1, basis, r2, ok2


def _factorise(ctx, cond_max=None):
    """Stable factorisation of every point's weighted least-squares problem (Cholesky–QR2).

    Pass 1: the moment matrix M = Σ P Pᵀ Φ (from the distinct moments, cheap) gives
    M = R₁ᵀR₁ and the basis b = T₁ᵀ P, T₁ = R₁⁻¹.  Its Gram matrix G = Σ b bᵀ Φ is
    computed from b itself, not from M, so it equals I up to ε·κ₂(M) while its own
    rounding error is only ε: pass 2 (G = R₂ᵀR₂) restores orthonormality to round-off,
    and R = R₂R₁ is the R of a QR factorisation of √W P (Fukaya et al. 2014, CholeskyQR2).
    Pass 1 needs κ₂(M) ≲ 1/ε; every point with κ₂(√W P D)² ≤ cond_max ≤ 1e15 qualifies.

    Points whose factorisation fails or whose κ₂(√W P D)² exceeds ``cond_max`` raise
    ``ValueError`` (when ``cond_max`` is given) naming the first and the worst point.
    """
    k = len(ctx.exps)
    colnorm, r1, t1, ok1, basis, r2, ok2 = _two_passes(ctx)
    with np.errstate(all="ignore"):
        t1f, t2f = _first(t1), _first(_inv_upper(r2))
        t = t1f @ t2f  # R⁻¹ (n, k, k)
        # κ_F(AD)² = ‖AD‖_F² ‖(AD)⁺‖_F² = k · Σ_j M_jj ‖row j of R⁻¹‖²
        cond = np.sqrt(k * np.sum(colnorm**2 * np.sum(t * t, axis=2), axis=1))
    ok = ok1 & ok2 & np.isfinite(cond)
    cond = np.where(ok, cond, np.inf)
    if cond_max is not None:
        flagged = np.flatnonzero(~(cond**2 <= cond_max))
        if flagged.size:
            r = _first(r2[:, :, flagged]) @ _first(r1[:, :, flagged])
            exact = _lsq_condition_exact(r, colnorm[flagged])
            exact[~ok[flagged]] = np.inf
            cond[flagged] = np.minimum(cond[flagged], exact)
            bad = ~(exact**2 <= cond_max)
            if np.any(bad):
                _raise_ill_conditioned(ctx, flagged[bad], exact[bad], cond_max)
    image = t2f @ np.swapaxes(t, 1, 2)  # G⁻¹ T₁ᵀ = T₂ T₂ᵀ T₁ᵀ = T₂ (T₁T₂)ᵀ
    return _Factor(basis, t2f, image, cond)


#: padded pairs per block of the blocked fast solve: a block's arrays stay in the cache
BLOCK_PAIRS = 1 << 14
#: neighbour counts are rounded up to a multiple of this (fewer, larger batches)
PAD_PAIRS = 8


def _monomials_dense(xi, exps):
    """P_m(ξ) for a block of padded neighbour lists: xi (b, K, dim) → (b, K, k)."""
    order = int(exps.sum(axis=1).max())
    powers = [[None, xi[:, :, d]] for d in range(xi.shape[2])]
    for col in powers:
        for _ in range(order - 1):
            col.append(col[-1] * col[1])
    out = np.empty(xi.shape[:2] + (len(exps),))
    for c, beta in enumerate(exps):
        v = None
        for d, e in enumerate(beta):
            if e:
                v = powers[d][e] if v is None else v * powers[d][e]
        out[:, :, c] = 1.0 if v is None else v
    return out


def _batch_last(stack):
    """Batch-first (b, k, k) → batch-last (k, k, b), contiguous (``small_linalg``'s layout)."""
    return np.ascontiguousarray(np.moveaxis(stack, 0, 2))


def _fast_blocked(ctx, alphas):
    """Kim–Kim Ψ^[α] by the same CholeskyQR2 as ``_factorise``, block by block of points.

    The points are grouped by neighbour count K rounded up to a multiple of ``PAD_PAIRS``
    (the missing slots are pairs of zero weight, which add exact zeros) and each group cut
    into blocks of at most ``BLOCK_PAIRS`` pairs, so that a block's pairs are one dense (b, K)
    array: every sum over neighbours is then a batched matrix product of P (b, K, k),
    b = P T₁ and Φ, and a block stays in the cache.  The arithmetic is that of
    ``_factorise``: M = Pᵀ Φ P = R₁ᵀR₁, b = P T₁, G = bᵀ Φ b = R₂ᵀR₂ (from b itself),
    Ψ^[α]_I = (α!/s^|α|) b_I · image_α Φ_I with image = G⁻¹ T₁ᵀ.

    Returns
    -------
    vals : list of ndarray, shape (P,) each
        Ψ^[α] per pair, in pair order, one array per α.
    cond : ndarray, shape (n_eval,)
        The bound κ_F(√W P D) of ``_factorise`` (``inf`` where a pivot failed).
    """
    k = len(ctx.exps)
    counts, n = ctx.counts, ctx.pairs.n_eval
    cols, fac, deg = _alpha_arrays(ctx.exps, alphas)
    # points grouped by their neighbour count rounded up to a multiple of PAD_PAIRS: the
    # missing slots are zero-weight pairs at ξ = 0, which add exact zeros to every sum
    padded = -(-counts // PAD_PAIRS) * PAD_PAIRS
    by_width = np.argsort(padded, kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    n_pairs = len(ctx.pairs)
    xi_all = np.vstack(
        [ctx.pairs.dx / np.repeat(ctx.scale, counts)[:, None], np.zeros((1, ctx.dim))]
    )
    phi_all = np.append(ctx.phi, 0.0)  # slot n_pairs: the padding pair
    done = np.empty((len(alphas), n_pairs))  # Ψ^[α] in pair order
    cond = np.empty(n)
    sorted_width = padded[by_width]
    group_ends = np.flatnonzero(np.diff(sorted_width)) + 1
    for g_lo, g_hi in zip(np.r_[0, group_ends], np.r_[group_ends, n]):
        width = int(sorted_width[g_lo])
        step = max(1, BLOCK_PAIRS // width)
        slots = np.arange(width)
        for lo in range(g_lo, g_hi, step):
            hi = min(g_hi, lo + step)
            pts = by_width[lo:hi]
            real = slots[None, :] < counts[pts][:, None]  # (b, K)
            idx = np.where(real, starts[pts][:, None] + slots[None, :], n_pairs)
            phi = phi_all[idx]
            basis = _monomials_dense(xi_all[idx], ctx.exps)
            with np.errstate(all="ignore"):
                moments = np.swapaxes(basis * phi[:, :, None], 1, 2) @ basis  # (b, k, k)
                r1, ok1 = _cholesky_upper(_batch_last(moments))
                t1 = _first(_inv_upper(r1))
                basis = basis @ t1  # b_I = T₁ᵀ P_m(ξ_I), rows (b, K, k)
                gram = np.swapaxes(basis * phi[:, :, None], 1, 2) @ basis
                r2, ok2 = _cholesky_upper(_batch_last(gram))
                t2 = _first(_inv_upper(r2))
                t = t1 @ t2  # R⁻¹
                diag = moments[:, np.arange(k), np.arange(k)]
                c = np.sqrt(k * np.sum(diag * np.sum(t * t, axis=2), axis=1))
                image = t2 @ np.swapaxes(t, 1, 2)  # G⁻¹ T₁ᵀ
                coef = image[:, :, cols] * (fac / ctx.scale[pts][:, None] ** deg)[:, None, :]
                block = (basis @ coef) * phi[:, :, None]  # (b, K, n_alpha)
            cond[pts] = np.where(ok1 & ok2 & np.isfinite(c), c, np.inf)
            done[:, idx[real]] = block[real].T
    # one array per α (not rows of one array, which scipy would copy into each operator)
    return list(done), cond


def _fast_compiled(ctx, alphas):
    """``_fast_blocked``'s numbers from the compiled per-point loop (``meshfree_lab.compiled``)."""
    from meshfree_lab.compiled._mls import fast_derivatives

    indptr = np.zeros(ctx.pairs.n_eval + 1, dtype=np.int64)
    np.cumsum(ctx.counts, out=indptr[1:])
    return fast_derivatives(
        indptr,
        np.ascontiguousarray(ctx.pairs.dx.T),
        np.ascontiguousarray(ctx.phi, dtype=float),
        np.ascontiguousarray(ctx.scale, dtype=float),
        np.ascontiguousarray(ctx.exps, dtype=np.int64),
        *_alpha_arrays(ctx.exps, alphas),
    )


def _raise_ill_conditioned(ctx, idx, cond, cond_max):
    first = int(idx[0])
    worst = int(np.argmax(cond))
    raise ValueError(
        f"the weighted least-squares problem of MLS is singular or ill-conditioned at {idx.size} "
        f"evaluation point(s); first: point {first} at {ctx.x_eval[first].tolist()} with "
        f"cond2(√W P) = {cond[0]:.3e} (columns scaled to unit norm; refused above "
        f"sqrt(cond_max) = {math.sqrt(cond_max):.1e}, i.e. cond2 of the scaled moment matrix "
        f"above cond_max = {cond_max:.1e}; worst: point {int(idx[worst])}, "
        f"cond2 = {cond[worst]:.3e}). Its {int(ctx.counts[first])} neighbours are not "
        f"P_{ctx.order}-unisolvent (e.g. collinear, or on a conic for m = 2): increase rho, "
        f"perturb the nodes or lower order"
    )


def moment_matrices(x_eval, nodes, rho, order=2, window=None):
    """The moment matrices M(x) of section 3.1/4 (w_I = 1), in the scaled basis.

    Parameters
    ----------
    x_eval : array_like, shape (n_eval, dim)
    nodes : array_like, shape (n_nodes, dim)
    rho : float or array_like, shape (n_nodes,)
    order : int
    window : Kernel, optional (default ``KimKimWindow(dim, j=4)``)

    Returns
    -------
    M : ndarray, shape (n_eval, k, k)
        Σ_I P_m(ξ_I) P_mᵀ(ξ_I) Φ_{ρ_I}(x_I − x), ξ_I = (x_I − x)/s(x).
    scale : ndarray, shape (n_eval,)
        The reference scale s(x) of each evaluation point.
    """
    ctx = _prepare(x_eval, nodes, rho, order, window, check_counts=False)
    return ctx.moments(ctx.phi), ctx.scale


def moment_condition(x_eval, nodes, rho, order=2, window=None):
    """Condition number cond₂(M(x)) per evaluation point (diagnostic; never raises on bad M).

    Returns ``inf`` where M is singular (e.g. fewer than k neighbours, or neighbours
    that are not P_m-unisolvent).  It is computed from M itself, so values near 1/ε
    are themselves inexact.  ``shape_functions`` refuses on ``lsq_condition``, whose
    square is this number for the column-scaled matrix D M D (both above ``COND_MAX``
    for the same degenerate node sets, up to the column scaling).

    Returns
    -------
    ndarray, shape (n_eval,)
    """
    m, _ = moment_matrices(x_eval, nodes, rho, order, window)
    return _condition(m)


def lsq_condition(x_eval, nodes, rho, order=2, window=None):
    """κ₂(√W P D) per evaluation point: the conditioning that decides MLS accuracy.

    √W P is the weighted basis matrix of the point's least-squares problem (rows: the
    neighbours, scaled by √Φ_I; columns: the monomials of P_m(ξ_I)), D scales its columns
    to unit norm.  Computed from the singular values of the R factor of the stable solve
    (``shape_functions`` refuses κ₂² > ``COND_MAX``), not from the eigenvalues of M.
    Where the neighbours are not P_m-unisolvent the value is ``inf`` (M not numerically
    positive definite, κ₂ beyond about 1e8) or, when rounding leaves M barely definite,
    a number of order 1/ε; never raises on a bad point.

    Returns
    -------
    ndarray, shape (n_eval,)
    """
    ctx = _prepare(x_eval, nodes, rho, order, window, check_counts=False)
    k = len(ctx.exps)
    if len(ctx.pairs) == 0:
        return np.full(ctx.pairs.n_eval, np.inf)
    colnorm, r1, _, ok1, _, r2, ok2 = _two_passes(ctx)
    with np.errstate(all="ignore"):
        cond = _lsq_condition_exact(_first(r2) @ _first(r1), colnorm)
    cond[~(ok1 & ok2) | (ctx.counts < k)] = np.inf
    return cond


def knn_support(nodes, order=2, *, x_eval=None, neighbours=None, factor=1.5, window=None):
    """Per-node support radii ρ_I from the k nearest nodes: every point gets enough neighbours.

    For random or graded nodes one radius is too small somewhere; this is the rule of
    pycompadre's ε multiplier, in the scatter convention of ``shape_functions`` (node I
    sees x when |x_I − x| < support · ρ_I):

        ρ_I = factor · max(d_k(x_I), max{|x_I − x_i| : |x_I − x_i| ≤ d_k(x_i)}) / support

    d_k(x) the distance from x to its k-th nearest node (x_I itself counted when it is
    an evaluation point) and x_i the evaluation points (default: the nodes).  The second
    term makes every node no farther from x_i than its k-th nearest reach it — at least k
    nodes, and all of them when several are tied at the k-th distance (lattices), so the
    rule does not depend on how a search breaks ties (distances within a relative 1e-12
    count as tied).  With ``factor > 1`` every evaluation point therefore has at least k
    neighbours strictly inside the supports.  The first term keeps the supports of nodes
    that are nobody's nearest from shrinking below their own neighbourhood.  Enough
    neighbours is necessary, not sufficient: k nodes on a conic (m = 2) are still not
    P_m-unisolvent, and ``shape_functions`` refuses such a point by its conditioning.

    Parameters
    ----------
    nodes : array_like, shape (n_nodes, dim)
    order : int
        Degree m of the basis; the default ``neighbours`` is k = C(n+m, n) + 1.
    x_eval : array_like, shape (n_eval, dim), optional
        Evaluation points (default: the nodes themselves).
    neighbours : int, optional
        k, at least the basis size C(n+m, n) and at most the number of nodes.
    factor : float
        Margin > 1 on the radius (1.5 gives about 17 neighbours per point for m = 2 in 2D
        on uniform random points).
    window : Kernel, optional
        The window of ``shape_functions`` (default Kim–Kim, support 1): ρ is divided by
        its ``support``.

    Returns
    -------
    ndarray, shape (n_nodes,)
        ρ_I, to pass as ``rho`` to ``shape_functions`` with the same ``window``.
    """
    nodes = as_points(nodes, "nodes")
    dim = _check_dim(nodes.shape[1])
    k_basis = basis_size(dim, order)
    window = _check_window(window, dim)
    if neighbours is None:
        neighbours = k_basis + 1
    neighbours = positive_int(neighbours, "neighbours")
    if not k_basis <= neighbours <= len(nodes):
        raise ValueError(
            f"neighbours = {neighbours} must lie between the basis size {k_basis} "
            f"(m = {order} in {dim}D) and the number of nodes {len(nodes)}"
        )
    factor = real_scalar(factor, "factor")
    if not factor > 1:
        raise ValueError(
            f"factor must be a finite number > 1 (got {factor!r}): at 1 the "
            f"k-th neighbour lies on the rim, where the window vanishes"
        )
    if x_eval is not None:
        x_eval = as_points(x_eval, "x_eval", dim=dim)
    reach = None
    if compiled.use_for(points=len(nodes) + (0 if x_eval is None else len(x_eval))):
        from meshfree_lab.compiled._knn import knn_reach

        reach = knn_reach(nodes, x_eval, neighbours)
    if reach is None:
        reach = _knn_reach(nodes, x_eval, neighbours)
    return factor * reach / window.support


#: in ``knn_support`` a node is tied with the k-th nearest within this relative distance
KNN_TIE = 1e-12


def _knn_reach(nodes, x_eval, k):
    """``knn_support``'s max(d_k(x_J), max{|x_J − x_i| : |x_J − x_i| ≤ d_k(x_i)}) from a k-d
    tree, shape (n_nodes,).

    The tree returns the k + 1 nearest; where the (k + 1)-th is tied with the k-th (within
    ``KNN_TIE``), all tied nodes are asked for with a ball query, so that the result does not
    depend on which of them the tree happened to return.
    """
    tree = cKDTree(nodes)
    n = len(nodes)
    dist, idx = _knn_query(tree, nodes, min(k + 1, n))
    reach = dist[:, k - 1].copy()  # the nodes' own k-th distances
    points = nodes
    if x_eval is not None:
        points = x_eval
        dist, idx = _knn_query(tree, x_eval, min(k + 1, n))
    limit = dist[:, k - 1] * (1.0 + KNN_TIE)
    inside = dist <= limit[:, None]
    tied = np.flatnonzero(inside[:, k]) if k < n else np.zeros(0, dtype=np.intp)
    inside[tied] = False
    np.maximum.at(reach, idx[inside], dist[inside])
    if tied.size:
        # a slightly wider ball, then the rule's own distance test
        balls = tree.query_ball_point(points[tied], limit[tied] * (1.0 + 1e-9))
        near = np.concatenate([np.asarray(b, dtype=np.intp) for b in balls])
        owner = np.repeat(tied, [len(b) for b in balls])
        r = np.sqrt(np.sum((nodes[near] - points[owner]) ** 2, axis=1))
        keep = r <= limit[owner]
        np.maximum.at(reach, near[keep], r[keep])
    return reach


def _knn_query(tree, points, k):
    """``tree.query(points, k)`` as (n, k) arrays, the points visited in spatial order.

    Each point's answer does not depend on the others, so the order changes no number; in
    spatial order consecutive queries walk the same branches of the tree (for 10⁶ random
    points several times faster than in their given order).
    """
    n, dim = points.shape
    if n:
        lo, hi = _bounding_box(points)
        width = float(np.max(hi - lo))
    else:
        width = 0.0
    cells = max(1, round((n / 8) ** (1 / dim)))  # about 8 points per cell
    order = spatial_order(points, width / cells if width > 0 else 1.0)
    dist_s, idx_s = tree.query(points[order], k=k)
    dist = np.empty((n, k))
    idx = np.empty((n, k), dtype=np.intp)
    dist[order] = np.reshape(dist_s, (n, k))
    idx[order] = np.reshape(idx_s, (n, k))
    return dist, idx


# ---------------------------------------------------------------------------------------------
# derivative bookkeeping
# ---------------------------------------------------------------------------------------------
def _check_method(method):
    if method not in ("fast", "exact"):
        raise ValueError(f"method must be 'fast' or 'exact' (got {method!r})")
    return method


def _check_derivatives(derivatives, dim, order, method):
    if derivatives is DEFAULT_DERIVATIVES:
        derivatives = tuple(multi_indices(dim, min(order, 2) if method == "fast" else 2))
    if (
        isinstance(derivatives, tuple)
        and len(derivatives) > 0
        and all(isinstance(v, (int, np.integer)) for v in derivatives)
    ):
        derivatives = (derivatives,)
    out = []
    for a in derivatives:
        try:
            a = tuple(int(v) for v in a)
        except TypeError:
            raise ValueError(
                f"each derivative must be a multi-index tuple such as (1, 0); got {a!r}"
            ) from None
        if len(a) != dim:
            raise ValueError(
                f"derivative multi-index {a} has length {len(a)}; it must have length dim = {dim}"
            )
        if any(v < 0 for v in a):
            raise ValueError(f"derivative multi-index {a} has a negative entry")
        if method == "fast" and sum(a) > order:
            raise ValueError(
                f"derivative {a} has order {sum(a)} > m = {order}: the fast Ψ^[α] exists only for "
                f"|α| <= m (raise order)"
            )
        if method == "exact" and sum(a) > 2:
            raise ValueError(
                f"derivative {a}: method='exact' provides derivatives up to second order"
            )
        out.append(a)
    if not out:
        raise ValueError("derivatives is empty: ask for at least one multi-index, e.g. ((0, 0),)")
    return out


def _basis_index(exps, alpha):
    hit = np.flatnonzero(np.all(exps == np.asarray(alpha), axis=1))
    return int(hit[0])


def _alpha_factorial(alpha):
    return float(np.prod([math.factorial(v) for v in alpha]))


def _alpha_arrays(exps, alphas):
    """(column of e_α in P_m, α!, |α|) of every requested α, as int64/float/int64 arrays."""
    cols = np.array([_basis_index(exps, a) for a in alphas], dtype=np.int64)
    fac = np.array([_alpha_factorial(a) for a in alphas], dtype=float)
    deg = np.array([sum(a) for a in alphas], dtype=np.int64)
    return cols, fac, deg


# ---------------------------------------------------------------------------------------------
# public API
# ---------------------------------------------------------------------------------------------
def shape_functions(
    x_eval,
    nodes,
    rho,
    order=2,
    window=None,
    derivatives=DEFAULT_DERIVATIVES,
    method="fast",
    *,
    cond_max=COND_MAX,
    return_info=False,
    node_weights=None,
):
    """MLS shape functions Ψ_I^[α] as sparse operators (sections 3.1 and 4).

    Parameters
    ----------
    x_eval : array_like, shape (n_eval, dim)
        Evaluation points x.
    nodes : array_like, shape (n_nodes, dim)
        Nodes x_I.
    rho : float or array_like, shape (n_nodes,)
        Support radius ρ, scalar or one per node (node I uses ρ_I: Φ_{ρ_I}(x_I − x)).
    order : int
        Degree m of the basis P_m (k = (n+m)!/(n! m!) monomials).
    window : Kernel, optional
        Window Φ, evaluated as ``window(r, rho_I)``; default ``KimKimWindow(dim, j=4)``
        (the paper's (1 − |X|)⁴).
    derivatives : sequence of tuple
        Multi-indices α of length dim.  The default, printed as the 2D tuple (value,
        ∂x, ∂y, ∂xx, ∂xy, ∂yy), means "every α with |α| ≤ 2" in any dimension, cut to
        |α| ≤ m for ``"fast"`` (so m = 1 gives value and gradient).
    method : {"fast", "exact"}
        ``"fast"``: Kim & Kim's Ψ^[α] = (α!/s^|α|) e_αᵀ M⁻¹ P_m(ξ_I) Φ (section 4),
        needs only a continuous window, |α| ≤ m.
        ``"exact"``: ∂^α of the MLS function Ψ^[0] via ∂M⁻¹ = −M⁻¹(∂M)M⁻¹,
        |α| ≤ 2; the window must be differentiable at every pair (not the Kim–Kim
        window at an evaluation point that coincides with a node).
    cond_max : float
        Largest accepted κ₂(√W P D)² (default ``COND_MAX`` = 1e12), the condition
        number of the weighted least-squares problem of a point, columns scaled to unit
        norm, squared to the scale of the moment matrix (it is cond₂ of D M D).  Values
        above about 1e15 refuse nothing more than 1e15 does: pass 1 of the solve needs a
        numerically positive definite M, and points without one are always refused.
    node_weights : array_like, shape (n_nodes,), optional
        The weights w_I of eq. (16) (e.g. nodal volumes in RKPM); default 1.
    return_info : bool
        Also return a dict with ``"lsq_cond"`` (n_eval,), the bound κ_F(√W P D) on
        κ₂(√W P D) (κ₂ ≤ κ_F ≤ k κ₂), ``"cond"`` = ``lsq_cond``², ``"scale"`` (n_eval,)
        and ``"pairs"`` (the ``Pairs``).

    Returns
    -------
    dict
        α → ``scipy.sparse.csr_matrix`` of shape (n_eval, n_nodes) with entries
        Ψ_I^[α](x_i), so that ``D[α] @ u_nodes`` approximates ∂^α u at x_eval.
        (and the info dict if ``return_info``).

    Raises
    ------
    ValueError
        Mismatched shapes, ρ ≤ 0, unknown method, bad multi-index, too few neighbours
        for the basis (which point, how many), a singular or ill-conditioned
        least-squares problem (which point, its κ₂(√W P D)), non-differentiable window
        for ``"exact"``.
    """
    method = _check_method(method)
    inputs = _inputs(x_eval, nodes, rho, order, window, node_weights)
    if (
        method == "fast"
        and not return_info
        and compiled.use_for(points=len(inputs[0]) + len(inputs[1]))
    ):
        alphas = _check_derivatives(derivatives, inputs[2], inputs[3], method)
        out = _compiled_build(inputs, alphas, cond_max)
        if out is not None:
            return out
        # declined, too few neighbours or an ill-conditioned point: the path below computes
        # the same numbers, or names the point and refuses it
    ctx = _prepare(None, None, None, None, None, fill_basis=False, checked=inputs)
    alphas = _check_derivatives(derivatives, ctx.dim, ctx.order, method)
    pairs = ctx.pairs
    if method == "fast" and len(pairs):
        vals, cond = (_fast_compiled if compiled.use_for(pairs=len(pairs)) else _fast_blocked)(
            ctx, alphas
        )
        if np.all(cond**2 <= cond_max):
            out = {a: ctx.matrix(v) for a, v in zip(alphas, vals)}
            if return_info:
                info = {"cond": cond**2, "lsq_cond": cond, "scale": ctx.scale, "pairs": pairs}
                return out, info
            return out
        # a point above the bound: the per-pair path below checks κ₂ exactly and names it
    _fill_basis(ctx)
    fac_ = _factorise(ctx, cond_max)
    out = {}
    if method == "fast":
        out = _fast_per_pair(ctx, alphas, fac_)
    else:
        out = _exact(ctx, alphas, fac_, fac_.basis * ctx.phi)  # q: b_I Φ_I w_I, (k, P)
    if return_info:
        info = {"cond": fac_.cond**2, "lsq_cond": fac_.cond, "scale": ctx.scale, "pairs": pairs}
        return out, info
    return out


def _compiled_build(inputs, alphas, cond_max):
    """The fast operators from the one-pass compiled build (``compiled._build``), or ``None``
    when it declines (a window it cannot evaluate, a cell list that would be slow) or a point
    has too few neighbours or κ_F(√W P D)² above ``cond_max`` (the caller then takes the
    NumPy path, which computes the same numbers or refuses the point by name)."""
    from meshfree_lab.compiled import _build

    x_eval, nodes, dim, order, window, rho, weights = inputs
    spec = _window_spec(window)
    if spec is None:
        return None
    exps = np.ascontiguousarray(basis_exponents(dim, order), dtype=np.int64)
    built = _build.fast_operators(
        x_eval,
        nodes,
        rho,
        float(window.support),
        spec,
        weights,
        exps,
        *_alpha_arrays(exps, alphas),
    )
    if built is None:
        return None
    indices, indptr, vals, cond, counts = built
    if counts.min() < len(exps) or not np.all(cond**2 <= cond_max):
        return None
    out = {}
    for a, v in zip(alphas, vals):
        out[a] = sp.csr_matrix((v, indices, indptr), shape=(len(x_eval), len(nodes)))
        out[a].has_sorted_indices = True
    return out


def _window_spec(window):
    """(kind, Kim–Kim exponent, C) of a window ``compiled._build`` evaluates, else ``None``."""
    from meshfree_lab.compiled import _build

    if type(window) is KimKimWindow:
        return (_build.KIM_KIM, window.j, window.constant)
    if type(window) is WendlandC2:
        return (_build.WENDLAND_C2, 0, window.constant)
    return None


def _fast_per_pair(ctx, alphas, factor):
    """Kim–Kim Ψ^[α] from the per-pair factorisation ``_factorise`` (the path that names
    ill-conditioned points; ``_fast_blocked`` computes the same numbers block by block)."""
    out = {}
    for a in alphas:
        c = _basis_index(ctx.exps, a)
        fac = _alpha_factorial(a) / ctx.scale ** sum(a)  # (n_eval,)
        coef = factor.image[:, :, c] * fac[:, None]  # e_αᵀ M⁻¹ P_m(ξ_I) = image_αᵀ b_I
        vals = ctx.pair_dot(coef, factor.basis)
        vals *= ctx.phi  # Φ_I w_I
        out[a] = ctx.matrix(vals)
    return out


def _window_derivatives(ctx, need_second):
    """∇ₓ and Hessian wrt the evaluation point x of Φ_{ρ_I}(|x − x_I|), per pair."""
    w, pairs = ctx.window, ctx.pairs
    r, rho = pairs.r, ctx.rho_pair
    at_node = r <= 1e-14 * rho
    if np.any(at_node):
        slope0 = w.slope_at_origin  # profile slope f'(0), q = r/ρ
        if slope0 != 0.0:
            p = int(np.flatnonzero(at_node)[0])
            raise ValueError(
                f"method='exact' needs a window differentiable at the origin, but {w!r} has "
                f"profile slope f'(0) = {slope0:g} at r = 0 (a kink) and evaluation point "
                f"{int(pairs.i[p])} coincides with node {int(pairs.j[p])}: use method='fast' "
                f"(Kim & Kim derivatives need only a continuous window) or a C¹+ window such as "
                f"QuarticSpline, WendlandC2 or CubicSpline"
            )
    d = -pairs.dx  # x - x_I
    dr = w.dr(r, rho)
    safe_r = np.where(at_node, 1.0, r)
    unit = d / safe_r[:, None]
    unit[at_node] = 0.0
    grad = dr[:, None] * unit
    hess = None
    if need_second:
        d2 = w.d2r(r, rho)
        over_r = np.where(at_node, d2, dr / safe_r)  # f'(r)/r → f''(0) at r = 0 when f'(0) = 0
        eye = np.eye(ctx.dim)
        uu = unit[:, :, None] * unit[:, None, :]
        hess = d2[:, None, None] * uu + over_r[:, None, None] * (eye - uu)
        hess[at_node] = d2[at_node, None, None] * eye
    if ctx.pair_weight is not None:
        grad = grad * ctx.pair_weight[:, None]
        if hess is not None:
            hess = hess * ctx.pair_weight[:, None, None]
    return grad, hess


def _exact(ctx, alphas, factor, q):
    """Exact ∂^α Ψ^[0] for |α| ≤ 2 (see module docstring), in the basis b of ``factor``.

    Ψ_I(x) = b(x)ᵀ G⁻¹(x) b_I Φ_I(x) with b = T₁ᵀ p at the frozen centre, G = Σ b bᵀ Φ;
    b(x) and its derivatives at x = x̄ are the images T₁ᵀ ∂^β p(0) of the monomials, and
    ∂G = Σ b bᵀ ∂Φ is summed in the basis b (never transformed from ∂M, which would
    bring κ₂(M) back).  Because G ≈ I, no step amplifies round-off by κ₂(M).
    """
    minv = factor.gram_inv
    image = factor.image
    dim, exps, s = ctx.dim, ctx.exps, ctx.scale
    need1 = any(sum(a) >= 1 for a in alphas)
    need2 = any(sum(a) == 2 for a in alphas)
    c0 = image[:, :, 0]  # G⁻¹ b(0), (n, k)
    out = {}
    if not need1:
        for a in alphas:
            out[a] = ctx.matrix(ctx.pair_dot(c0, q))
        return out
    grad, hess = _window_derivatives(ctx, need2)

    # ∂_k p(0): e_{β=ε_k}/s, absent when m = 0; ∂_kl p(0): β!/s² at β = ε_k + ε_l
    def unit_basis(beta):
        hit = np.flatnonzero(np.all(exps == np.asarray(beta), axis=1))
        return int(hit[0]) if hit.size else None

    ak = [_first(_gram(ctx, factor.basis, grad[:, a])) for a in range(dim)]  # ∂_k G
    bak = [minv @ A for A in ak]  # B A_k
    dB_e0 = [-np.einsum("nab,nb->na", X, c0) for X in bak]  # ∂_k B e0 = −B A_k B e0
    # first-derivative coefficient of q: B ∂_k p + ∂_k B e0
    cq1 = []
    for a in range(dim):
        eps = [0] * dim
        eps[a] = 1
        idx = unit_basis(eps)
        v = dB_e0[a].copy()
        if idx is not None:
            v += image[:, :, idx] / s[:, None]
        cq1.append(v)
    r_vec = [factor.basis * grad[:, a] for a in range(dim)]  # p_I ∂_k Φ_I
    for alpha in alphas:
        order = sum(alpha)
        if order == 0:
            vals = ctx.pair_dot(c0, q)
        elif order == 1:
            a = int(np.flatnonzero(alpha)[0])
            vals = ctx.pair_dot(cq1[a], q) + ctx.pair_dot(c0, r_vec[a])
        else:
            nz = [d for d in range(dim) for _ in range(alpha[d])]
            a, b = nz
            akl = _first(_gram(ctx, factor.basis, hess[:, a, b]))
            bakl = minv @ akl
            # ∂_ab B e0 = B A_a B A_b B e0 + B A_b B A_a B e0 − B A_ab B e0
            dd = (
                np.einsum("nab,nb->na", bak[a], -dB_e0[b])
                + np.einsum("nab,nb->na", bak[b], -dB_e0[a])
                - np.einsum("nab,nb->na", bakl, c0)
            )
            cq2 = dd.copy()
            beta = [0] * dim
            beta[a] += 1
            beta[b] += 1
            idx = unit_basis(beta)
            if idx is not None:
                cq2 += image[:, :, idx] * (_alpha_factorial(beta) / s**2)[:, None]
            for u, v in ((a, b), (b, a)):
                eps = [0] * dim
                eps[v] = 1
                idx = unit_basis(eps)
                if idx is not None:
                    # (∂_u B) ∂_v p = −B A_u B e_v / s
                    cq2 += -np.einsum("nab,nb->na", bak[u], image[:, :, idx]) / s[:, None]
            t_vec = factor.basis * hess[:, a, b]
            vals = (
                ctx.pair_dot(cq2, q)
                + ctx.pair_dot(cq1[a], r_vec[b])
                + ctx.pair_dot(cq1[b], r_vec[a])
                + ctx.pair_dot(c0, t_vec)
            )
        out[alpha] = ctx.matrix(vals)
    return out


def rk_shape_functions(
    x_eval, nodes, rho, order=2, window=None, derivatives=DEFAULT_DERIVATIVES, *, cond_max=COND_MAX
):
    """Reproducing-kernel construction of the same Ψ^[α] (Liu et al.; Kim & Kim, section 4).

    The kernel is corrected, Ψ_I^[α](x) = C^[α](x; x_I − x) Φ_{ρ_I}(x_I − x) with the
    correction function C^[α] = P_mᵀ(ξ_I) b^[α](x), and b^[α] fixed by the discrete
    moment (reproduction) conditions

        Σ_I Ψ_I^[α](x) P_m(ξ_I) = (α!/s^|α|) e_α   ⇔   M(x) b^[α](x) = (α!/s^|α|) e_α,

    solved here by batched Cholesky of M itself (no explicit inverse), a route
    independent of ``shape_functions(method="fast")`` that must agree with it to
    round-off.  Being the normal equations, its round-off grows like ε cond₂(M) (not
    ε κ₂(√W P) as in ``shape_functions``), and it refuses cond₂(M) > ``cond_max``.

    Parameters and return value as ``shape_functions`` (the fast derivatives).
    """
    ctx = _prepare(x_eval, nodes, rho, order, window)
    alphas = _check_derivatives(derivatives, ctx.dim, ctx.order, "fast")
    pairs = ctx.pairs
    m = ctx.moments(ctx.phi)
    cond = _condition(m)
    if np.any(~(cond <= cond_max)):
        _raise_bad_moments(ctx, m, ~(cond <= cond_max), cond, cond_max)
    chol = np.linalg.cholesky(m)  # (n, k, k), lower
    k = len(ctx.exps)
    rhs = np.zeros((pairs.n_eval, k, len(alphas)))
    for col, a in enumerate(alphas):
        rhs[:, _basis_index(ctx.exps, a), col] = _alpha_factorial(a) / ctx.scale ** sum(a)
    y = np.linalg.solve(chol, rhs)
    b = np.linalg.solve(np.swapaxes(chol, 1, 2), y)  # (n, k, n_alpha)
    out = {}
    for col, a in enumerate(alphas):
        corr = ctx.pair_dot(b[:, :, col], ctx.basis)  # C^[α](x; x_I − x)
        out[a] = ctx.matrix(corr * ctx.phi)
    return out


def apply(operators, u_nodes):
    """Apply every operator of a ``shape_functions`` dict to nodal values: α → (n_eval,) array.

    ``u_nodes`` has shape (N,) (one value per node) or (N, c) (c fields at once).
    """
    u = real_array(u_nodes, "u_nodes")
    n_nodes = {op.shape[1] for op in operators.values()}
    if u.ndim not in (1, 2) or (n_nodes and len(u) not in n_nodes):
        raise ValueError(
            f"u_nodes must have shape ({', '.join(map(str, sorted(n_nodes))) or 'N'},) or "
            f"(N, c), one value per node of the operators; got shape {u.shape}"
        )
    return {a: op @ u for a, op in operators.items()}


def combine(operators, weights):
    """One operator Σ_α w_α D[α] from the operators of ``shape_functions``, e.g. a Laplacian.

    The operators of one ``shape_functions`` call hold the same pairs (x_i, x_I) in the same
    index arrays, so the sum is formed on that pattern from their value arrays, without a
    sparse sum; operators with different patterns are added as sparse matrices.

    Parameters
    ----------
    operators : dict
        α → ``scipy.sparse.csr_matrix`` (n_eval, n_nodes), as ``shape_functions`` returns.
    weights : dict
        α → w_α, real and finite; every α a key of ``operators``.  The Laplacian in 2D is
        ``{(2, 0): 1, (0, 2): 1}``.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n_eval, n_nodes)
        Σ_α w_α D[α], so that ``combine(D, w) @ u`` approximates Σ_α w_α ∂^α u.
    """
    if not isinstance(weights, dict) or not weights:
        raise ValueError(
            f"weights must be a non-empty dict α → weight, e.g. {{(2, 0): 1, (0, 2): 1}} for "
            f"the 2D Laplacian; got {weights!r}"
        )
    if not isinstance(operators, dict):
        raise TypeError(
            f"operators must be the dict α → operator of shape_functions, got "
            f"{type(operators).__name__}"
        )
    missing = [a for a in weights if a not in operators]
    if missing:
        raise ValueError(
            f"weights name {missing[0]!r}, which is not among the operators "
            f"{sorted(operators)}: request it from shape_functions(derivatives=...)"
        )
    terms = [(operators[a], real_scalar(w, f"weights[{a!r}]")) for a, w in weights.items()]
    for a in weights:
        if not sp.issparse(operators[a]):
            raise TypeError(
                f"operators[{a!r}] must be a sparse matrix (as shape_functions returns), got "
                f"{type(operators[a]).__name__}"
            )
    mats = [m.tocsr() for m, _ in terms]
    shapes = {m.shape for m in mats}
    if len(shapes) > 1:
        raise ValueError(f"the weighted operators differ in shape: {sorted(shapes)}")
    first = mats[0]

    def same_pattern(m):
        return (m.indptr is first.indptr or np.array_equal(m.indptr, first.indptr)) and (
            m.indices is first.indices or np.array_equal(m.indices, first.indices)
        )

    if all(same_pattern(m) for m in mats[1:]):
        data = terms[0][1] * first.data
        for m, (_, w) in zip(mats[1:], terms[1:]):
            data += w * m.data
        out = sp.csr_matrix((data, first.indices, first.indptr), shape=first.shape)
        out.has_sorted_indices = first.has_sorted_indices
        return out
    out = terms[0][1] * first
    for m, (_, w) in zip(mats[1:], terms[1:]):
        out = out + w * m
    return sp.csr_matrix(out)
