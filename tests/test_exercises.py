"""Exercise checkers accept right answers, reject typical wrong ones with the right feedback,
and every exercise in the book has the task → answer → solution → check layout."""

import json
import math
from pathlib import Path

import pytest

from meshfree_lab import exercises as ex
from meshfree_lab.exercises import ExerciseError

BOOK = Path(__file__).resolve().parents[1] / "book"


def test_kernel_constant_feedback():
    assert ex.check_kernel_constant("quartic", 2, 5 / math.pi)
    assert ex.check_kernel_constant("quartic", 2, ...) is False
    with pytest.raises(ExerciseError, match="polar coordinates, with the factor 2πr"):
        ex.check_kernel_constant("quartic", 2, 1 / (2 * math.pi * 0.4))  # integrated f dq only
    with pytest.raises(ExerciseError, match="surface of the unit sphere"):
        ex.check_kernel_constant("quartic", 2, 10.0)  # 1 / ∫ f q dq, no 2π
    with pytest.raises(ExerciseError, match="1D constant"):
        ex.check_kernel_constant("quartic", 2, 5 / 4)
    with pytest.raises(ExerciseError, match="both sides"):
        ex.check_kernel_constant("cubic", 1, 4 / 3)
    with pytest.raises(ExerciseError, match="number"):
        ex.check_kernel_constant("cubic", 1, "two thirds")


def test_smoothness_feedback():
    assert ex.check_smoothness_class("kimkim", 0)
    assert ex.check_smoothness_class("gaussian", "inf")
    with pytest.raises(ExerciseError, match="kink"):
        ex.check_smoothness_class("kimkim", 3)
    with pytest.raises(ExerciseError, match="third derivative"):
        ex.check_smoothness_class("cubic", 3)
    with pytest.raises(ExerciseError, match="one-sided"):
        ex.check_smoothness_class("quartic", 1)


def test_rate_feedback():
    h = [0.2, 0.1, 0.05]
    assert ex.check_estimate_rate(2.01)
    assert ex.check_estimate_rate(2.0, [4e-2, 1e-2, 2.5e-3], h)
    with pytest.raises(ExerciseError, match="one-sided"):
        ex.check_estimate_rate(1.02)
    with pytest.raises(ExerciseError, match="f'' = 0"):
        ex.check_estimate_rate(4.0)
    with pytest.raises(ExerciseError, match="log"):
        ex.check_estimate_rate(0.5, [4e-2, 1e-2, 2.5e-3], h)


def _cells(path):
    return json.loads(path.read_text(encoding="utf-8"))["cells"]


@pytest.mark.parametrize("path", sorted(BOOK.glob("*.ipynb")), ids=lambda p: p.name)
def test_every_exercise_has_answer_solution_and_check(path):
    cells = _cells(path)
    for k, c in enumerate(cells):
        src = "".join(c["source"])
        if c["cell_type"] == "code" and "exercises.check_" in src:
            sol = cells[k - 1]
            assert "solution" in sol["metadata"].get("tags", []), f"{path.name}: cell {k - 1} must be the solution"
            answer = "".join(cells[k - 2]["source"])
            assert "..." in answer, f"{path.name}: cell {k - 2} must be the student's answer cell with ..."
        if "solution" in c["metadata"].get("tags", []):
            assert "exercises.check_" in "".join(cells[k + 1]["source"]), (
                f"{path.name}: the solution in cell {k} must be followed by its check")


# ---------------------------------------------------------------- chapters 2, 3, 6, 7

def _raises(match, fn, *args):
    with pytest.raises(ExerciseError, match=match):
        fn(*args)


def test_gradient_sign_feedback():
    import numpy as np

    from meshfree_lab.kernels import CubicSpline

    k, x = CubicSpline(1), np.array([-0.2, -0.1, 0.0, 0.1, 0.2])
    grad = k.gradient((0.0 - x)[:, None], 0.1)[:, 0]
    right = float(np.sum(0.1 * x * grad))
    assert math.isclose(right, 1.0, rel_tol=1e-12)       # h/Δx = 1: the lattice sum is exact
    assert ex.check_gradient_sign(right)
    assert ex.check_gradient_sign(...) is False
    _raises("printed minus sign", ex.check_gradient_sign, -right)
    _raises("volumes", ex.check_gradient_sign, right / 0.1)
    _raises("direction", ex.check_gradient_sign, float(np.sum(0.1 * x * k.dr(np.abs(x), 0.1))))


