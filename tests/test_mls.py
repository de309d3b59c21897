"""Tests of meshfree_lab.mls: MLS, Kim–Kim fast derivatives, RK form (sections 3.1 and 4)."""

import math

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from meshfree_lab import mls
from meshfree_lab.kernels import CubicSpline, KimKimWindow, QuarticSpline, WendlandC2
from meshfree_lab.nodes import jittered_lattice, lattice
from meshfree_lab.rates import fit_rate, rms


def _poly(coef, exps, x):
    """u(x) = Σ c_β x^β and its derivative ∂^α u as callables."""

    def value(alpha):
        out = np.zeros(len(x))
        for c, beta in zip(coef, exps):
            if np.any(beta < np.asarray(alpha)):
                continue
            fac = np.prod([math.factorial(b) / math.factorial(b - a) for b, a in zip(beta, alpha)])
            out += c * fac * np.prod(x ** (beta - np.asarray(alpha)), axis=1)
        return out

    return value


def _cloud(dim, seed, n_per_axis):
    rng = np.random.default_rng(seed)
    h = 1.0 / n_per_axis
    nodes = jittered_lattice([0.0] * dim, [1.0] * dim, h, rng, amplitude=0.3)
    x_eval = rng.uniform(0.25, 0.75, (20, dim))
    return nodes, x_eval, h, rng


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 10**6),
    dim=st.sampled_from([1, 2]),
    order=st.sampled_from([1, 2, 3]),
    variable=st.booleans(),
    method=st.sampled_from(["fast", "exact", "rk"]),
)
def test_reproduces_polynomials_and_derivatives(seed, dim, order, variable, method):
    """Ψ^[α] reproduces ∂^α u for every polynomial u of degree ≤ m, to round-off."""
    nodes, x_eval, h, rng = _cloud(dim, seed, 12 if dim == 2 else 30)
    base = (order + 1.6) * h if dim == 2 else (order + 1.5) * h
    rho = base * rng.uniform(1.0, 1.4, len(nodes)) if variable else base * 1.2
    window = QuarticSpline(dim) if method == "exact" else KimKimWindow(dim, j=4)
    exps = mls.basis_exponents(dim, order)
    coef = rng.normal(size=len(exps))
    alphas = mls.multi_indices(dim, min(order, 2))
    if method == "rk":
        ops = mls.rk_shape_functions(x_eval, nodes, rho, order, window, alphas)
    else:
        ops = mls.shape_functions(x_eval, nodes, rho, order, window, alphas, method)
    u_nodes = _poly(coef, exps, nodes)((0,) * dim)
    for a in alphas:
        exact = _poly(coef, exps, x_eval)(a)
        scale = np.abs(coef).sum() * (1.0 / np.min(rho)) ** sum(a)
        err = np.abs(ops[a] @ u_nodes - exact).max()
        assert err < 1e-10 * scale, (a, err)


def test_partition_of_unity_order_zero():
    nodes, x_eval, h, _ = _cloud(2, 3, 10)
    ops = mls.shape_functions(x_eval, nodes, 2.5 * h, 0, derivatives=((0, 0),))
    assert np.allclose(ops[(0, 0)].sum(axis=1), 1.0, atol=1e-14)


@pytest.mark.parametrize("dim", [1, 2])
def test_rk_equals_fast(dim):
    nodes, x_eval, h, rng = _cloud(dim, 7, 11 if dim == 2 else 25)
    rho = 3.2 * h * rng.uniform(1.0, 1.3, len(nodes))
    al = mls.multi_indices(dim, 2)
    a = mls.shape_functions(x_eval, nodes, rho, 2, derivatives=al)
    b = mls.rk_shape_functions(x_eval, nodes, rho, 2, derivatives=al)
    for k in al:
        assert abs(a[k] - b[k]).max() <= 1e-11 * abs(a[k]).max()
        assert (a[k] != 0).nnz == (b[k] != 0).nnz


@pytest.mark.parametrize("window", [WendlandC2(2), QuarticSpline(2), CubicSpline(2)])
def test_exact_matches_finite_differences(window):
    nodes, x_eval, h, rng = _cloud(2, 11, 10)
    rho = 3.0 * h * rng.uniform(1.0, 1.3, len(nodes)) / window.support
    ops = mls.shape_functions(x_eval, nodes, rho, 2, window, method="exact")

    def psi(y):
        return mls.shape_functions(y, nodes, rho, 2, window, ((0, 0),))[(0, 0)].toarray()

    e = 1e-4
    ex, ey = np.array([e, 0.0]), np.array([0.0, e])
    fd = {
        (1, 0): (psi(x_eval + ex) - psi(x_eval - ex)) / (2 * e),
        (0, 1): (psi(x_eval + ey) - psi(x_eval - ey)) / (2 * e),
        (2, 0): (psi(x_eval + ex) - 2 * psi(x_eval) + psi(x_eval - ex)) / e**2,
        (0, 2): (psi(x_eval + ey) - 2 * psi(x_eval) + psi(x_eval - ey)) / e**2,
        (1, 1): (
            psi(x_eval + ex + ey)
            - psi(x_eval + ex - ey)
            - psi(x_eval - ex + ey)
            + psi(x_eval - ex - ey)
        )
        / (4 * e * e),
    }
    for a, approx in fd.items():
        scale = np.abs(ops[a].toarray()).max()
        # the C² kernels have a jump in f''' so the difference quotient is only O(e) accurate
        assert np.abs(ops[a].toarray() - approx).max() < 1e-4 * scale, a


