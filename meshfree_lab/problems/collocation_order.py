"""The order study of meshfree point collocation: support rule per order m, truncation, rates.

Collocation of −Δu = f (section 4, ``meshfree_lab.collocation``) with an MLS basis of
order m has three ingredients whose interplay sets the convergence rate:

* the **support rule**: ρ/Δx must be large enough that the moment matrix M is
  invertible at every node — the corners of a box are the hardest, since only a quarter
  disk of the support lies in the domain;
* the **truncation error** τ_I = Σ_j u(x_j)(Ψ_j^[2,0] + Ψ_j^[0,2])(x_I) + f(x_I) of the fast
  Laplacian, generally O(Δx^{m−1}) (the first unreproduced Taylor term has degree m + 1,
  two derivatives take two powers away);
* the **solution error** U − u, which may converge faster than τ (supraconvergence).

Support rule
------------
On a lattice, a node at a corner sees the nodes a Δx, b Δx (a, b ≥ 0) with
a² + b² < (ρ/Δx)² (the window (1 − |X|)⁴ vanishes at |X| = 1).  For ρ ≤ mΔx every such node
has a < m, so all of them lie on the m lines x = 0, Δx, …, (m − 1)Δx, and the product of
those m linear factors is a polynomial of degree m that vanishes at every one of them:
M is singular however many nodes there are (at m = 4, ρ = 4Δx there are exactly
k = 15 of them, all on four lines).  Just above mΔx the nodes (m, 0) and (0, m) join and
the support holds the triangle a + b ≤ m, which is unisolvent for the k = C(m+2, 2)
monomials of order m.  The same argument with horizontal lines holds at a node on a
straight edge.  ``corner_support_threshold`` measures this threshold with
``mls.moment_condition``; ``order_study_rho_factor`` is the rule the study uses,
ρ = (m + 1)Δx: one spacing above the threshold, which keeps the worst condition number
of M on lattices, jittered and Halton clouds below 1e9 for m ≤ 5 (``tests/test_collocation_order.py``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from math import comb

import numpy as np

from meshfree_lab.collocation import solve_poisson
from meshfree_lab.mls import combine, moment_condition, shape_functions
from meshfree_lab.neighbors import as_points
from meshfree_lab.rates import fit_rate
from meshfree_lab.validation import field_values, integer, real_array, real_scalar

__all__ = [
    "OrderStudy",
    "corner_support_threshold",
    "laplacian_truncation",
    "n_monomials",
    "order_study",
    "order_study_rho_factor",
]


def n_monomials(order, dim=2):
    """k = C(n + m, n), the number of monomials of order ≤ m in n = ``dim`` variables."""
    order = integer(order, "order", lo=0, must="a non-negative integer basis order m")
    dim = integer(dim, "dim", lo=1, must="a positive integer space dimension n")
    return comb(dim + order, dim)


def order_study_rho_factor(order):
    """ρ/Δx of the order study: (m + 1), one spacing above the corner threshold mΔx."""
    order = integer(
        order, "order", lo=2, must="an integer m >= 2", fix="the Laplacian needs Ψ^[2,0]"
    )
    return float(order + 1)


def corner_support_threshold(order, *, max_factor=None, window=None, cond_max=1e15):
    """The lattice distance d/Δx above which M is invertible at the corner of a lattice.

    The nodes inside the support change only where ρ crosses a lattice distance
    d = √(a² + b²)Δx; M is tested once between consecutive distances with
    ``mls.moment_condition`` on a lattice corner (the node (0, 0) of the lattice
    a, b = 0 … ⌈max_factor⌉).

    Parameters
    ----------
    order : int
        Basis order m ≥ 1.
    max_factor : float, optional
        Largest ρ/Δx tried (default m + 3).
    window : Kernel, optional
        Default: the Kim–Kim window (1 − |X|)⁴.
    cond_max : float
        M counts as invertible when cond₂(M) < ``cond_max`` (default 1e15: singular, not merely
        ill-conditioned — just above the threshold the new nodes have tiny weights and
        cond₂(M) is large, which is why the rule adds a spacing).

    Returns
    -------
    float
        d/Δx: for ρ just above d Δx the corner moment matrix is invertible, at and below
        it singular.
    """
    order = integer(order, "order", lo=1, must="an integer m >= 1")
    max_factor = real_scalar(
        order + 3 if max_factor is None else max_factor, "max_factor", positive=True
    )
    cond_max = real_scalar(cond_max, "cond_max", positive=True)
    n = int(np.ceil(max_factor)) + 1
    a = np.arange(n + 1)
    lattice = np.stack(np.meshgrid(a, a, indexing="ij"), axis=-1).reshape(-1, 2).astype(float)
    dist = np.unique(np.round(np.linalg.norm(lattice, axis=1), 12))
    dist = dist[dist <= max_factor]
    corner = np.zeros((1, 2))
    for lo, hi in itertools.pairwise(dist):
        cond = moment_condition(corner, lattice, 0.5 * (lo + hi), order=order, window=window)[0]
        if cond < cond_max:
            return float(lo)
    raise ValueError(
        f"the corner moment matrix of order {order} is singular for every ρ up to "
        f"{max_factor}Δx; pass a larger max_factor"
    )


def laplacian_truncation(nodes, u, f, order, rho, *, points=None, window=None):
    """Truncation error τ = (Ψ^[2,0] + Ψ^[0,2]) u + f of the fast Laplacian (section 4).

    Parameters
    ----------
    nodes : NodeSet
    u, f : callable
        Exact solution and source, points (M, 2) → (M,), with −Δu = f.
    order : int
        Basis order m.
    rho : float or ndarray, shape (N,)
        Support radius.
    points : ndarray, shape (M, 2), optional
        Where τ is evaluated; default the interior nodes.

    Returns
    -------
    ndarray, shape (M,)
        τ at the points: the residual of the interior row −Σ u(x_j)(Ψ_j^[2,0] + Ψ_j^[0,2]) = f
        with the sign of Δ_h u − Δu.
    """
    if points is None:
        pts = nodes.points[nodes.interior]
    else:
        pts = as_points(points, "points", dim=nodes.points.shape[1])
    u_nodes, f_points = field_values(u, nodes.points, "u"), field_values(f, pts, "f")
    D = shape_functions(
        pts, nodes.points, rho, order=order, window=window, derivatives=((2, 0), (0, 2))
    )
    return combine(D, {(2, 0): 1.0, (0, 2): 1.0}) @ u_nodes + f_points


@dataclass
class OrderStudy:
    """Errors and fitted rates of collocation for several orders m on refined node sets.

    Attributes
    ----------
    spacings : ndarray, shape (s,)
        Δx of the refinements.
    orders : tuple of int
    errors : dict of int → ndarray, shape (s,)
        RMS of U − u at the error points, per order.
    probe_errors : dict of int → ndarray, shape (s,)
        max |U − u| at the probes (empty arrays if none were given).
    rho_factors : dict of int → float
        ρ/Δx used per order.
    n_nodes : ndarray of int, shape (s,)
    """

    spacings: np.ndarray
    orders: tuple
    errors: dict
    probe_errors: dict
    rho_factors: dict
    n_nodes: np.ndarray
    seconds: dict = field(default_factory=dict)

    def rate(self, order, at="rms"):
        """Fitted rate p (least squares over all spacings) of ``"rms"`` or ``"probes"`` errors."""
        err = self.errors[order] if at == "rms" else self.probe_errors[order]
        return fit_rate(self.spacings, err)

    def local_rates(self, order):
        """Rates between consecutive spacings, shape (s − 1,)."""
        e, s = self.errors[order], self.spacings
        return np.log(e[:-1] / e[1:]) / np.log(s[:-1] / s[1:])


def order_study(
    make_nodes,
    manufactured,
    spacings,
    orders=(2, 3, 4, 5),
    *,
    neumann_labels=(),
    error_points,
    probes=None,
    rho_factor=order_study_rho_factor,
    **solve_kw,
):
    """Solve one manufactured problem for every order m and spacing Δx; RMS errors and rates.

    Parameters
    ----------
    make_nodes : callable
        Δx → NodeSet (e.g. ``lambda dx: nodes.box((0, 0), (1, 1), dx)``).
    manufactured : Manufactured
        Exact solution (``reference.exact.manufactured``): ``u``, ``f``, ``normal_derivative``.
    spacings : sequence of float, length s ≥ 3
    orders : sequence of int
    neumann_labels : tuple of str
        Boundary pieces that carry ∂u/∂n = g_N; the rest carry u = g_D.
    error_points : ndarray, shape (M, 2)
        Points of the domain where the RMS error is measured.
    probes : ndarray, shape (P, 2), optional
        Points where max |U − u| is recorded as well.
    rho_factor : callable or dict
        m → ρ/Δx; default ``order_study_rho_factor`` (m + 1).
    **solve_kw
        Passed to ``collocation.solve_poisson`` (window, method, ...).

    Returns
    -------
    OrderStudy
    """
    import time

    spacings = real_array(spacings, "spacings")
    if spacings.ndim != 1 or spacings.size < 3 or np.any(spacings <= 0):
        raise ValueError(f"spacings must be at least three positive values, got {spacings!r}")
    error_points = as_points(error_points, "error_points", dim=2)
    if probes is not None:
        probes = as_points(probes, "probes", dim=2)
    factor = rho_factor if callable(rho_factor) else rho_factor.__getitem__
    errors, probe_errors, seconds, n_nodes = {}, {}, {}, []
    for m in orders:
        e, ep, t0 = [], [], time.perf_counter()
        for dx in spacings:
            ns = make_nodes(dx)
            if m == orders[0]:
                n_nodes.append(len(ns))
            sol = solve_poisson(
                ns,
                manufactured.f,
                dirichlet=manufactured.u,
                neumann=manufactured.normal_derivative,
                neumann_labels=neumann_labels,
                order=m,
                rho=factor(m) * ns.spacing,
                **solve_kw,
            )
            e.append(np.sqrt(np.mean((sol.u(error_points) - manufactured.u(error_points)) ** 2)))
            if probes is not None:
                ep.append(np.max(np.abs(sol.u(probes) - manufactured.u(probes))))
        errors[m], probe_errors[m] = np.array(e), np.array(ep)
        seconds[m] = time.perf_counter() - t0
    return OrderStudy(
        spacings,
        tuple(orders),
        errors,
        probe_errors,
        {m: float(factor(m)) for m in orders},
        np.array(n_nodes),
        seconds,
    )