def test_summation_density_feedback():
    import numpy as np

    from meshfree_lab.kernels import CubicSpline

    rng = np.random.default_rng(4)
    x, m, h = rng.random((15, 2)) * 0.3, 0.01 * (1 + rng.random(15)), 0.08
    k = CubicSpline(2)
    r = np.linalg.norm(x[:, None] - x[None], axis=2)      # 15 x 15: a small teaching set
    right = (m[None] * k(r, h)).sum(1)
    assert ex.check_summation_density(right, x, m, h)
    assert ex.check_summation_density(..., x, m, h) is False
    _raises("self term", ex.check_summation_density, right - m * k(0.0, h), x, m, h)
    _raises("normalised", ex.check_summation_density, (m[None] * k.profile(r / h)).sum(1), x, m, h)
    _raises("reaches 2h", ex.check_summation_density, (m[None] * k(r, h) * (r < h)).sum(1), x, m, h)
    _raises("1D kernel", ex.check_summation_density, (m[None] * CubicSpline(1)(r, h)).sum(1), x, m, h)
    _raises("15 entries", ex.check_summation_density, right[:-1], x, m, h)


def test_random_truncation_rate_feedback():
    assert ex.check_random_truncation_rate(-0.5, 1.0)
    assert ex.check_random_truncation_rate(..., 1.0) is False
    _raises("1D relation", ex.check_random_truncation_rate, -0.5, 0.5)
    _raises("low-discrepancy", ex.check_random_truncation_rate, -1.0, 1.0)
    _raises("regime B", ex.check_random_truncation_rate, 0.0, 1.0)
    _raises("square root", ex.check_random_truncation_rate, -0.5, 2.0)


def test_pair_momentum_feedback():
    import numpy as np

    from meshfree_lab.kernels import CubicSpline

    d = ex.PAIR_31
    k = CubicSpline(1)
    gi = float(k.gradient(np.array([d["x"][0] - d["x"][1]]), d["h"])[0])
    c = d["p"][0] / d["rho"][0] ** 2 + d["p"][1] / d["rho"][1] ** 2
    ai, aj = -d["m"][1] * c * gi, d["m"][0] * c * gi
    assert ex.check_pair_momentum(ai, aj)
    assert math.isclose(d["m"][0] * ai + d["m"][1] * aj, 0.0, abs_tol=1e-15)
    assert ex.check_pair_momentum(ai, ...) is False
    _raises("∇_j W_ji = −∇_i W_ij", ex.check_pair_momentum, ai, -aj)
    _raises("APART", ex.check_pair_momentum, -ai, -aj)
    _raises("mass of the OTHER", ex.check_pair_momentum, -d["m"][0] * c * gi, d["m"][1] * c * gi)
    _raises("symmetric pressure term", ex.check_pair_momentum,
            -d["m"][1] * 2 * d["p"][0] / d["rho"][0] ** 2 * gi, d["m"][0] * 2 * d["p"][1] / d["rho"][1] ** 2 * gi)


def _pi(v, eps=0.01, switch=True):
    d = ex.PAIR_32
    xij, vij, hb = d["x"][0] - d["x"][1], v[0] - v[1], d["h"]
    if switch and vij * xij >= 0:
        return 0.0
    mu = hb * vij * xij / (xij**2 + eps * hb**2)
    return (-d["alpha"] * 0.5 * sum(d["c"]) * mu + d["beta"] * mu**2) / (0.5 * sum(d["rho"]))


def test_monaghan_viscosity_feedback():
    d = ex.PAIR_32
    right = _pi(d["v_approach"])
    assert right > 0
    assert ex.check_monaghan_viscosity(right, _pi(d["v_recede"]))
    assert ex.check_monaghan_viscosity(..., 0.0) is False
    _raises("only on approaching", ex.check_monaghan_viscosity, right, _pi(d["v_recede"], switch=False))
    _raises("sign of μ", ex.check_monaghan_viscosity, _pi(d["v_recede"], switch=False), 0.0)  # μ with the wrong sign
    _raises("regulariser", ex.check_monaghan_viscosity, _pi(d["v_approach"], eps=0.0), 0.0)