def test_bad_input_messages():
    nodes, x_eval, h, _ = _cloud(2, 5, 8)
    with pytest.raises(ValueError, match="neighbour"):
        mls.shape_functions(x_eval, nodes, 1.1 * h, 2)
    with pytest.raises(ValueError, match="rho"):
        mls.shape_functions(x_eval, nodes, -1.0, 2)
    with pytest.raises(ValueError, match="rho"):
        mls.shape_functions(x_eval, nodes, np.ones(3), 2)
    with pytest.raises(ValueError, match="method"):
        mls.shape_functions(x_eval, nodes, 3 * h, 2, method="magic")
    with pytest.raises(ValueError, match="length"):
        mls.shape_functions(x_eval, nodes, 3 * h, 2, derivatives=((1, 0, 0),))
    with pytest.raises(ValueError, match="order"):
        mls.shape_functions(x_eval, nodes, 3 * h, 1, derivatives=((2, 0),))
    with pytest.raises(ValueError, match="x_eval"):
        mls.shape_functions(x_eval[:, :1], nodes, 3 * h, 2)
    # exact derivatives of the Kim–Kim window at a node: undefined (slope −j at r = 0)
    with pytest.raises(ValueError, match="differentiable"):
        mls.shape_functions(nodes[40:45], nodes, 3 * h, 2, method="exact")
    # collinear nodes: M singular for m = 1 in 2D
    line = np.column_stack([np.linspace(0, 1, 11), np.linspace(0, 1, 11)])
    with pytest.raises(ValueError, match="cond"):
        mls.shape_functions(np.array([[0.5, 0.5]]), line, 0.5, 1)


def test_reproduction_3d():
    rng = np.random.default_rng(2)
    nodes = jittered_lattice([0.0] * 3, [1.0] * 3, 1 / 7, rng, amplitude=0.3)
    x_eval = rng.uniform(0.3, 0.7, (10, 3))
    ops = mls.shape_functions(x_eval, nodes, 3.6 / 7, 2)
    assert len(ops) == 10  # every α with |α| ≤ 2 in 3D
    u = 1 + nodes[:, 0] * nodes[:, 2] - 2 * nodes[:, 1] ** 2
    assert np.abs(ops[(1, 0, 1)] @ u - 1).max() < 1e-10
    assert np.abs(ops[(0, 1, 0)] @ u + 4 * x_eval[:, 1]).max() < 1e-11
    assert (
        np.abs(ops[(0, 0, 0)] @ u - (1 + x_eval[:, 0] * x_eval[:, 2] - 2 * x_eval[:, 1] ** 2)).max()
        < 1e-12
    )


def test_node_weights_keep_reproduction():
    nodes, x_eval, h, rng = _cloud(2, 9, 10)
    w = rng.uniform(0.5, 2.0, len(nodes))
    u = nodes[:, 0] ** 2 - nodes[:, 0] * nodes[:, 1]
    for method, window in (("fast", None), ("exact", WendlandC2(2))):
        ops = mls.shape_functions(x_eval, nodes, 3 * h, 2, window, method=method, node_weights=w)
        assert np.abs(ops[(1, 0)] @ u - (2 * x_eval[:, 0] - x_eval[:, 1])).max() < 1e-11
        assert np.abs(ops[(1, 1)] @ u + 1).max() < 1e-9
    plain = mls.shape_functions(x_eval, nodes, 3 * h, 2)[(0, 0)]
    weighted = mls.shape_functions(x_eval, nodes, 3 * h, 2, node_weights=w)[(0, 0)]
    assert abs(plain - weighted).max() > 1e-3  # the weights do change Ψ (not just a no-op)


def _sympy_mls_1d(nodes, rho, order, x0_values, j=4):
    """MLS of section 3.1/4 by hand in sympy: Ψ, dΨ/dx, d²Ψ/dx² and the fast Ψ^[1], Ψ^[2].

    x stays strictly between the two middle nodes, so |x_I − x| is a polynomial there and
    every Ψ_I is a ratio of polynomials: Ψ_I = e₀ᵀ adj(M) P_I Φ_I / det M.
    """
    x = sympy.symbols("x", real=True)
    mid = (nodes[1] + nodes[2]) / 2
    dist = [(x - xi) if xi < mid else (xi - x) for xi in nodes]
    phi = [sympy.expand((1 - d / rho) ** j / rho) for d in dist]
    pvec = [sympy.Matrix([((xi - x) / rho) ** e for e in range(order + 1)]) for xi in nodes]
    m = sympy.zeros(order + 1, order + 1)
    for p, f in zip(pvec, phi):
        m += p * p.T * f
    m = m.applyfunc(sympy.expand)
    det = sympy.expand(m.det(method="berkowitz"))
    adj = m.adjugate(method="berkowitz").applyfunc(sympy.expand)
    out = {x0: ([], [], [], [], []) for x0 in x0_values}
    for p, f in zip(pvec, phi):
        num = (adj * p).applyfunc(lambda e, f=f: sympy.expand(e * f))  # det · M⁻¹ P Φ
        psi = num[0] / det
        d1, d2 = sympy.diff(psi, x), sympy.diff(psi, x, 2)
        for x0 in x0_values:
            v, g1, g2, f1, f2 = out[x0]
            v.append(float(psi.subs(x, x0)))
            g1.append(float(d1.subs(x, x0)))
            g2.append(float(d2.subs(x, x0)))
            f1.append(float((num[1] / det / rho).subs(x, x0)))
            f2.append(float((2 * num[2] / det / rho**2).subs(x, x0)))
    return out


