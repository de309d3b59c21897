"""Tests of meshfree_lab.mls: MLS shape functions, Kim–Kim fast derivatives, RK form (sections 3.1, 4)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from meshfree_lab import mls
from meshfree_lab.kernels import CubicSpline, KimKimWindow, QuarticSpline, WendlandC2
from meshfree_lab.nodes import jittered_lattice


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
        (1, 1): (psi(x_eval + ex + ey) - psi(x_eval + ex - ey) - psi(x_eval - ex + ey)
                 + psi(x_eval - ex - ey)) / (4 * e * e),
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