def test_star_state_feedback():
    from meshfree_lab.sph import riemann

    d = ex.RIEMANN_33
    p = riemann.star_state(d["left"], d["right"]).p
    assert 0.6 < p < 0.61
    assert ex.check_star_state(p, "shock", "rarefaction")
    assert ex.check_star_state(..., "shock", "rarefaction") is False
    _raises("Sod", ex.check_star_state, 0.30313, "shock", "rarefaction")
    _raises("γ = 5/3", ex.check_star_state, riemann.star_state(d["left"], d["right"], 5 / 3).p, "shock", "rarefaction")
    _raises("left wave is a shock", ex.check_star_state, p, "rarefaction", "rarefaction")
    _raises("mean of the two pressures", ex.check_star_state, 0.55, "shock", "rarefaction")


@pytest.fixture(scope="module")
def square():
    import numpy as np

    from meshfree_lab import nodes as N
    from meshfree_lab.mls import shape_functions

    ns = N.box((0, 0), (1, 1), 0.1, interior="jittered", rng=1)
    i = int(np.argmin(np.linalg.norm(ns.points - 0.5, axis=1)))
    k = int(np.argmin(np.linalg.norm(ns.points - [1.0, 0.5], axis=1)))
    D = shape_functions(ns.points, ns.points, 3 * ns.spacing, order=2)
    return ns, i, k, D


def test_interior_row_feedback(square):
    ns, i, _, D = square
    row = -(D[2, 0] + D[0, 2])[i]
    assert ex.check_interior_row(row, ns, i)
    assert ex.check_interior_row(row.toarray().ravel(), ns, i)
    assert ex.check_interior_row(..., ns, i) is False
    _raises("the sign", ex.check_interior_row, -row, ns, i)
    _raises("Ψ\\^\\[0,0\\]", ex.check_interior_row, D[0, 0][i], ns, i)
    _raises("both Ψ", ex.check_interior_row, -D[0, 2][i], ns, i)
    _raises("scaled by ρ²", ex.check_interior_row, (3 * ns.spacing) ** 2 * row, ns, i)
    with pytest.raises(ValueError, match="boundary node"):
        ex.check_interior_row(row, ns, 0)


def test_neumann_row_feedback(square):
    ns, _, k, D = square
    assert ns.labels[k] == "right"
    row = ns.normals[k, 0] * D[1, 0][k] + ns.normals[k, 1] * D[0, 1][k]
    assert ex.check_neumann_row(row, ns, k)
    _raises("INWARD", ex.check_neumann_row, -row, ns, k)
    _raises("tangential", ex.check_neumann_row, D[0, 1][k], ns, k)
    _raises("Dirichlet row", ex.check_neumann_row, D[0, 0][k], ns, k)


def test_support_threshold_feedback():
    import numpy as np

    from meshfree_lab import nodes as N
    from meshfree_lab.mls import moment_condition

    # the library agrees with the counting argument: singular just below 2Δx, regular just above
    ns = N.box((0, 0), (1, 1), 0.1)
    k = int(np.argmin(np.linalg.norm(ns.points - [0.5, 0.0], axis=1)))
    below, above = (moment_condition(ns.points[k:k + 1], ns.points, rho)[0] for rho in (0.195, 0.21))
    assert below > 1e15 and above < 1e8
    assert ex.support_threshold((0.5, 0.0)) == 2.0
    assert math.isclose(ex.support_threshold((0.5, 0.5)), math.sqrt(2))
    assert ex.check_support_threshold(2.0) and ex.check_support_threshold(2.01)
    assert ex.check_support_threshold(...) is False
    _raises("two lines", ex.check_support_threshold, math.sqrt(2))
    _raises("only 4 nodes", ex.check_support_threshold, 1.0)
    _raises("default", ex.check_support_threshold, 3.0)


def test_duct_feedback():
    assert ex.check_obstacle_speedup(2.59)
    assert ex.check_obstacle_speedup(...) is False
    _raises("unbounded", ex.check_obstacle_speedup, 2.0)
    _raises("inflow speed", ex.check_obstacle_speedup, 1.0)
    _raises("the sign", ex.check_obstacle_speedup, -2.59)
    assert ex.check_gap_mean(2.0)
    _raises("PEAK", ex.check_gap_mean, 2.58)
    _raises("width 0.5, not 1", ex.check_gap_mean, 1.0)
    _raises("not 0.25", ex.check_gap_mean, 4.0)