def test_sympy_derivation_1d():
    """The library equals a symbolic MLS derivation (4 nodes, m = 2, Kim–Kim window) to round-off."""
    nodes_q = [sympy.Rational(0), sympy.Rational(3, 10), sympy.Rational(7, 10), sympy.Rational(1)]
    rho = sympy.Rational(6, 5)
    x0s = [sympy.Rational(2, 5), sympy.Rational(1, 2), sympy.Rational(13, 20)]
    ref = _sympy_mls_1d(nodes_q, rho, 2, x0s)
    nodes = np.array([float(v) for v in nodes_q])[:, None]
    xe = np.array([float(v) for v in x0s])[:, None]
    fast = mls.shape_functions(xe, nodes, float(rho), 2, KimKimWindow(1, 4))
    exact = mls.shape_functions(xe, nodes, float(rho), 2, KimKimWindow(1, 4), method="exact")
    for row, x0 in enumerate(x0s):
        value, d1, d2, fast1, fast2 = ref[x0]
        assert np.allclose(fast[(0,)].toarray()[row], value, rtol=0, atol=1e-13)
        assert np.allclose(exact[(0,)].toarray()[row], value, rtol=0, atol=1e-13)
        assert np.allclose(fast[(1,)].toarray()[row], fast1, rtol=0, atol=1e-12)
        assert np.allclose(fast[(2,)].toarray()[row], fast2, rtol=0, atol=1e-11)
        assert np.allclose(exact[(1,)].toarray()[row], d1, rtol=0, atol=1e-12)
        assert np.allclose(exact[(2,)].toarray()[row], d2, rtol=0, atol=1e-10)
        # the fast derivatives are *not* the derivatives of Ψ for 4 nodes and m = 2
        assert np.abs(np.array(fast1) - np.array(d1)).max() > 1e-3


def _trig(p):
    a, b = 2 * p[:, 0] + 1, 3 * p[:, 1] - 0.5
    return {
        (0, 0): np.sin(a) * np.cos(b),
        (1, 0): 2 * np.cos(a) * np.cos(b),
        (0, 1): -3 * np.sin(a) * np.sin(b),
        (2, 0): -4 * np.sin(a) * np.cos(b),
        (1, 1): -6 * np.cos(a) * np.sin(b),
        (0, 2): -9 * np.sin(a) * np.cos(b),
    }


def convergence_study(
    order, ns=(12, 17, 24, 34), n_eval=200, seed=3, window=None, methods=("fast", "exact")
):
    """RMS errors of fast and exact Ψ^[α] on sin·cos data, and their gap, on jittered lattices."""
    rng = np.random.default_rng(seed)
    xe = rng.uniform(0.3, 0.7, (n_eval, 2))
    ex = _trig(xe)
    alphas = mls.multi_indices(2, min(order, 2))
    hs, errs = [], {a: [] for a in alphas}
    for n in ns:
        h = 1.0 / n
        nodes = jittered_lattice([0, 0], [1, 1], h, np.random.default_rng(7), amplitude=0.3)
        u = _trig(nodes)[(0, 0)]
        w = window or WendlandC2(2)
        f = mls.shape_functions(xe, nodes, (order + 1.5) * h, order, w, alphas)
        e = (
            mls.shape_functions(xe, nodes, (order + 1.5) * h, order, w, alphas, "exact")
            if "exact" in methods
            else f
        )
        hs.append(h)
        for a in alphas:
            vf, ve = f[a] @ u, e[a] @ u
            errs[a].append((rms(vf - ex[a]), rms(ve - ex[a]), rms(vf - ve)))
    return np.array(hs), {a: np.array(v) for a, v in errs.items()}


@pytest.mark.parametrize("order", [2, 3])
def test_convergence_fast_and_exact(order):
    """Errors O(h^(m+1-|α|)) for both methods; their gap is of the same order (not smaller)."""
    hs, errs = convergence_study(order)
    caps = {2: (1e-4, 2e-2, 0.5), 3: (5e-5, 3e-4, 5e-2)}[order]  # finest RMS error per |α|
    for a, e in errs.items():
        theory = order + 1 - sum(a)
        for col, name in ((0, "fast"), (1, "exact")):
            rate = fit_rate(hs, e[:, col])
            # slack above theory: the jittered lattice keeps part of the lattice symmetry, whose
            # cancellations make some rates pre-asymptotically higher (up to +0.8 measured)
            assert theory - 0.25 <= rate <= theory + 0.8, (a, name, rate)
            assert e[-1, col] < caps[sum(a)], (a, name, e[-1, col])
        if sum(a) == 0:
            assert e[:, 2].max() < 1e-13  # Ψ^[0] is the same function in both methods
        else:
            assert abs(fit_rate(hs, e[:, 2]) - theory) <= 0.3, (a, fit_rate(hs, e[:, 2]))
    # the fast derivatives converge at the same rates with the merely continuous Kim–Kim window
    hs, errs = convergence_study(order, window=KimKimWindow(2, 4), methods=("fast",))
    for a, e in errs.items():
        rate = fit_rate(hs, e[:, 0])
        assert order + 1 - sum(a) - 0.25 <= rate <= order + 1 - sum(a) + 0.8, (a, rate)