# ---------------------------------------------------------------- chapter 5

def test_basis_size_feedback():
    assert ex.check_basis_size(10, 3, 2) and ex.check_basis_size(6, 2, 2)
    assert ex.check_basis_size(..., 3, 2) is False
    _raises("tensor-product", ex.check_basis_size, 27, 3, 2)        # (m+1)^n
    _raises("ONE variable", ex.check_basis_size, 3, 3, 2)            # m+1
    _raises("constant monomial", ex.check_basis_size, 9, 3, 2)       # forgot the 1
    _raises("mixed monomials", ex.check_basis_size, 7, 3, 2)         # pure powers only
    _raises("EXACTLY m", ex.check_basis_size, 6, 3, 2)               # degree-2 monomials only


@pytest.fixture(scope="module")
def cloud():
    import numpy as np

    from meshfree_lab.nodes import uniform_random

    nodes = uniform_random(80, [0, 0], [1, 1], np.random.default_rng(5))
    x_test = np.random.default_rng(6).uniform(0.05, 0.95, (200, 2))
    return nodes, x_test, 0.3


def test_linear_reproduction_feedback(cloud):
    import numpy as np

    from meshfree_lab.mls import shape_functions

    nodes, x_test, rho = cloud
    f = lambda p: 2 + 3 * p[:, 0] - p[:, 1]  # noqa: E731
    approx = {m: shape_functions(x_test, nodes, rho, m)[0, 0] @ f(nodes) for m in (0, 1, 2)}
    err = {m: float(np.abs(a - f(x_test)).max()) for m, a in approx.items()}
    assert err[1] < 1e-12 and err[0] > 1e-2
    assert ex.check_linear_reproduction(err[1], approx[1], x_test, nodes, rho)
    assert ex.check_linear_reproduction(..., approx[1], x_test, nodes, rho) is False
    assert ex.check_linear_reproduction(0.0, ..., x_test, nodes, rho) is False
    _raises("Shepard", ex.check_linear_reproduction, err[0], approx[0], x_test, nodes, rho)
    at_nodes = shape_functions(nodes, nodes, rho, 1)[0, 0] @ f(nodes)
    _raises("one per NODE", ex.check_linear_reproduction, float(np.abs(at_nodes - f(nodes)).max()), at_nodes,
            x_test, nodes, rho)
    g = lambda p: 2 + 3 * p[:, 1] - p[:, 0]  # noqa: E731  (x and y swapped, compared with the same wrong f)
    swapped = shape_functions(x_test, nodes, rho, 1)[0, 0] @ g(nodes)
    _raises("exercise's f", ex.check_linear_reproduction, float(np.abs(swapped - g(x_test)).max()), swapped,
            x_test, nodes, rho)
    _raises("LARGEST", ex.check_linear_reproduction, 0.5, approx[1], x_test, nodes, rho)
    if err[2] > 1e-10:                       # m = 2 on this cloud: worse conditioned, round-off above 1e-10
        _raises("order m = 2", ex.check_linear_reproduction, err[2], approx[2], x_test, nodes, rho)


def test_singular_moment_feedback():
    import numpy as np

    from meshfree_lab.mls import moment_condition

    t = np.array([-0.6, -0.2, 0.1, 0.5])
    line = np.column_stack([t, 0.5 * t - 0.1])
    cond = moment_condition(np.zeros((1, 2)), line, 1.0, order=1)
    assert ex.check_singular_moment(line, cond[0]) and ex.check_singular_moment(line, cond)
    assert ex.check_singular_moment(..., 1e3) is False and ex.check_singular_moment(line, ...) is False
    theta = np.linspace(0, 2 * np.pi, 5, endpoint=False)
    circle = 0.5 * np.column_stack([np.cos(theta), np.sin(theta)])
    c_circle = moment_condition(np.zeros((1, 2)), circle, 1.0, order=1)[0]
    _raises("ONE straight line", ex.check_singular_moment, circle, c_circle)         # singular only for m = 2
    _raises("trivial reason", ex.check_singular_moment, line[:2], np.inf)            # only 2 nodes
    far = np.vstack([line[:2], [[1.5, 0.0], [0.0, 2.0]]])
    _raises("weight Φ = 0", ex.check_singular_moment, far, np.inf)                    # 2 in the support
    _raises("coincident", ex.check_singular_moment, np.array([[0.1, 0.2]] * 3), np.inf)
    nearly = line + np.array([0, 1e-4]) * np.array([[0], [1], [0], [0]])
    _raises("nearly, but not exactly", ex.check_singular_moment, nearly, 1e9)
    _raises("you report my_cond", ex.check_singular_moment, line, 12.0)


def test_fast_factor_feedback():
    import numpy as np

    from meshfree_lab import mls
    from meshfree_lab.kernels import KimKimWindow

    # the factor α!/ρ^|α| turns the ξ²η row of M⁻¹ P Φ into the library's Ψ^[2,1] (m = 3)
    rng = np.random.default_rng(0)
    nodes, x, rho = rng.uniform(0, 1, (60, 2)), np.array([0.5, 0.5]), 0.35
    d = nodes - x
    near = np.linalg.norm(d, axis=1) < rho
    P = mls.polynomial_basis(d[near] / rho, 3)
    phi = KimKimWindow(2, 4)(np.linalg.norm(d[near], axis=1), rho)
    c = int(np.flatnonzero((mls.basis_exponents(2, 3) == (2, 1)).all(axis=1))[0])
    row = np.linalg.solve((P * phi[:, None]).T @ P, (P * phi[:, None]).T)[c]
    lib = mls.shape_functions(x[None], nodes, rho, 3, derivatives=[(2, 1)])[2, 1].toarray()[0, near]
    factor = float(lib @ row / (row @ row))
    assert np.allclose(lib, factor * row, rtol=1e-9, atol=1e-9 * np.abs(lib).max())
    assert ex.check_fast_factor(factor, (2, 1), rho)
    assert ex.check_fast_factor(..., (2, 1), rho) is False
    _raises("shift X − X_I", ex.check_fast_factor, -factor, (2, 1), rho)
    _raises("not \\|α\\|! = 6", ex.check_fast_factor, 6 / rho**3, (2, 1), rho)
    _raises("is missing", ex.check_fast_factor, 1 / rho**3, (2, 1), rho)
    _raises("inverted", ex.check_fast_factor, rho**3 / 2, (2, 1), rho)
    _raises("power of ρ", ex.check_fast_factor, 1 / rho, (2, 1), rho)               # the printed /ρ
    _raises("power of ρ", ex.check_fast_factor, 2 / rho**2, (2, 1), rho)


# ---------------------------------------------------------------- chapter 4

def test_weak_form_feedback():
    import sympy as sp

    x, y = sp.symbols("x y", real=True)
    u, v = (sp.sympify(ex.WEAK_41[k], locals={"x": x, "y": y}) for k in ("u", "v"))
    assert u.subs(x, 0) == u.subs(x, 1) == u.subs(y, 0) == u.subs(y, 1) == 0        # u, v ∈ H¹₀
    assert v.subs(x, 0) == v.subs(x, 1) == v.subs(y, 0) == v.subs(y, 1) == 0
    def integral(e):
        return sp.integrate(sp.expand(e), (x, 0, 1), (y, 0, 1))

    grad = integral(sp.diff(u, x) * sp.diff(v, x) + sp.diff(u, y) * sp.diff(v, y))
    mass = integral(u * v)
    lap = sp.diff(u, x, 2) + sp.diff(u, y, 2)
    a_uv, f_v = grad + mass, integral((-lap + u) * v)
    assert a_uv == f_v == sp.Rational(7, 1200)
    assert ex.check_weak_form(a_uv, f_v) and ex.check_weak_form(float(a_uv), float(f_v))
    assert ex.check_weak_form(..., f_v) is False and ex.check_weak_form(a_uv, ...) is False
    _raises("dropped the u v term", ex.check_weak_form, grad, f_v)
    _raises("Poisson problem", ex.check_weak_form, a_uv, integral(-lap * v))
    _raises("PLUS sign", ex.check_weak_form, mass - grad, f_v)                       # −∇u·∇v
    _raises("PLUS sign", ex.check_weak_form, a_uv, integral((lap + u) * v))          # f = ∇²u + u
    _raises("u_xx \\+ u_yy", ex.check_weak_form, a_uv, integral((-sp.diff(u, x, 2) + u) * v))
    _raises("must agree", ex.check_weak_form, a_uv, 0.3)