def test_moment_matrix_semidefinite_and_unisolvence():
    """M = Vᵀ W V is symmetric positive SEMI-definite; definite iff the nodes are P_m-unisolvent."""
    rng = np.random.default_rng(4)
    x0 = np.array([[0.0, 0.0]])
    # generic cloud: definite
    cloud = rng.uniform(-0.6, 0.6, (12, 2))
    m, _ = mls.moment_matrices(x0, cloud, 1.0, 2)
    assert np.allclose(m, np.swapaxes(m, 1, 2))
    assert np.linalg.eigvalsh(m[0]).min() > 0
    # rank(M) = rank of the Vandermonde matrix of the neighbours, for every counterexample
    theta = rng.uniform(0, 2 * np.pi, 9)
    circle = 0.5 * np.column_stack(
        [np.cos(theta), np.sin(theta)]
    )  # x²+y²−1/4 vanishes: m = 2 fails
    t = rng.uniform(-0.7, 0.7, 9)
    line = np.column_stack([t, 0.3 * t + 0.05])  # collinear: m = 1 fails
    s1, s2 = rng.uniform(-0.6, 0.6, 5), rng.uniform(-0.6, 0.6, 5)
    two_lines = np.vstack(
        [np.column_stack([s1, 0.2 + 0 * s1]), np.column_stack([-0.1 + 0 * s2, s2])]
    )
    for pts, order in ((circle, 2), (line, 1), (two_lines, 2)):
        m, _ = mls.moment_matrices(x0, pts, 1.0, order)
        lam = np.linalg.eigvalsh(m[0])
        assert lam.min() > -1e-14 * lam.max()  # semi-definite
        assert lam.min() < 1e-12 * lam.max()  # but singular
        vander = mls.polynomial_basis(pts, order)
        assert np.linalg.matrix_rank(vander) < vander.shape[1]
        assert (
            np.isinf(mls.moment_condition(x0, pts, 1.0, order)[0])
            or mls.moment_condition(x0, pts, 1.0, order)[0] > 1e12
        )
        with pytest.raises(ValueError, match="unisolvent"):
            mls.shape_functions(x0, pts, 1.0, order)
    # a lattice edge node with rho = 1.9h: six neighbours (= k) on two rows, M singular
    grid = lattice([0, 0], [1, 1], 0.1)
    edge = np.array([[0.5, 0.0]])
    assert np.isinf(mls.moment_condition(edge, grid, 0.19, 2)[0])
    assert mls.shape_functions(edge, grid, 0.19, 1)[(0, 0)].nnz == 6  # fine for m = 1
    with pytest.raises(ValueError, match="point 0 at"):
        mls.shape_functions(edge, grid, 0.19, 2)
    # the same circle is fine for m = 1, and perturbing it off the conic restores m = 2
    assert mls.moment_condition(x0, circle, 1.0, 1)[0] < 1e3
    bumped = circle * (1 + 0.2 * rng.uniform(-1, 1, (9, 1)))
    assert mls.moment_condition(x0, bumped, 1.0, 2)[0] < 1e8


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), order=st.sampled_from([1, 2, 3]))
def test_moment_matrix_psd_random(seed, order):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, (rng.integers(1, 15), 2))
    m, _ = mls.moment_matrices(np.zeros((1, 2)), pts, 1.5, order)
    lam = np.linalg.eigvalsh(m[0])
    assert lam.min() >= -1e-13 * max(lam.max(), 1e-300)
    vander = mls.polynomial_basis(pts[np.linalg.norm(pts, axis=1) < 1.5] / 1.5, order)
    definite = lam.min() > 1e-9 * lam.max()
    if np.linalg.matrix_rank(vander, tol=1e-6) < vander.shape[1]:
        assert not definite


def _local_arrays(x, nodes, rho, order, window=None):
    """For one point x: neighbours, ξ_I = (x_I − x)/ρ, Φ_I and M⁻¹ (small dense teaching arrays)."""
    window = window or KimKimWindow(2, 4)
    d = nodes - x
    r = np.linalg.norm(d, axis=1)
    near = r < rho
    m, scale = mls.moment_matrices(x[None], nodes, rho, order, window)
    return near, d[near] / rho, window(r[near], rho), np.linalg.inv(m[0])


def test_shift_sign_of_fast_formula():
    """P((X_I − X)/ρ) gives +∂^α u; the opposite shift (X − X_I) gives (−1)^|α| ∂^α u."""
    nodes = jittered_lattice([0, 0], [1, 1], 0.1, np.random.default_rng(1), amplitude=0.3)
    x = np.array([0.52, 0.47])
    rho = 0.3
    near, xi, phi, minv = _local_arrays(x, nodes, rho, 2)
    u = 1 + 2 * nodes[near, 0] - nodes[near, 1] + nodes[near, 0] * nodes[near, 1]
    exps = mls.basis_exponents(2, 2)
    for flip, sign_odd in ((1.0, 1.0), (-1.0, -1.0)):
        p = mls.polynomial_basis(flip * xi, 2)
        minv_f = np.linalg.inv((p * phi[:, None]).T @ p)
        for c, a in enumerate(map(tuple, exps)):
            fac = math.prod(math.factorial(v) for v in a) / rho ** sum(a)
            psi = fac * (minv_f[c] @ (p * phi[:, None]).T)
            exact = {
                (0, 0): 1 + 2 * x[0] - x[1] + x[0] * x[1],
                (1, 0): 2 + x[1],
                (0, 1): -1 + x[0],
                (1, 1): 1.0,
                (2, 0): 0.0,
                (0, 2): 0.0,
            }[a]
            assert abs(psi @ u - (sign_odd ** sum(a)) * exact) < 1e-12