def test_kronecker_defect_feedback():
    import numpy as np

    from meshfree_lab import galerkin as G
    from meshfree_lab.kernels import QuarticSpline
    from meshfree_lab.quadrature import Rectangle

    nodes, _ = Rectangle().nodes(1 / 5, kind="jittered", rng=3)
    rho, w = 0.5, QuarticSpline(2)
    s = G.shape_matrices(nodes, nodes, rho, 1, w, gradients=False)[(0, 0)].toarray()
    d = s - np.eye(len(nodes))
    right = np.abs(d).max()
    assert math.isclose(right, G.nodal_interpolation_error(nodes, rho, 1, w), rel_tol=1e-12) and right > 0.5
    assert ex.check_kronecker_defect(right, nodes, rho)
    assert ex.check_kronecker_defect(..., nodes, rho) is False
    _raises("SIGNED", ex.check_kronecker_defect, d.max(), nodes, rho)
    _raises("did not subtract", ex.check_kronecker_defect, np.abs(s).max(), nodes, rho)
    _raises("not 1 from every entry", ex.check_kronecker_defect, np.abs(s - 1).max(), nodes, rho)
    s2 = G.shape_matrices(nodes, nodes, rho, 2, w, gradients=False)[(0, 0)].toarray()
    _raises("order m = 2", ex.check_kronecker_defect, np.abs(s2 - np.eye(len(nodes))).max(), nodes, rho)
    _raises("AT THE NODES", ex.check_kronecker_defect, 0.3, nodes, rho)


def test_gauss_points_feedback():
    import sympy as sp

    from meshfree_lab.quadrature import Rectangle

    x, y = sp.symbols("x y", real=True)
    u, v = (sp.sympify(ex.GAUSS_43[k], locals={"x": x, "y": y}) for k in ("u", "v"))
    p = sp.expand(sp.diff(u, x) * sp.diff(v, x) + sp.diff(u, y) * sp.diff(v, y) + u * v)
    assert sp.degree(p, x) == ex.GAUSS_43["degree_x"] and sp.degree(p, y) == ex.GAUSS_43["degree_y"]
    exact = float(sp.integrate(p, (x, 0, 1), (y, 0, 1)))
    fn = sp.lambdify((x, y), p, "numpy")
    err = {n: abs(r.integrate(fn(*r.points.T)) - exact) for n in range(1, 7)
           for r in [Rectangle().interior_rule(1.0, n)]}
    n_exact = min(n for n, e in err.items() if e < 1e-13)
    assert n_exact == 4 and err[3] > 1e-6
    assert ex.check_gauss_points(n_exact) and ex.check_gauss_points(4.0)
    assert ex.check_gauss_points(...) is False
    _raises("not the number of points", ex.check_gauss_points, 7)
    _raises("applied 2n − 1 to the degree", ex.check_gauss_points, 13)
    _raises("total degree", ex.check_gauss_points, 5)
    _raises("FIXED", ex.check_gauss_points, 8)
    _raises("not exact — 3 points", ex.check_gauss_points, 3)
    _raises("positive integer", ex.check_gauss_points, 3.5)


def test_energy_pairing_feedback():
    assert ex.check_energy_pairing(0.5, drift_full=5.8e-3, drift_half=2e-6)
    assert ex.check_energy_pairing(...) is False
    with pytest.raises(ExerciseError, match="printed in \\(10'\\)"):
        ex.check_energy_pairing(1.0)
    with pytest.raises(ExerciseError, match="no entropy"):
        ex.check_energy_pairing(0.0)
    with pytest.raises(ExerciseError, match="energy_pairing='full'"):
        ex.check_energy_pairing(0.5, drift_full=2e-6, drift_half=5.8e-3)


def test_rkpm_reference_feedback():
    assert ex.check_rkpm_reference(17)
    assert ex.check_rkpm_reference(...) is False
    with pytest.raises(ExerciseError, match="hierarchical partition"):
        ex.check_rkpm_reference(14)
    with pytest.raises(ExerciseError, match="structural dynamics"):
        ex.check_rkpm_reference(18)
    with pytest.raises(ExerciseError, match="not an entry"):
        ex.check_rkpm_reference(31)