def test_printed_2d_vector_entries():
    """Section 4's 2D vector: the corrected entries reproduce, the printed entries 4–6 do not."""
    nodes = jittered_lattice([0, 0], [1, 1], 0.1, np.random.default_rng(2), amplitude=0.3)
    x = np.array([0.5, 0.5]) + 0.013
    rho = 0.31
    near, xi, phi, minv = _local_arrays(x, nodes, rho, 2)
    dx, dy = xi[:, 0] * rho, xi[:, 1] * rho
    corrected = np.stack(
        [np.ones_like(dx), dx / rho, dy / rho, dx**2 / rho**2, dx * dy / rho**2, dy**2 / rho**2]
    )
    printed = np.stack(
        [np.ones_like(dx), dx / rho, dy / rho, dx**2 / rho, rho / (dx * dy), rho / dy**2]
    )
    lhs_scale = np.array(
        [1, rho, rho, rho**2 / 2, rho**2, rho**2 / 2]
    )  # left-hand factors, as printed
    u = 0.3 + nodes[near, 0] ** 2 + 3 * nodes[near, 0] * nodes[near, 1] - nodes[near, 1] ** 2
    exact = np.array(
        [
            0.3 + x[0] ** 2 + 3 * x[0] * x[1] - x[1] ** 2,
            2 * x[0] + 3 * x[1],
            3 * x[0] - 2 * x[1],
            2.0,
            3.0,
            -2.0,
        ]
    )
    psi_ok = (minv @ (corrected * phi)) / lhs_scale[:, None]
    psi_bad = (minv @ (printed * phi)) / lhs_scale[:, None]
    assert np.abs(psi_ok @ u - exact).max() < 1e-11
    lib = mls.shape_functions(x[None], nodes, rho, 2)
    for c, a in enumerate(mls.multi_indices(2, 2)):
        assert np.abs(lib[a].toarray()[0, near] - psi_ok[c]).max() < 1e-9 * np.abs(psi_ok[c]).max()
    # M⁻¹ mixes all six entries, so the garbled entries 4–6 spoil every row, even 1–3
    bad = np.abs(psi_bad @ u - exact)
    assert np.all(bad > 1e-2), bad
    # each garbled entry alone is enough to break reproduction
    for c in (3, 4, 5):
        one = corrected.copy()
        one[c] = printed[c]
        assert np.abs((minv @ (one * phi)) / lhs_scale[:, None] @ u - exact).max() > 1e-2


def test_figure1_symmetries():
    """Figure 1 panels: the central node's Ψ^[α] on a square lattice has the parity of ∂^α."""
    h = 0.1
    nodes = lattice([-0.5, -0.5], [0.5, 0.5], h)
    centre = int(np.argmin(np.linalg.norm(nodes, axis=1)))
    g = np.linspace(-0.33, 0.33, 23)
    gx, gy = np.meshgrid(g, g, indexing="ij")
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    ops = mls.shape_functions(pts, nodes, 3.2 * h, 2, KimKimWindow(2, 4))
    for a, op in ops.items():
        f = op[:, centre].toarray().reshape(gx.shape)
        assert np.allclose(f[::-1, :], (-1) ** a[0] * f, atol=1e-12 * np.abs(f).max())
        assert np.allclose(f[:, ::-1], (-1) ** a[1] * f, atol=1e-12 * np.abs(f).max())
        if a in ((1, 0), (2, 0)):
            b = (a[1], a[0])
            fb = ops[b][:, centre].toarray().reshape(gx.shape)
            assert np.allclose(f.T, fb, atol=1e-12 * np.abs(f).max())
    psi0 = ops[(0, 0)][:, centre].toarray().reshape(gx.shape)
    assert psi0[11, 11] == psi0.max() and 0.2 < psi0.max() < 1.0  # peak at the node, no Kronecker δ


def test_basis_exponents_and_size():
    """k = (n+m)!/(n! m!) monomials, in the paper's order (1, x, y, x², xy, y²) for n = m = 2."""
    assert [tuple(e) for e in mls.basis_exponents(2, 2)] == [
        (0, 0),
        (1, 0),
        (0, 1),
        (2, 0),
        (1, 1),
        (0, 2),
    ]
    for dim in (1, 2, 3):
        for order in range(5):
            exps = mls.basis_exponents(dim, order)
            assert (
                len(exps)
                == mls.basis_size(dim, order)
                == math.factorial(dim + order) // (math.factorial(dim) * math.factorial(order))
            )
            assert len({tuple(e) for e in exps}) == len(exps) and exps.sum(axis=1).max() == order
            assert np.all(np.diff(exps.sum(axis=1)) >= 0)  # graded
    xi = np.array([[2.0, 3.0]])
    assert np.allclose(mls.polynomial_basis(xi, 2), [[1, 2, 3, 4, 6, 9]])


def test_printed_moment_matrix_is_rank_one():
    """Eq. (16) as printed evaluates P at the free x, not at x_I: M = P Pᵀ ΣΦ is singular for k > 1."""
    rng = np.random.default_rng(5)
    nodes = rng.uniform(-1, 1, (30, 2))
    xbar, x = np.zeros(2), np.array([0.2, -0.1])
    phi = KimKimWindow(2, 4)(np.linalg.norm(nodes - xbar, axis=1), 1.5)
    p_free = mls.polynomial_basis(((x - xbar) / 1.5)[None], 2)[0]
    m_printed = np.outer(p_free, p_free) * phi.sum()
    assert np.linalg.matrix_rank(m_printed) == 1
    p_nodes = mls.polynomial_basis((nodes - xbar) / 1.5, 2)
    m_right = (p_nodes * phi[:, None]).T @ p_nodes
    assert np.linalg.matrix_rank(m_right) == 6
    lib, _ = mls.moment_matrices(xbar[None], nodes, 1.5, 2)
    assert np.allclose(lib[0], m_right, rtol=1e-13, atol=1e-15)


def test_exact_at_nodes_with_smooth_window_is_continuous():
    """At r = 0 a C¹ window has ∇Φ = 0 and Hessian f''(0)·I: the exact operators are continuous there."""
    nodes, _, h, rng = _cloud(2, 13, 10)
    at = nodes[(np.abs(nodes - 0.5) < 0.2).all(axis=1)][:6]
    w = WendlandC2(2)
    on = mls.shape_functions(at, nodes, 3 * h, 2, w, method="exact")
    off = mls.shape_functions(at + 1e-7, nodes, 3 * h, 2, w, method="exact")
    for a in on:
        assert abs(on[a] - off[a]).max() < 1e-4 * abs(on[a]).max(), a
    u = nodes[:, 0] ** 2 + nodes[:, 1]
    assert np.abs(on[(2, 0)] @ u - 2).max() < 1e-9 and np.abs(on[(0, 1)] @ u - 1).max() < 1e-11


# ---------------------------------------------------------------------------------------------
# the stable solve: accuracy governed by κ₂(√W P), not by κ₂(M) = κ₂(√W P)²
# ---------------------------------------------------------------------------------------------
def _weighted_basis(x, nodes, rho, order, window):
    """Dense √W P D of one point (neighbours × monomials, unit columns), for reference SVDs."""
    d = nodes - x
    r = np.linalg.norm(d, axis=1)
    near = r < window.support * rho
    a = np.sqrt(window(r[near], rho))[:, None] * mls.polynomial_basis(d[near] / rho, order)
    return a / np.linalg.norm(a, axis=0)


def _near_circle(eps):
    rng = np.random.default_rng(4)
    theta = rng.uniform(0, 2 * np.pi, 9)
    bump = rng.uniform(-1, 1, (9, 1))
    return 0.5 * np.column_stack([np.cos(theta), np.sin(theta)]) * (1 + eps * bump)


def test_lsq_condition_is_the_svd_condition_of_the_scaled_weighted_basis():
    """lsq_condition = σ_max/σ_min of √W P D from a dense SVD, and its square is cond₂(D M D)."""
    window = WendlandC2(2)
    x0 = np.array([[0.02, -0.01]])
    for eps in (1e-4, 1e-2, 0.3):
        nodes = _near_circle(eps)
        sv = np.linalg.svd(_weighted_basis(x0[0], nodes, 1.0, 2, window), compute_uv=False)
        kappa = mls.lsq_condition(x0, nodes, 1.0, 2, window)[0]
        assert abs(kappa / (sv[0] / sv[-1]) - 1) < 1e-8, eps
        m, _ = mls.moment_matrices(x0, nodes, 1.0, 2, window)
        dm = m[0] / np.sqrt(np.outer(np.diag(m[0]), np.diag(m[0])))
        lam = np.linalg.eigvalsh(dm)
        assert abs(kappa**2 / (lam[-1] / lam[0]) - 1) < 1e-4 + 1e-15 * kappa**2, eps
    # the cheap bound returned by shape_functions: κ₂ ≤ κ_F ≤ k κ₂
    nodes, x_eval, h, _ = _cloud(2, 3, 10)
    _, info = mls.shape_functions(x_eval, nodes, 3 * h, 2, window, return_info=True)
    kappa = mls.lsq_condition(x_eval, nodes, 3 * h, 2, window)
    assert np.all(kappa <= info["lsq_cond"] * (1 + 1e-12))
    assert np.all(info["lsq_cond"] <= 6 * kappa) and np.allclose(
        info["cond"], info["lsq_cond"] ** 2
    )
    # degenerate (exactly on the conic): inf or of order 1/ε, never an exception
    assert mls.lsq_condition(x0, _near_circle(0.0), 1.0, 2, window)[0] > 1e12


def test_reproduction_error_grows_like_eps_kappa_not_kappa_squared():
    """Nodes approaching a conic (m = 2): the reproduction error of the fast and the exact
    operators stays within a small multiple of ε κ₂(√W P D); the normal equations M⁻¹ would
    give ε κ₂² (about 5e-7 and 1e2 at κ = 3e4, measured before the stable solve)."""
    window = WendlandC2(2)
    x0 = np.array([[0.02, -0.01]])

    def u(p):
        return 1 + 2 * p[:, 0] - p[:, 1] + 3 * p[:, 0] ** 2 - p[:, 0] * p[:, 1] + 0.5 * p[:, 1] ** 2

    x, y = x0[0]
    du = {
        (0, 0): u(x0)[0],
        (1, 0): 2 + 6 * x - y,
        (0, 1): -1 - x + y,
        (2, 0): 6.0,
        (1, 1): -1.0,
        (0, 2): 1.0,
    }
    kappas, errors = [], {"fast": [], "exact": []}
    for eps in (1e-5, 1e-4, 1e-3, 1e-2):
        nodes = _near_circle(eps)
        kappa = mls.lsq_condition(x0, nodes, 1.0, 2, window)[0]
        kappas.append(kappa)
        for method, errs in errors.items():
            ops = mls.shape_functions(x0, nodes, 1.0, 2, window, method=method)
            errs.append(max(abs((ops[a] @ u(nodes))[0] - v) for a, v in du.items()))
    eps_mach = np.finfo(float).eps
    assert max(kappas) > 1e5  # the scan reaches stencils the normal equations cannot handle
    assert np.all(np.array(errors["fast"]) < 30 * eps_mach * np.array(kappas)), errors
    assert np.all(np.array(errors["exact"]) < 1e3 * eps_mach * np.array(kappas)), errors
    for method, errs in errors.items():
        assert fit_rate(np.array(kappas), np.array(errs)) < 1.4, (method, errs)


@pytest.mark.parametrize("method", ["exact", "fast"])
def test_derivatives_annihilate_constants_near_two_faces_3d(method):
    """3D, m = 3, targets within two spacings of two faces of a 60³ lattice of [−1, 1]³: the
    gradient and Hessian of u = 1 vanish to round-off (the normal-equations solve gave
    1.7e-11 for the exact gradient here), and a cubic is reproduced with its derivatives."""
    g = np.linspace(-1, 1, 60)
    h = g[1] - g[0]
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    rng = np.random.default_rng(0)
    n = 8
    x_eval = np.column_stack(
        [rng.uniform(-1 + 0.2 * h, -1 + 2 * h, (n, 2)), rng.uniform(-0.5, 0.5, n)]
    )
    rho = 3.6 * h
    window = WendlandC2(3)
    alphas = mls.multi_indices(3, 2)
    ops = mls.shape_functions(x_eval, grid, rho, 3, window, alphas, method=method)
    for a in alphas[1:]:
        row_sums = np.abs(np.asarray(ops[a].sum(axis=1)).ravel()) * rho ** sum(a)
        assert row_sums.max() < 1e-11, (a, row_sums.max())
    u = grid[:, 0] ** 3 - 2 * grid[:, 0] * grid[:, 1] * grid[:, 2] + grid[:, 2] ** 2
    xs, ys, zs = x_eval.T
    exact = {
        (0, 0, 0): xs**3 - 2 * xs * ys * zs + zs**2,
        (1, 0, 0): 3 * xs**2 - 2 * ys * zs,
        (0, 0, 1): -2 * xs * ys + 2 * zs,
        (2, 0, 0): 6 * xs,
        (1, 1, 0): -2 * zs,
        (0, 0, 2): 2 + 0 * xs,
    }
    for a, v in exact.items():
        assert np.abs(ops[a] @ u - v).max() < 1e-10 * rho ** -sum(a), a


def test_refusal_names_point_and_lsq_condition():
    """The refusal gives the point, its coordinates and κ₂(√W P D) = lsq_condition; raising
    cond_max past κ² accepts the same stencil."""
    window = WendlandC2(2)
    x_eval = np.array([[3.0, 3.0], [0.02, -0.01]])
    cluster = 3.0 + np.random.default_rng(5).uniform(-0.6, 0.6, (12, 2))  # seen only by point 0
    nodes = np.vstack([_near_circle(1e-6), cluster])
    kappa = mls.lsq_condition(x_eval, nodes, 1.0, 2, window)
    assert kappa[0] < 1e3 and 1e6 < kappa[1] < 1e8
    with pytest.raises(
        ValueError,
        match=r"point 1 at \[0.02, -0.01\] with cond2\(√W P\) = "
        + f"{kappa[1]:.3e}".replace("+", r"\+"),
    ):
        mls.shape_functions(x_eval, nodes, 1.0, 2, window)
    ops = mls.shape_functions(x_eval, nodes, 1.0, 2, window, cond_max=1e16)
    assert np.isclose(ops[(0, 0)].sum(axis=1), 1.0, atol=1e-9).all()


@pytest.mark.parametrize("dim, order", [(1, 3), (2, 2), (2, 4), (3, 2)])
def test_blocked_fast_solve_equals_the_per_pair_solve(dim, order, monkeypatch):
    """The block-by-block solve gives the per-pair factorisation's Ψ^[α] and κ_F bound, with
    per-node radii (mixed neighbour counts), node weights and blocks cut inside a group."""
    rng = np.random.default_rng(dim + order)
    nodes = rng.random((300, dim))
    x_eval = rng.random((120, dim))
    rho = mls.knn_support(nodes, order, x_eval=x_eval, factor=1.3 + 0.4 * rng.random())
    weights = 0.5 + rng.random(300)
    monkeypatch.setattr(mls, "BLOCK_PAIRS", 64)
    ctx = mls._prepare(x_eval, nodes, rho, order, None, node_weights=weights, fill_basis=False)
    alphas = mls._check_derivatives(mls.DEFAULT_DERIVATIVES, dim, order, "fast")
    vals, cond = mls._fast_blocked(ctx, alphas)
    assert len(np.unique(ctx.counts)) > 3
    factor = mls._factorise(mls._fill_basis(ctx))
    per_pair = mls._fast_per_pair(ctx, alphas, factor)
    for a, v in zip(alphas, vals):
        ref = per_pair[a].data
        assert np.abs(v - ref).max() <= 1e-10 * np.abs(ref).max(), a
    np.testing.assert_allclose(cond, factor.cond, rtol=1e-8)


def knn_rule_by_brute_force(nodes, x_eval, k, tie=1e-12):
    """knn_support's reach from dense distance matrices: max(d_k(x_J), max{|x_J − x_i| :
    |x_J − x_i| ≤ (1 + tie) d_k(x_i)}) per node J."""

    def distances(a, b):
        return np.sqrt(np.sum((b[None, :, :] - a[:, None, :]) ** 2, axis=2))

    reach = np.sort(distances(nodes, nodes), axis=1)[:, k - 1]
    pts = nodes if x_eval is None else x_eval
    d = distances(pts, nodes)
    inside = d <= (1 + tie) * np.sort(d, axis=1)[:, k - 1 : k]
    return np.maximum(reach, np.max(np.where(inside, d, 0.0), axis=0))


@pytest.mark.parametrize("layout", ["random", "lattice", "line in 2D", "3D", "3D lattice"])
def test_knn_support_is_its_documented_rule(layout):
    """ρ is the documented rule, computed here from dense distance matrices: on lattices every
    node tied at the k-th distance counts, whichever of them a tree query would return."""
    rng = np.random.default_rng(11)
    g3 = np.linspace(0.0, 1.0, 6)
    nodes = {
        "random": rng.random((500, 2)),
        "lattice": nodes_lattice_2d(20),
        "line in 2D": np.c_[rng.random(60), np.zeros(60)],
        "3D": rng.random((300, 3)),
        "3D lattice": np.stack(np.meshgrid(g3, g3, g3), -1).reshape(-1, 3),
    }[layout]
    x_eval = rng.random((90, nodes.shape[1]))
    for x in (None, x_eval):
        k = 6 if nodes.shape[1] == 2 else 11
        want = knn_rule_by_brute_force(nodes, x, k)
        got = mls.knn_support(nodes, 1 if layout == "line in 2D" else 2, x_eval=x, neighbours=k)
        np.testing.assert_allclose(got, 1.5 * want, rtol=4e-16, atol=0)
    if layout == "lattice":
        # the tie rule at work: a tree query's k nearest (one choice among the ties) give
        # smaller radii at some lattice nodes than the rule, never larger ones
        # (k = 7: an edge node's 7th nearest is one of three nodes 2Δx away)
        dist, idx = cKDTree(nodes).query(nodes, k=7)
        tree_reach = dist[:, -1].copy()
        np.maximum.at(tree_reach, idx.ravel(), dist.ravel())
        rule = knn_rule_by_brute_force(nodes, None, 7)
        np.testing.assert_allclose(mls.knn_support(nodes, 2, neighbours=7), 1.5 * rule, rtol=4e-16)
        assert np.all(tree_reach <= rule * (1 + 1e-15)) and np.any(tree_reach < rule * (1 - 1e-3))


def nodes_lattice_2d(n):
    g = np.linspace(0.0, 1.0, n)
    return np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)


def test_knn_support_gives_every_point_its_k_nearest_nodes():
    """knn_support: each evaluation point sees (at least) its k nearest nodes, strictly inside."""
    rng = np.random.default_rng(3)
    nodes = rng.random((400, 2)) ** 2  # graded towards a corner
    x_eval = rng.random((150, 2))
    for x, k in ((None, 7), (x_eval, 10)):
        rho = mls.knn_support(nodes, 2, x_eval=x, neighbours=k, factor=1.01)
        pts = nodes if x is None else x
        ops, info = mls.shape_functions(pts, nodes, rho, 2, return_info=True)
        assert info["pairs"].counts().min() >= k
        _, near = cKDTree(nodes).query(pts, k=k)
        seen = set(zip(info["pairs"].i.tolist(), info["pairs"].j.tolist()))
        assert all((i, int(j)) in seen for i, row in enumerate(near) for j in row)
    ops = mls.shape_functions(nodes, nodes, mls.knn_support(nodes, 2), 2)
    u = 1 + nodes[:, 0] - 2 * nodes[:, 1] ** 2
    np.testing.assert_allclose(ops[(0, 2)] @ u, -4.0, atol=1e-8)
    with pytest.raises(ValueError, match="neighbours"):
        mls.knn_support(nodes, 2, neighbours=5)
    with pytest.raises(ValueError, match="factor"):
        mls.knn_support(nodes, 2, factor=1.0)
    with pytest.raises(TypeError, match="neighbours"):
        mls.knn_support(nodes, 2, neighbours=7.5)


@pytest.mark.parametrize("compiled_loops", [False, True])
def test_combine_is_the_weighted_sum_of_the_operators(compiled_loops):
    """``mls.combine`` forms Σ w_α D[α] on the shared pattern: equal to the sparse sum, on the
    compiled path and on NumPy's, and for operators of two calls (different patterns)."""
    from meshfree_lab import compiled

    if compiled_loops and not compiled.available():
        pytest.skip("numba is not installed")
    x = np.random.default_rng(3).random((400, 2))
    rho = mls.knn_support(x, 2)
    old = compiled.set_enabled(compiled_loops)
    try:
        ops = mls.shape_functions(x, x, rho, order=2, method="fast")
    finally:
        compiled.set_enabled(old)
    lap = mls.combine(ops, {(2, 0): 1, (0, 2): 1})
    ref = ops[(2, 0)] + ops[(0, 2)]
    assert lap.shape == ref.shape and lap.has_sorted_indices
    assert abs(lap - ref).max() == 0.0
    mixed = mls.combine(ops, {(0, 0): 2.0, (1, 0): -0.5})
    assert abs(mixed - (2.0 * ops[(0, 0)] - 0.5 * ops[(1, 0)])).max() == 0.0
    # a quadratic's Laplacian is reproduced
    u = x[:, 0] ** 2 + 3 * x[:, 1] ** 2
    np.testing.assert_allclose(lap @ u, 8.0, rtol=1e-8)
    # operators of another call (wider supports, another pattern) are added as sparse matrices
    other = mls.shape_functions(x, x, 1.3 * rho, order=2, derivatives=((0, 2),), method="fast")
    both = mls.combine({(2, 0): ops[(2, 0)], (0, 2): other[(0, 2)]}, {(2, 0): 1, (0, 2): 1})
    assert abs(both - (ops[(2, 0)] + other[(0, 2)])).max() < 1e-12 * abs(ref).max()


def test_combine_names_what_is_wrong():
    x = np.random.default_rng(4).random((60, 2))
    ops = mls.shape_functions(x, x, mls.knn_support(x, 1), order=1, method="fast")
    with pytest.raises(ValueError, match=r"\(2, 0\).*derivatives"):
        mls.combine(ops, {(2, 0): 1.0})
    with pytest.raises(ValueError, match="non-empty dict"):
        mls.combine(ops, {})
    with pytest.raises(ValueError, match=r"weights\[\(1, 0\)\]"):
        mls.combine(ops, {(1, 0): np.nan})
    with pytest.raises(TypeError, match="sparse matrix"):
        mls.combine({(1, 0): np.eye(3)}, {(1, 0): 1.0})
    small = mls.shape_functions(x[:10], x, mls.knn_support(x, 1), order=1, method="fast")
    with pytest.raises(ValueError, match="differ in shape"):
        mls.combine({(0, 0): ops[(0, 0)], (1, 0): small[(1, 0)]}, {(0, 0): 1, (1, 0): 1})
