"""Checkers for the classroom exercises in the chapters.

Each exercise in a chapter has a task, a cell for the student's answer, a worked
solution (a cell tagged ``solution``, removed from the student edition) and a check
cell that calls one of the functions below.  A checker

* prints ``✓ ...`` and returns ``True`` for a right answer;
* prints a reminder and returns ``False`` when the answer is still ``...`` (not
  attempted yet), so "Run all" in the student edition does not stop there;
* raises ``ExerciseError`` (an ``AssertionError``) with specific feedback for a wrong
  answer: what was expected, and which typical mistake the value points to.

Checkers never print the solution code; they may print the expected *number*
after a wrong attempt, as a teacher would.
"""

from __future__ import annotations

import functools
import math

import numpy as np

__all__ = [
    "ExerciseError",
    "check_kernel_constant",
    "check_smoothness_class",
    "check_estimate_rate",
    "check_gradient_sign",
    "check_summation_density",
    "check_random_truncation_rate",
    "check_pair_momentum",
    "check_monaghan_viscosity",
    "check_star_state",
    "check_interior_row",
    "check_neumann_row",
    "check_support_threshold",
    "support_threshold",
    "check_obstacle_speedup",
    "check_gap_mean",
    "check_basis_size",
    "check_linear_reproduction",
    "check_singular_moment",
    "check_fast_factor",
    "check_weak_form",
    "check_kronecker_defect",
    "check_gauss_points",
    "check_energy_pairing",
    "check_rkpm_reference",
    "WEAK_41",
    "GAUSS_43",
    "PAIR_31",
    "PAIR_32",
    "RIEMANN_33",
    "SUPPORT_63",
]


class ExerciseError(AssertionError):
    """A wrong answer, with feedback for the student."""


def _not_attempted(value, what):
    if value is Ellipsis or value is None:
        print(f"… {what}: not answered yet — replace the ... with your answer and run the cell again.")
        return True
    return False


def _ok(message):
    print("✓ " + message)
    return True


def _close(a, b, rel=1e-6):
    return math.isclose(float(a), float(b), rel_tol=rel, abs_tol=1e-300)


# ---------------------------------------------------------------- chapter 1

_PROFILE_MOMENTS = {
    # name -> (∫ f dq, ∫ f q dq, ∫ f q² dq) over the support, exact
    "cubic": (3 / 4, 7 / 20, 1 / 4),
    "quartic": (2 / 5, 1 / 10, 4 / 105),
    "wendland_c2": (1 / 3, 1 / 14, 1 / 42),
}
_SPHERE = {1: 2.0, 2: 2 * math.pi, 3: 4 * math.pi}
_KERNEL_LABEL = {"cubic": "cubic spline", "quartic": "quartic spline", "wendland_c2": "Wendland C²"}


def check_kernel_constant(kernel, dim, value):
    """Check a normalisation constant C_n of a kernel (property ①, chapter 1).

    Parameters
    ----------
    kernel : {"cubic", "quartic", "wendland_c2"}
    dim : {1, 2, 3}
    value : float
        The student's C_n, such that ∫ C_n h⁻ⁿ f(|x|/h) dx = 1.
    """
    if kernel not in _PROFILE_MOMENTS or dim not in _SPHERE:
        raise ValueError(f"unknown exercise: kernel {kernel!r}, dim {dim!r}")
    what = f"the {dim}D {_KERNEL_LABEL[kernel]} constant"
    if _not_attempted(value, what):
        return False
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ExerciseError(f"{what} should be a number, got {type(value).__name__}") from None
    moments = _PROFILE_MOMENTS[kernel]
    expected = 1.0 / (_SPHERE[dim] * moments[dim - 1])
    if _close(v, expected):
        return _ok(f"{what} is {expected:.6g}.")
    hints = []
    if dim >= 2 and _close(v, 1.0 / moments[dim - 1]):
        hints.append("you left out the surface of the unit sphere: in polar coordinates "
                     "dx = 2πr dr in 2D (4πr² dr in 3D)")
    if dim >= 2 and _close(v, 1.0 / (_SPHERE[dim] * moments[0])):
        hints.append("did you integrate in polar coordinates, with the factor 2πr? "
                     "(you integrated f(q) dq without the rⁿ⁻¹)")
    if dim == 1 and _close(v, 1.0 / moments[0]):
        hints.append("the 1D kernel lives on both sides of the origin: ∫ over (−R, R) is twice ∫ over (0, R)")
    for d in (1, 2, 3):
        if d != dim and _close(v, 1.0 / (_SPHERE[d] * moments[d - 1])):
            hints.append(f"that is the {d}D constant, not the {dim}D one")
    if _close(v * expected, 1.0) or _close(v, 1.0 / expected):
        hints.append("you may have inverted it: C is 1 / (mass of the profile)")
    hint = "; ".join(hints) if hints else "check the profile, the limits of the support and the measure rⁿ⁻¹ dr"
    raise ExerciseError(f"your {what} is {v:.4g}; expected {expected:.4g} — {hint}.")


def check_smoothness_class(kernel, k):
    """Check the smoothness class C^k of a kernel as a function of x ∈ Rⁿ (chapter 1).

    Parameters
    ----------
    kernel : {"cubic", "quartic", "kimkim", "gaussian"}
    k : int or "inf"
    """
    expected = {"cubic": 2, "quartic": 2, "wendland_c2": 2, "kimkim": 0, "gaussian": "inf"}
    if kernel not in expected:
        raise ValueError(f"unknown exercise kernel {kernel!r}")
    what = f"the smoothness class of the {kernel} kernel"
    if _not_attempted(k, what):
        return False
    want = expected[kernel]
    got = "inf" if (isinstance(k, str) and k.lower() in ("inf", "infinity", "∞")) or k == math.inf else k
    if got == want:
        return _ok(f"{what} is C^{want if want != 'inf' else '∞'}.")
    if kernel == "kimkim" and got in (3, "3"):
        raise ExerciseError(
            "C³ is right at the edge of the support q = 1, but look at the origin: f'(0) = −j ≠ 0, so "
            "f(|x|) has a kink at x = 0 — the window is only C⁰ there.")
    if kernel in ("cubic", "quartic") and got in (3, 4):
        raise ExerciseError(
            f"you answered C^{got}; check the third derivative at the knots — it jumps "
            "(for the cubic spline at q = 0, 1 and 2).")
    if kernel in ("cubic", "quartic") and got in (0, 1):
        raise ExerciseError(
            f"you answered C^{got}; the first and second derivatives do match at every knot — "
            "compare the one-sided limits with sympy.")
    raise ExerciseError(f"you answered C^{got}; expected C^{want}.")


def check_estimate_rate(rate, errors=None, h=None):
    """Check the fitted convergence rate of the kernel estimate (2) (chapter 1).

    Parameters
    ----------
    rate : float
        The student's fitted rate.
    errors, h : array_like, optional
        The errors and smoothing lengths the rate was fitted from (to check the fit itself).
    """
    what = "the rate of the kernel estimate"
    if _not_attempted(rate, what):
        return False
    r = float(rate)
    if errors is not None and h is not None:
        from meshfree_lab.rates import fit_rate

        own = fit_rate(np.asarray(h, float), np.asarray(errors, float))
        if not math.isclose(own, r, abs_tol=0.05):
            raise ExerciseError(
                f"the slope of your own data is {own:.2f}, but you reported {r:.2f}: fit log(error) "
                "against log(h), not error against h")
    if abs(r - 2.0) < 0.15:
        return _ok(f"rate {r:.2f}: the smoothing error of a symmetric positive kernel is O(h²).")
    if abs(r - 1.0) < 0.2:
        raise ExerciseError(
            f"your rate is {r:.2f}, expected about 2 — a rate of 1 comes from a one-sided or "
            "non-centred kernel (the odd moment does not cancel), or from an unnormalised kernel")
    if abs(r - 4.0) < 0.3:
        raise ExerciseError(
            f"your rate is {r:.2f}, expected about 2 — rate 4 appears at a point where f'' = 0 "
            "(e.g. x = 0 for sin): choose a point with f'' ≠ 0")
    if r < 0:
        raise ExerciseError(f"your rate is {r:.2f}: the error should fall as h → 0; sort h and errors consistently")
    raise ExerciseError(f"your rate is {r:.2f}, expected about 2.")


# ---------------------------------------------------------------- shared helpers (chapters 2–7)

def _number(value, what):
    """``value`` as a float, or ExerciseError naming what was expected."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ExerciseError(f"{what} should be a number, got {type(value).__name__}") from None
    if arr.size != 1:
        raise ExerciseError(f"{what} should be a single number, got an array of shape {arr.shape}")
    v = float(arr.reshape(()))
    if not math.isfinite(v):
        raise ExerciseError(f"{what} is {v}: a finite number is expected")
    return v


def _vector(value, n, what):
    """``value`` (array_like or a sparse row) as a float vector of length ``n``."""
    if hasattr(value, "toarray"):
        value = value.toarray()
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ExerciseError(f"{what} should be an array of numbers, got {type(value).__name__}") from None
    if arr.size != n:
        raise ExerciseError(f"{what} should have {n} entries (one per node/particle), got shape {arr.shape}")
    arr = arr.ravel()
    if not np.all(np.isfinite(arr)):
        raise ExerciseError(f"{what} contains NaN or inf")
    return arr


def _same(a, b, rel=1e-6):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= rel * max(np.max(np.abs(b)), 1e-300)))


# ---------------------------------------------------------------- chapter 2

#: the five particles of Exercise 2.1: a lattice with V = 0.1, h = 0.1 (h/Δx = 1), f = x
_GRAD_X = np.array([-0.2, -0.1, 0.0, 0.1, 0.2])
_GRAD_V, _GRAD_H = 0.1, 0.1


def check_gradient_sign(value):
    """Check the SPH estimate of df/dx for f = x at x = 0 (Exercise 2.1, eq. 4).

    The particles are those of the exercise: x_j = −0.2, −0.1, 0, 0.1, 0.2, volumes
    V_j = 0.1, cubic spline (1D) with h = 0.1; ∇ acts on the evaluation point x_i = 0.

    Parameters
    ----------
    value : float
        The student's ⟨df/dx⟩(0).
    """
    what = "your estimate ⟨df/dx⟩(0) for f = x"
    if _not_attempted(value, what):
        return False
    v = _number(value, what)
    from meshfree_lab.kernels import CubicSpline
    from meshfree_lab.sph.approximation import gradient_matrices

    x = _GRAD_X[:, None]
    G = gradient_matrices(x, _GRAD_H, _GRAD_V, 1.0)[0]
    expected = float((G @ _GRAD_X)[2])
    if _close(v, expected):
        return _ok(f"⟨df/dx⟩(0) = {expected:.6g}: with ∇ acting on x_i the sum carries a PLUS sign "
                   "(and on this lattice with h/Δx = 1 it is exact for f = x).")
    k = CubicSpline(1)
    dxi = 0.0 - _GRAD_X
    no_direction = float(np.sum(_GRAD_V * _GRAD_X * k.dr(np.abs(dxi), _GRAD_H)))
    if _close(v, -expected):
        hint = ("that is the printed minus sign of (4): with ∇ acting on the evaluation point x_i "
                "(the \"|_{x=x_i}\" of the paper) the estimate is +Σ_j V_j f_j ∇_i W_ij; the minus "
                "sign belongs to the gradient with respect to x_j")
    elif _close(v, expected / _GRAD_V) or _close(v, -expected / _GRAD_V):
        hint = "you left out the particle volumes V_j = m_j/ρ_j = 0.1 (and check the sign of (4))"
    elif abs(v - no_direction) < 1e-9 * max(1.0, abs(expected)):
        hint = ("you summed V_j f_j dW/dr: the gradient of W(|x_i − x_j|) also carries the direction "
                "(x_i − x_j)/|x_i − x_j| — use CubicSpline(1).gradient(x_i − x_j, h)")
    else:
        hint = "use ∇_i W_ij = CubicSpline(1).gradient(x_i − x_j, h) and the volumes V_j = 0.1"
    raise ExerciseError(f"{what} is {v:.4g}; expected {expected:.4g} — {hint}.")


def check_summation_density(rho, x, m, h):
    """Check a summation density ρ_i = Σ_j m_j W(|x_i − x_j|, h) (Exercise 2.2).

    Cubic spline, one smoothing length ``h`` for every particle, the dimension taken
    from ``x``.

    Parameters
    ----------
    rho : array_like, shape (N,)
        The student's densities.
    x : array_like, shape (N, dim)
    m : float or array_like, shape (N,)
    h : float
    """
    what = "your summation density"
    if _not_attempted(rho, what):
        return False
    from meshfree_lab.kernels import CubicSpline
    from meshfree_lab.neighbors import find_pairs
    from meshfree_lab.sph.density import summation_density

    x = np.atleast_2d(np.asarray(x, dtype=float))
    n, dim = x.shape
    m = np.broadcast_to(np.asarray(m, dtype=float), (n,))
    got = _vector(rho, n, what)
    expected = summation_density(x, m, h, "cubic")
    if _same(got, expected):
        return _ok(f"ρ matches the library's summation density at all {n} particles "
                   f"(from {expected.min():.4g} to {expected.max():.4g}).")
    k = CubicSpline(dim)
    hints = []
    if _same(got, expected - m * k(0.0, h)):
        hints.append("the self term is missing: the sum runs over ALL j, including j = i "
                     "(it contributes m_i W(0, h), the largest term)")
    if _same(got, expected * h**dim / k.constant):
        hints.append(f"you used the bare profile f(q); the kernel is normalised, W = C/hⁿ f(r/h) "
                     f"with C = {k.constant:.4g} in {dim}D")
    if _same(got, expected / k.constant):
        hints.append(f"the constant C = {k.constant:.4g} is missing from W = C/hⁿ f(r/h)")
    short = find_pairs(x, x, h)
    rho_short = np.bincount(short.i, weights=m[short.j] * k(short.r, h), minlength=n)
    if _same(got, rho_short):
        hints.append("your neighbour search stops at r = h, but the cubic spline reaches 2h "
                     "(its support is kernel.support · h)")
    for d in (1, 2, 3):
        if d != dim and _same(got, expected * CubicSpline(d).constant / k.constant * h ** (dim - d)):
            hints.append(f"you used the {d}D kernel for {dim}D particles")
    worst = int(np.argmax(np.abs(got - expected)))
    hint = "; ".join(hints) if hints else "check the kernel, its support 2h and the self term"
    raise ExerciseError(f"{what} differs from the expected one: at particle {worst} you have "
                        f"{got[worst]:.5g}, expected {expected[worst]:.5g} — {hint}.")


def check_random_truncation_rate(rate_n, rate_dx_2d):
    """Check the predicted truncation-error rates of random particles at fixed h (Exercise 2.3).

    Parameters
    ----------
    rate_n : float
        a in ε_T ∝ N^a (N particles, h fixed).
    rate_dx_2d : float
        b in ε_T ∝ Δx^b for random particles in 2D (Δx = N^(−1/2)), h fixed.
    """
    what = "your predicted rates"
    if _not_attempted(rate_n, "the rate in N") or _not_attempted(rate_dx_2d, "the rate in Δx (2D)"):
        return False
    a = _number(rate_n, "the rate in N")
    b = _number(rate_dx_2d, "the rate in Δx (2D)")
    ok_a, ok_b = abs(a + 0.5) < 0.05, abs(b - 1.0) < 0.05
    if ok_a and ok_b:
        return _ok("ε_T ∝ N^(−1/2) (Monte Carlo) — in 2D, N = Δx⁻², so ε_T ∝ Δx¹. Compare with the "
                   "measured rates below.")
    hints = []
    if not ok_a:
        if abs(a - 0.5) < 0.05:
            hints.append("a = +1/2 would make the error grow with N: the sign")
        elif abs(a + 1.0) < 0.05:
            hints.append("a = −1 is the rate of low-discrepancy (quasi-random) sets, not of random ones: "
                         "a random sum is a Monte Carlo estimate, its standard deviation falls like 1/√N")
        elif abs(a) < 0.05:
            hints.append("a = 0 is regime B (h ∝ Δx, a fixed number of neighbours); here h is fixed")
        else:
            hints.append(f"a = {a:.3g}: the standard deviation of a Monte Carlo sum falls like N^(−1/2)")
    if not ok_b:
        if abs(b - 0.5) < 0.05:
            hints.append("b = 1/2 is the 1D relation (N = 1/Δx); in 2D N = Δx⁻², so N^(−1/2) = Δx¹")
        elif abs(b - 2.0) < 0.05:
            hints.append("b = 2: N^(−1/2) with N = Δx⁻² is Δx^1 — you forgot the square root")
        elif abs(b + 1.0) < 0.05:
            hints.append("b = −1 would make the error grow as the particles get denser: the sign")
        elif ok_a:
            hints.append(f"b = {b:.3g}: substitute N = Δx⁻² into N^(−1/2)")
        else:
            hints.append("then substitute N = Δx⁻² for b")
    raise ExerciseError(f"{what}: a = {a:.3g}, b = {b:.3g} — " + "; ".join(hints) + ".")


# ---------------------------------------------------------------- chapter 3

#: the pair of Exercise 3.1 (1D, cubic spline): positions, smoothing length, masses, densities, pressures
PAIR_31 = dict(x=(0.0, 0.015), h=0.01, m=(0.01, 0.02), rho=(1.0, 1.5), p=(1.0, 0.4))


def _pair_31_terms():
    from meshfree_lab.kernels import CubicSpline
    from meshfree_lab.neighbors import find_pairs
    from meshfree_lab.sph import equations as eq

    d = PAIR_31
    x = np.array(d["x"])[:, None]
    m, rho, p = (np.array(d[k]) for k in ("m", "rho", "p"))
    h = np.full(2, d["h"])
    pairs = find_pairs(x, x, 2.0 * d["h"])
    pk = eq.pair_kernel(CubicSpline(1), pairs, h)
    acc = eq.momentum_rate(pairs, m, rho, p, pk.grad)[:, 0]
    grad_i = float(CubicSpline(1).gradient(x[0] - x[1], d["h"])[0])
    return acc, m, rho, p, grad_i


def check_pair_momentum(a_i, a_j):
    """Check the accelerations of the two particles of Exercise 3.1 by eq. (8).

    Parameters
    ----------
    a_i, a_j : float
        dU/dt of particle i (at x = 0) and j (at x = 0.015) from their mutual pressure force
        (data ``PAIR_31``).
    """
    what = "your accelerations"
    if _not_attempted(a_i, "a_i") or _not_attempted(a_j, "a_j"):
        return False
    ai, aj = _number(a_i, "a_i"), _number(a_j, "a_j")
    acc, m, rho, p, g = _pair_31_terms()
    if _close(ai, acc[0]) and _close(aj, acc[1]):
        return _ok(f"a_i = {acc[0]:.5g}, a_j = {acc[1]:.5g}; m_i a_i + m_j a_j = "
                   f"{m[0] * acc[0] + m[1] * acc[1]:.1e}: the pair force is antisymmetric, momentum is conserved.")
    momentum = m[0] * ai + m[1] * aj
    coef = p[0] / rho[0] ** 2 + p[1] / rho[1] ** 2
    hints = []
    if _close(ai, -acc[0]) and _close(aj, -acc[1]):
        hints.append("both signs are reversed: a positive pressure pushes the particles APART, so "
                     "a_i < 0 (i is on the left). ∇_i W_ij is taken with x_i − x_j, and (8) has a minus sign")
    elif _close(ai, acc[0]) and _close(aj, -acc[1]):
        hints.append("a_j has the sign of a_i: for particle j the gradient is ∇_j W_ji = −∇_i W_ij "
                     "(it points the other way)")
    elif _close(ai, -m[0] * coef * g) or _close(aj, m[1] * coef * g):
        hints.append("the acceleration of i carries the mass of the OTHER particle, m_j (and that of j carries m_i)")
    elif _close(ai, -m[1] * 2 * p[0] / rho[0] ** 2 * g) or _close(aj, m[0] * 2 * p[1] / rho[1] ** 2 * g):
        hints.append("use the symmetric pressure term p_i/ρ_i² + p_j/ρ_j² of (8) in BOTH accelerations")
    if not math.isclose(momentum, 0.0, abs_tol=1e-9 * max(abs(m[0] * ai), abs(m[1] * aj), 1e-300)):
        hints.append(f"your m_i a_i + m_j a_j = {momentum:.4g} ≠ 0: your pair force does not conserve momentum")
    hint = "; ".join(hints) if hints else "a_i = −m_j (p_i/ρ_i² + p_j/ρ_j²) ∇_i W_ij, and the same with i ↔ j"
    raise ExerciseError(f"{what}: a_i = {ai:.5g}, a_j = {aj:.5g}; expected {acc[0]:.5g} and {acc[1]:.5g} — {hint}.")


#: the pairs of Exercise 3.2 (1D): x_i = 0, x_j = 0.005, h̄ = 0.02, ρ_i, ρ_j, c_i, c_j, α, β, ε;
#: velocities (v_i, v_j) for the approaching and for the receding pair
PAIR_32 = dict(x=(0.0, 0.005), h=0.02, rho=(1.0, 1.25), c=(1.2, 1.0), alpha=1.0, beta=2.0, eps=0.01,
               v_approach=(0.5, -0.5), v_recede=(-0.5, 0.5))


def _pi_32(v, *, mu_sign=1.0, eps=None):
    d = PAIR_32
    eps = d["eps"] if eps is None else eps
    xij = d["x"][0] - d["x"][1]
    vij = v[0] - v[1]
    mu = mu_sign * d["h"] * vij * xij / (xij**2 + eps * d["h"] ** 2)
    return (-d["alpha"] * 0.5 * sum(d["c"]) * mu + d["beta"] * mu**2) / (0.5 * sum(d["rho"]))


def check_monaghan_viscosity(pi_approach, pi_recede):
    """Check Monaghan's artificial viscous pressure Π_ij for the two pairs of Exercise 3.2.

    Parameters
    ----------
    pi_approach, pi_recede : float
        Π_ij of the approaching and of the receding pair (data ``PAIR_32``).
    """
    if _not_attempted(pi_approach, "Π for the approaching pair") or _not_attempted(pi_recede, "Π for the receding pair"):
        return False
    pa, pr = _number(pi_approach, "Π_ij (approaching)"), _number(pi_recede, "Π_ij (receding)")
    from meshfree_lab.sph.viscosity import monaghan_viscosity

    d = PAIR_32
    xij = np.array([[d["x"][0] - d["x"][1]]] * 2)
    vij = np.array([[d["v_approach"][0] - d["v_approach"][1]], [d["v_recede"][0] - d["v_recede"][1]]])
    two = np.ones(2)
    expected, _ = monaghan_viscosity(xij, vij, d["h"] * two, d["rho"][0] * two, d["rho"][1] * two,
                                     d["c"][0] * two, d["c"][1] * two, d["alpha"], d["beta"], d["eps"])
    ok_a, ok_r = _close(pa, expected[0]), math.isclose(pr, 0.0, abs_tol=1e-12)
    if ok_a and ok_r:
        return _ok(f"Π = {expected[0]:.6g} for the approaching pair and 0 for the receding one.")
    hints = []
    if not ok_r:
        if any(_close(pr, w) for w in (pa, expected[0], _pi_32(d["v_recede"]),
                                        _pi_32(d["v_recede"], mu_sign=-1.0))):
            hints.append("the receding pair (v_ij·x_ij > 0) gets NO viscosity: Π_ij acts only on "
                         "approaching pairs, otherwise it would also brake expansions")
        else:
            hints.append(f"Π for the receding pair is {pr:.4g}; it must be 0 (v_ij·x_ij > 0)")
    if not ok_a:
        if _close(pa, _pi_32(d["v_approach"], mu_sign=-1.0)):
            hints.append("the sign of μ_ij: for an approaching pair v_ij·x_ij < 0, so μ_ij < 0 and "
                         "−α c̄ μ_ij > 0 — use x_ij = x_i − x_j and v_ij = v_i − v_j (same order)")
        elif _close(pa, _pi_32(d["v_approach"], eps=0.0)):
            hints.append(f"you dropped the regulariser: the denominator is r_ij² + ε h̄² with ε = {d['eps']}; "
                         "at this close distance (r = h/4) it changes μ noticeably, and it keeps μ finite as r → 0")
        elif _close(pa, -expected[0]):
            hints.append("Π_ij ≥ 0 for approaching pairs: check the sign of the α term")
        else:
            hints.append("μ_ij = h̄ v_ij·x_ij/(r_ij² + ε h̄²), Π_ij = (−α c̄ μ_ij + β μ_ij²)/ρ̄ with bars the pair means")
    raise ExerciseError(f"your Π values are {pa:.5g} (approaching) and {pr:.4g} (receding); "
                        f"expected {expected[0]:.5g} and 0 — " + "; ".join(hints) + ".")


#: the Riemann problem of Exercise 3.3: (ρ, u, p) left and right, γ = 1.4
RIEMANN_33 = dict(left=(1.0, 0.0, 0.1), right=(0.5, 0.0, 1.0), gamma=1.4)


def check_star_state(p_star, left_wave, right_wave):
    """Check the star pressure and the wave types of the Riemann problem of Exercise 3.3.

    Parameters
    ----------
    p_star : float
    left_wave, right_wave : {"shock", "rarefaction"}
    """
    if any(_not_attempted(v, w) for v, w in ((p_star, "p*"), (left_wave, "the left wave"),
                                              (right_wave, "the right wave"))):
        return False
    from meshfree_lab.sph import riemann

    d = RIEMANN_33
    star = riemann.star_state(d["left"], d["right"], d["gamma"])
    p = _number(p_star, "p*")
    hints = []
    if not _close(p, star.p, rel=1e-4):
        sod = riemann.star_state((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 1.4).p
        other_gamma = riemann.star_state(d["left"], d["right"], 5 / 3).p
        if _close(p, sod, rel=1e-4):
            hints.append("that is the star pressure of Sod's problem: solve for the new data")
        elif _close(p, other_gamma, rel=1e-4):
            hints.append("that is the answer for γ = 5/3; the gas here has γ = 1.4")
        elif _close(p, 0.5 * (d["left"][2] + d["right"][2]), rel=1e-4):
            hints.append("p* is not the mean of the two pressures: it is the root of "
                         "f_L(p) + f_R(p) + u_R − u_L = 0")
        else:
            hints.append(f"p* = {p:.5g} is not the root of f_L(p) + f_R(p) + u_R − u_L = 0")
    for name, given, want, pk in (("left", left_wave, star.left_wave, d["left"][2]),
                                  ("right", right_wave, star.right_wave, d["right"][2])):
        g = str(given).strip().lower()
        if g not in ("shock", "rarefaction"):
            hints.append(f"the {name} wave should be \"shock\" or \"rarefaction\", got {given!r}")
        elif g != want:
            hints.append(f"the {name} wave is a {want}: a wave is a shock when p* exceeds the pressure "
                         f"of the gas it runs into (p = {pk:g} on the {name}), a rarefaction when p* is below it")
    if not hints:
        return _ok(f"p* = {star.p:.6g}; {star.left_wave} to the left, {star.right_wave} to the right "
                   f"(u* = {star.u:.4g}).")
    raise ExerciseError(f"expected p* = {star.p:.5g} — " + "; ".join(hints) + ".")


# ---------------------------------------------------------------- chapter 6

def _collocation_rows(nodes, node, kind):
    """The unscaled library row (assemble, m = 2, ρ = 3Δx, default window) and the operators."""
    from meshfree_lab.collocation import assemble, default_rho
    from meshfree_lab.mls import shape_functions

    n = len(nodes)
    if not 0 <= int(node) < n:
        raise ValueError(f"node must be an index 0 <= node < {n}, got {node}")
    node = int(node)
    if kind == "interior" and not nodes.interior[node]:
        raise ValueError(f"node {node} is a boundary node ({nodes.labels[node]!r}); pick an interior node")
    if kind == "neumann" and nodes.interior[node]:
        raise ValueError(f"node {node} is an interior node; pick a boundary node for a Neumann row")
    mask = np.zeros(n, bool)
    if kind == "neumann":
        mask[node] = True
    system, rho = assemble(nodes, 0.0, dirichlet=0.0, neumann=0.0, neumann_mask=mask, order=2)
    k = int(np.flatnonzero(system.row_nodes == node)[0])
    row = system.matrix[k].toarray().ravel() / system.row_scale[k]
    D = shape_functions(nodes.points[node:node + 1], nodes.points, default_rho(nodes.spacing, 2), order=2)
    ops = {alpha: D[alpha].toarray().ravel() for alpha in ((0, 0), (1, 0), (0, 1), (2, 0), (0, 2))}
    return row, ops, float(rho), system.row_scale[k]


def check_interior_row(row, nodes, node):
    """Check one interior collocation row −(Ψ^[2,0] + Ψ^[0,2])(X_I) (Exercise 6.1).

    m = 2, ρ = 3Δx, the default window (1 − |X|)⁴, fast derivatives.

    Parameters
    ----------
    row : array_like, shape (N,), or a sparse 1 × N row
        The student's row: the coefficient of u_j for every node j.
    nodes : meshfree_lab.nodes.NodeSet
    node : int
        The interior node I.
    """
    what = f"your interior row at node {node}"
    if _not_attempted(row, what):
        return False
    expected, ops, rho, scale = _collocation_rows(nodes, node, "interior")
    got = _vector(row, len(nodes), what)
    if _same(got, expected):
        return _ok(f"the row has {np.count_nonzero(expected)} nonzeros (the nodes within ρ of X_I) and "
                   f"sums to {expected.sum():.1e}: −Δ of a constant is 0.")
    lap = ops[2, 0] + ops[0, 2]
    if _same(got, lap):
        hint = "the sign: the equation is −Δu = f, so the row is −(Ψ^[2,0] + Ψ^[0,2]), not +"
    elif _same(got, ops[0, 0]) or _same(got, -ops[0, 0]):
        hint = "that is Ψ^[0,0], the Dirichlet (value) row; the interior row uses the second derivatives"
    elif any(_same(got, s * ops[a]) for s in (1, -1) for a in ((2, 0), (0, 2))):
        hint = "one of the two terms is missing: the Laplacian needs both Ψ^[2,0] and Ψ^[0,2]"
    elif _same(got, scale * expected):
        hint = (f"that is the library's row scaled by ρ² = {scale:.4g}; the printed row is unscaled "
                "(the scaling changes the conditioning, not the solution)")
    elif _same(got, 2 * expected) or _same(got, 0.5 * expected):
        hint = "a factor 2: Ψ^[α] already contains the α! of the Taylor coefficient — do not divide or multiply"
    else:
        hint = "the row is −(Ψ^[2,0] + Ψ^[0,2]) of the shape functions at X_I, with m = 2 and ρ = 3Δx"
    raise ExerciseError(f"{what} is not the collocation row — {hint}.")


def check_neumann_row(row, nodes, node):
    """Check one Neumann collocation row (Ψ^[1,0], Ψ^[0,1])(X_I) · n(X_I) (Exercise 6.2).

    m = 2, ρ = 3Δx, the default window, fast derivatives, n the outward unit normal
    stored in ``nodes``.

    Parameters
    ----------
    row : array_like, shape (N,), or a sparse 1 × N row
    nodes : meshfree_lab.nodes.NodeSet
    node : int
        A boundary node.
    """
    what = f"your Neumann row at node {node}"
    if _not_attempted(row, what):
        return False
    expected, ops, rho, scale = _collocation_rows(nodes, node, "neumann")
    got = _vector(row, len(nodes), what)
    n = nodes.normals[node]
    if _same(got, expected):
        return _ok(f"the row is ∂/∂n with the outward normal n = ({n[0]:.3g}, {n[1]:.3g}).")
    tangential = -n[1] * ops[1, 0] + n[0] * ops[0, 1]
    if _same(got, -expected):
        hint = (f"that is the INWARD normal; ∂u/∂n = h uses the outward one, here n = ({n[0]:.3g}, {n[1]:.3g}) "
                "— pointing out of the domain")
    elif _same(got, tangential) or _same(got, -tangential):
        hint = "that is the tangential derivative (along the boundary), not the normal one"
    elif _same(got, ops[0, 0]):
        hint = "that is Ψ^[0,0], the Dirichlet row; a Neumann row uses the first derivatives"
    elif _same(got, scale * expected):
        hint = f"that is the library's row scaled by ρ = {scale:.4g}; the printed row is unscaled"
    else:
        hint = "the row is n_x Ψ^[1,0] + n_y Ψ^[0,1] at X_I with the outward unit normal n"
    raise ExerciseError(f"{what} is not the Neumann row — {hint}.")


#: the node set of Exercise 6.3: a lattice on the unit square, Δx = 0.1, and its node at (0.5, 0)
SUPPORT_63 = dict(lower=(0.0, 0.0), upper=(1.0, 1.0), spacing=0.1, point=(0.5, 0.0))


def support_threshold(point, order=2, max_factor=4.0):
    """The smallest ρ/Δx above which the MLS moment matrix at a node of the Exercise 6.3 lattice
    is invertible (m = ``order``, default window).

    The set of nodes with positive weight changes only where ρ crosses a lattice
    distance d = √(a² + b²) Δx, so the moment matrix is tested once between
    consecutive distances (``meshfree_lab.mls.moment_condition``).

    Returns
    -------
    float
        The lattice distance d/Δx at which M becomes invertible.
    """
    from meshfree_lab import nodes as N
    from meshfree_lab.mls import moment_condition

    d = SUPPORT_63
    ns = N.box(d["lower"], d["upper"], d["spacing"])
    k = int(np.argmin(np.linalg.norm(ns.points - np.asarray(point, float), axis=1)))
    a = np.arange(int(max_factor) + 2)
    dist = np.unique(np.sqrt(a[:, None] ** 2 + a[None, :] ** 2).ravel())
    dist = dist[dist <= max_factor + 1]
    for lo, hi in zip(dist[:-1], dist[1:]):
        cond = moment_condition(ns.points[k:k + 1], ns.points, 0.5 * (lo + hi) * d["spacing"], order=order)[0]
        if cond < 1e10:
            return float(lo)
    raise ValueError(f"no threshold below ρ = {max_factor}Δx")


def check_support_threshold(value):
    """Check the smallest support ρ/Δx for an invertible m = 2 moment matrix at the edge node of
    Exercise 6.3 (the node (0.5, 0) on the bottom side of a lattice, Δx = 0.1).

    Parameters
    ----------
    value : float
        ρ/Δx: just above it, M is invertible; at and below it, singular.
    """
    what = "your threshold ρ/Δx"
    if _not_attempted(value, what):
        return False
    v = _number(value, what)
    expected = support_threshold(SUPPORT_63["point"])
    if expected - 1e-9 <= v <= expected + 0.05:
        return _ok(f"ρ must exceed {expected:g}Δx at a node on a straight edge: the nodes at distance "
                   f"{expected:g}Δx bring the third row of nodes into the half disk.")
    interior = support_threshold((0.5, 0.5))
    if abs(v - math.sqrt(2)) < 0.05:
        hint = ("just above √2 Δx the half disk holds 6 nodes — as many as the 6 monomials 1, x, y, x², xy, y² — "
                "but they lie on the two lines y = 0 and y = Δx: the quadratic y(y − Δx) vanishes at all of them, "
                "so they are not unisolvent and M is singular. (√2 is the threshold of an interior node, "
                f"whose 3 × 3 block is unisolvent: {interior:.4g})")
    elif abs(v - 1.0) < 0.05:
        hint = ("just above Δx the support holds only 4 nodes inside the domain (the node and its three "
                "neighbours), fewer than the 6 coefficients of a quadratic")
    elif v < 1.0:
        hint = "below Δx the support holds only the node itself"
    elif 1.0 < v < expected:
        hint = ("count the nodes with positive weight (distance < ρ, the window vanishes at |X| = 1) "
                "and check whether they all lie on two lines")
    elif abs(v - 3.0) < 0.05:
        hint = "3Δx is the library's default (safe on every node set and accurate), not the threshold"
    else:
        hint = f"that is more than needed: at ρ slightly above {expected:g}Δx the moment matrix is already invertible"
    raise ExerciseError(f"{what} is {v:.4g}; expected {expected:.4g} — {hint}.")


# ---------------------------------------------------------------- chapter 7

_DUCT_REFERENCE = {}


def _duct_reference_speed(points):
    """u at points from the curved-P2 FEM reference (n = 32), built once."""
    if "ref" not in _DUCT_REFERENCE:
        from meshfree_lab.reference import fem

        _DUCT_REFERENCE["ref"] = fem.duct_flow(32, element="P2")
    return _DUCT_REFERENCE["ref"].velocity(np.asarray(points, float))[:, 0]


def check_obstacle_speedup(u_top):
    """Check the speed at the top of the obstacle, u(0, 0.5), in units of the inflow speed (Exercise 7.1).

    The expected value comes from the finite element reference (curved P2, n = 32);
    answers within 2 % are accepted.

    Parameters
    ----------
    u_top : float
    """
    what = "your speed at the top of the obstacle"
    if _not_attempted(u_top, what):
        return False
    v = _number(u_top, what)
    expected, wall = _duct_reference_speed([(0.0, 0.5), (0.0, 1.0)])
    if abs(v - expected) < 0.02 * expected:
        return _ok(f"u(0, 0.5) ≈ {expected:.3f}: more than the free stream (1) and more than the unbounded "
                   f"cylinder (2) — the walls confine the flow.")
    if abs(v - 2.0) < 0.02:
        hint = ("2 is the value of the unbounded stream past a cylinder, 1 + R²/y² at y = R; in the duct the "
                "walls squeeze the flow through the gaps, and the speed at the body is higher — evaluate "
                "flow.velocity at (0, 0.5)")
    elif abs(v - 1.0) < 0.02:
        hint = "1 is the inflow speed, far from the obstacle; evaluate at (0, 0.5), on top of the body"
    elif abs(v + expected) < 0.02 * expected:
        hint = "the sign: the velocity is (u, v) = (∂ψ/∂y, −∂ψ/∂x), and the stream goes in the +x direction"
    elif abs(v) < 0.05:
        hint = ("that is about 0: the vertical velocity v (zero on top of the body by symmetry) or the speed at "
                "a stagnation point (±0.5, 0); take the x-component u at (0, 0.5)")
    elif abs(v - wall) < 0.02 * wall:
        hint = f"that is the speed at the wall (0, 1), {wall:.3f}; the maximum sits on the body, at (0, 0.5)"
    else:
        hint = "evaluate flow.velocity(np.array([[0.0, 0.5]])) and take the x-component"
    raise ExerciseError(f"{what} is {v:.4g}; expected about {expected:.3f} — {hint}.")


def check_gap_mean(value):
    """Check the mean speed across the gap 0.5 < y < 1 on x = 0 (Exercise 7.2).

    By (17) ψ = 1 on the wall y = 1 and ψ = 0 on the body, so the flux through the gap
    is 1 and its mean speed is 1/0.5 = 2 exactly.

    Parameters
    ----------
    value : float
    """
    what = "your mean speed across the gap"
    if _not_attempted(value, what):
        return False
    v = _number(value, what)
    psi_wall, psi_body, width = 1.0, 0.0, 1.0 - 0.5
    expected = (psi_wall - psi_body) / width
    if abs(v - expected) < 0.01:
        return _ok(f"the mean is {expected:g}: the flux ψ(0, 1) − ψ(0, 0.5) = 1 through a gap of width 0.5.")
    if 2.4 < v < 2.8:
        hint = ("that is the PEAK speed, at the surface of the body; the mean over the gap is lower — "
                "the flux between the two stream lines divided by the width")
    elif abs(v - 1.0) < 0.02:
        hint = ("1 is the inflow speed (or the flux itself): the flux ψ(0, 1) − ψ(0, 0.5) = 1 passes "
                "through a gap of width 0.5, not 1")
    elif abs(v - 4.0) < 0.04:
        hint = "the gap 0.5 < y < 1 has width 0.5, not 0.25"
    elif abs(v - 0.5) < 0.01:
        hint = "mean speed = flux / width, not width / flux"
    elif 1.7 < v < 1.85:
        hint = "that is the speed at the wall (0, 1), the slowest point of the gap"
    else:
        hint = "use the stream function: the flux between two stream lines is the difference of ψ"
    raise ExerciseError(f"{what} is {v:.4g}; expected {expected:g} — {hint}.")


# ---------------------------------------------------------------- chapter 5

def check_basis_size(k, dim, order):
    """Check k, the number of monomials of degree ≤ m in n variables (Exercise 5.1).

    k is also the least number of neighbours an evaluation point needs for an MLS
    basis of order m (eq. 15): M(x) is k × k and has rank at most the number of neighbours.

    Parameters
    ----------
    k : int
        The student's count.
    dim, order : int
        n and m of the exercise.
    """
    what = f"your number of monomials for n = {dim}, m = {order}"
    if _not_attempted(k, what):
        return False
    v = _number(k, what)
    expected = math.comb(dim + order, dim)
    if v == expected:
        return _ok(f"k = C(n + m, n) = {expected}: M is {expected} × {expected}, so every point needs at least "
                   f"{expected} neighbours — and they must not all lie on the zero set of one polynomial of "
                   f"degree ≤ {order} (a line, a conic, a quadric surface, …).")
    hints = []
    if v == (order + 1) ** dim:
        hints.append(f"(m + 1)ⁿ = {(order + 1) ** dim} counts the tensor-product monomials with each exponent "
                     f"≤ m (like x²y² for m = 2); P_m keeps only those of TOTAL degree β₁ + … + βₙ ≤ m")
    if v == order + 1:
        hints.append(f"m + 1 = {order + 1} is the count in ONE variable (1, x, …, x^m); in {dim}D the mixed "
                     "monomials such as xy count too")
    if v == expected - 1:
        hints.append("one short: the constant monomial 1 (degree 0) is missing")
    if v == 1 + dim * order:
        hints.append(f"1 + n·m = {1 + dim * order} counts the pure powers x_i^j only; the mixed monomials "
                     "(xy, xz, … of degree ≤ m) belong to the basis as well")
    if v == math.comb(dim + order - 1, order):
        hints.append(f"{int(v)} is the number of monomials of degree EXACTLY m; add those of lower degree")
    for d in (2, 3):
        if d != dim and v == math.comb(d + order, d):
            hints.append(f"that is the count in {d}D; here n = {dim}")
    hint = "; ".join(hints) if hints else (
        "list the exponents (β₁, …, βₙ) with β₁ + … + βₙ ≤ m, degree by degree, and count them")
    raise ExerciseError(f"{what} is {v:g}; expected {expected} — {hint}.")


def check_linear_reproduction(max_err, approx, x_test, nodes, rho):
    """Check that an order-1 MLS approximation reproduces f = 2 + 3x − y (Exercise 5.2).

    Default window (1 − |X|)⁴, support radius ``rho``.

    Parameters
    ----------
    max_err : float
        The student's max over the test points of |Σ_I Ψ_I(x) f(x_I) − f(x)|.
    approx : array_like, shape (n_test,)
        The student's Σ_I Ψ_I(x) f(x_I) at the test points.
    x_test : array_like, shape (n_test, 2)
        The evaluation points of the exercise (not the nodes).
    nodes : array_like, shape (n_nodes, 2)
    rho : float
    """
    if _not_attempted(approx, "your MLS values approx") or _not_attempted(max_err, "your maximum error max_err"):
        return False
    from meshfree_lab.mls import shape_functions

    x_test = np.asarray(x_test, float)
    nodes = np.asarray(nodes, float)
    f = lambda p: 2 + 3 * p[:, 0] - p[:, 1]  # noqa: E731
    e = _number(max_err, "your maximum error max_err")
    a = np.asarray(approx.toarray() if hasattr(approx, "toarray") else approx, dtype=float).ravel()
    if a.size == len(nodes) and a.size != len(x_test):
        raise ExerciseError(
            f"approx has {a.size} entries, one per NODE: you evaluated at the nodes. The claim is that "
            f"Σ Ψ_I(x) f(x_I) = f(x) at EVERY x, also between the nodes — evaluate the shape functions at "
            f"the {len(x_test)} points x_test (one row per test point, one column per node).")
    a = _vector(a, len(x_test), "approx")
    own = float(np.max(np.abs(a - f(x_test))))
    if own < 1e-10:
        if not 0 <= e < 1e-10:
            raise ExerciseError(f"your values reproduce f (max |approx − f(x_test)| = {own:.1e}), but you report "
                                f"max_err = {e:.3g}: max_err is the LARGEST |approx − f(x_test)| over the "
                                "test points (an absolute value, not a mean or a signed difference).")
        return _ok(f"max |Σ Ψ_I f(x_I) − f(x)| = {own:.1e}, round-off: MLS of order 1 reproduces every "
                   "linear field exactly, on any cloud where M is invertible (the Shepard functions of "
                   "order 0 do not — try it).")
    ref = {0: shape_functions(x_test, nodes, rho, 0, derivatives=[(0, 0)])[(0, 0)] @ f(nodes)}
    if _same(a, ref[0], rel=1e-9):
        raise ExerciseError(
            f"your values are those of order m = 0 (Shepard functions, Ψ_I = Φ_I / Σ_J Φ_J), with error {own:.2g}: "
            "order 0 reproduces only constants, and its error for a linear field is O(ρ). Use order=1.")
    try:
        ref[2] = shape_functions(x_test, nodes, rho, 2, derivatives=[(0, 0)])[(0, 0)] @ f(nodes)
    except ValueError:
        ref[2] = None
    if ref[2] is not None and _same(a, ref[2], rel=1e-9):
        raise ExerciseError(
            f"you used order m = 2: it reproduces linear fields too, but its 6 × 6 moment matrices on this random "
            f"cloud are worse conditioned and the round-off reaches {own:.1e}. The exercise asks for order=1, the "
            "smallest order that reproduces linear fields.")
    if 0 <= e < 1e-10:
        raise ExerciseError(f"you report max_err = {e:.2g}, but your approx differs from f(x_test) by up to {own:.3g}: "
                            "is your f the exercise's f = 2 + 3x − y, with x = points[:, 0] and "
                            "y = points[:, 1]? And compute max_err from approx and f(x_test).")
    raise ExerciseError(
        f"your values differ from f(x_test) by up to {own:.3g}, far above round-off: approx is the order-1 "
        "MLS operator at the test points applied to the NODAL values f(x_I) — check the field, the points "
        "and the order.")


def check_singular_moment(nodes, cond, x=(0.0, 0.0), rho=1.0):
    """Check a node set whose m = 1 moment matrix is singular at ``x`` (Exercise 5.3).

    The default window (1 − |X|)⁴ with support radius ``rho``: node I has positive
    weight when |x_I − x| < ρ. The set must have at least 3 distinct nodes there
    (k = 3 for m = 1), so that M is singular for the interesting reason — the nodes
    are not unisolvent — and not simply for lack of nodes.

    Parameters
    ----------
    nodes : array_like, shape (N, 2)
        The student's nodes.
    cond : float
        The condition number the student computed with ``mls.moment_condition``.
    x : array_like, shape (2,)
    rho : float
    """
    if _not_attempted(nodes, "your node set my_nodes") or _not_attempted(cond, "your condition number my_cond"):
        return False
    from meshfree_lab.mls import COND_MAX, moment_condition

    try:
        pts = np.asarray(nodes, dtype=float)
    except (TypeError, ValueError):
        raise ExerciseError("my_nodes should be an array of points, shape (N, 2)") from None
    if pts.ndim != 2 or pts.shape[1] != 2 or not np.all(np.isfinite(pts)):
        raise ExerciseError(f"my_nodes should be a finite array of shape (N, 2), got shape {pts.shape}")
    c = float(np.asarray(cond, dtype=float).reshape(-1)[0]) if np.size(cond) == 1 else None
    if c is None:
        raise ExerciseError("my_cond should be a single number: moment_condition(...) returns an array — take [0].")
    x0 = np.asarray(x, float).reshape(1, 2)
    r = np.linalg.norm(pts - x0, axis=1)
    inside = np.unique(np.round(pts[r < rho], 12), axis=0)
    outside = int(np.count_nonzero(r >= rho))
    if len(inside) < 3:
        hint = (f"only {len(inside)} distinct node(s) lie inside the support |x_I − x| < ρ = {rho:g}")
        if outside:
            hint += (f"; {outside} node(s) at distance ≥ ρ get weight Φ = 0 and do not enter M at all "
                     "(the window vanishes at |X| = 1)")
        if len(inside) < len(pts[r < rho]):
            hint += "; coincident nodes count once (they add the same row to V)"
        raise ExerciseError(
            hint + ". With fewer than k = 3 nodes M is singular for the trivial reason; the exercise asks for "
            "at least 3 distinct nodes in the support that still give a singular M.")
    true = float(moment_condition(x0, pts, rho, order=1)[0])
    if true <= COND_MAX:
        try:
            on_conic = float(moment_condition(x0, pts, rho, order=2)[0]) > COND_MAX
        except ValueError:
            on_conic = False
        if true > 1e6:
            hint = ("your nodes are nearly, but not exactly, on a line: M is ill-conditioned, not singular — "
                    "put them exactly on one line, e.g. y = a x + b with one a and b for every node")
        elif on_conic:
            hint = ("your nodes would make M singular for m = 2 (they lie on a conic, or there are fewer than 6), "
                    "but for m = 1 they are unisolvent: a polynomial a + bx + cy vanishes on all of them only if "
                    "they lie on ONE straight line")
        else:
            hint = ("for m = 1 the moment matrix is singular exactly when a non-zero a + bx + cy vanishes at "
                    "every neighbour, i.e. when the neighbours lie on one straight line")
        raise ExerciseError(f"M(x) of your nodes is invertible, cond = {true:.3g} — {hint}.")
    if not (c > COND_MAX):
        raise ExerciseError(
            f"your nodes do make M singular (the library finds cond = {true:.3g}), but you report my_cond = {c:.3g}: "
            f"compute it with moment_condition(x, my_nodes, {rho:g}, order=1) at x = ({x0[0, 0]:g}, {x0[0, 1]:g}) "
            "— with the right order and support radius.")
    return _ok(f"{len(inside)} distinct nodes in the support and cond M = {true:.1e} > 1e12: enough nodes, "
               "but not P₁-unisolvent — the linear function vanishing on their line is in the kernel of M.")


def check_fast_factor(factor, alpha, rho):
    """Check the factor that turns a row of M⁻¹ P_m Φ into Kim & Kim's Ψ^[α] (Exercise 5.4).

    The row of monomial ξ^α of M⁻¹(X) P_m((X_I − X)/ρ) Φ_ρ is ρ^|α|/α! · Ψ_I^[α]; the
    factor is α!/ρ^|α| (section 4, shift X_I − X).

    Parameters
    ----------
    factor : float
        The student's factor.
    alpha : tuple of int
    rho : float
    """
    what = f"your factor for Ψ^[{','.join(map(str, alpha))}]"
    if _not_attempted(factor, what):
        return False
    v = _number(factor, what)
    order = sum(alpha)
    afact = float(np.prod([math.factorial(a) for a in alpha]))
    expected = afact / rho**order
    if _close(v, expected, rel=1e-6):
        return _ok(f"α!/ρ^|α| = {afact:g}/ρ^{order} = {expected:.6g} — the rule of the left-hand factors of the "
                   "printed m = 2 vector, inverted.")
    hints = []
    if _close(v, -expected, rel=1e-6):
        if order % 2:
            hints.append("the sign: |α| is odd, and with the shift X − X_I of section 3.1 the odd derivatives "
                         "flip sign; section 4 (and the library) use P((X_I − X)/ρ)")
        else:
            hints.append("the sign: α!/ρ^|α| is positive")
    if math.factorial(order) != afact and _close(v, math.factorial(order) / rho**order, rel=1e-6):
        hints.append(f"α! is the product α₁! α₂! = {afact:g}, not |α|! = {math.factorial(order)}")
    if _close(v, 1 / rho**order, rel=1e-6) and afact != 1:
        hints.append(f"the α! = {afact:g} is missing: the Taylor coefficient of ξ^α is ρ^|α| ∂^α u / α!")
    if _close(v, rho**order / afact, rel=1e-6):
        hints.append(f"inverted: ρ^|α|/α! = {rho**order / afact:.4g} is what MULTIPLIES Ψ^[α] on the left "
                     "of the printed vector; to get Ψ^[α] divide by it")
    for p in range(0, order):
        for c in (1.0, afact):
            if _close(v, c / rho**p, rel=1e-6) and not hints:
                hints.append(f"the power of ρ: a monomial of degree |α| = {order} in (X_I − X)/ρ carries "
                             f"ρ^−{order} (don't copy the printed (x_I − x)²/ρ, which has the wrong power)")
    hint = "; ".join(hints) if hints else (
        "the row of ξ^α equals (ρ^|α|/α!) Ψ^[α]: compare it with the library's Ψ^[α] at the same point")
    raise ExerciseError(f"{what} is {v:.5g}; expected {expected:.5g} — {hint}.")


# ---------------------------------------------------------------- chapter 4

#: the functions of Exercise 4.1: u and v in H¹₀ of the unit square (sympy strings in x, y)
WEAK_41 = {"u": "x*(1 - x)*y*(1 - y)", "v": "x**2*(1 - x)*y*(1 - y)**2"}


@functools.lru_cache(maxsize=1)
def _weak_41_terms():
    """Exact ∫∇u·∇v, ∫u v, ∫u_x v_x (rationals) and ⟨−∇²u, v⟩ for WEAK_41 on the unit square."""
    import sympy as sp

    x, y = sp.symbols("x y", real=True)
    u, v = (sp.sympify(WEAK_41[k], locals={"x": x, "y": y}) for k in ("u", "v"))
    def integral(e):
        return sp.integrate(sp.expand(e), (x, 0, 1), (y, 0, 1))

    gx = integral(sp.diff(u, x) * sp.diff(v, x))
    gy = integral(sp.diff(u, y) * sp.diff(v, y))
    mass = integral(u * v)
    return float(gx), float(gy), float(mass)


def check_weak_form(a_uv, f_v):
    """Check A(u, v) and ⟨f, v⟩ for the functions of Exercise 4.1 (eqs. 11 and 14).

    u, v = ``WEAK_41`` on the unit square, f = −∇²u + u (the source of (11) for this u),
    A(u, v) = ∫(∇u·∇v + u v), ⟨f, v⟩ = ∫ f v.  Both equal 7/1200: (14) holds because
    v vanishes on Γ.

    Parameters
    ----------
    a_uv, f_v : float or sympy number
        The student's A(u, v) and ⟨f, v⟩.
    """
    if _not_attempted(a_uv, "your A(u, v), a_uv") or _not_attempted(f_v, "your <f, v>, f_v"):
        return False
    a = _number(a_uv, "a_uv = A(u, v)")
    b = _number(f_v, "f_v = <f, v>")
    gx, gy, mass = _weak_41_terms()
    grad = gx + gy
    right = grad + mass
    ok_a, ok_b = _close(a, right, 1e-8), _close(b, right, 1e-8)
    if ok_a and ok_b:
        return _ok(f"A(u, v) = <f, v> = 7/1200 = {right:.6g}: integrating −∇²u v by parts moved one derivative "
                   "onto v, and the boundary term vanished because v = 0 on Γ.")
    hints = []
    for val, name, ok in ((a, "a_uv", ok_a), (b, "f_v", ok_b)):
        if ok:
            continue
        if _close(val, grad, 1e-8):
            if name == "a_uv":
                hints.append("a_uv = ∫∇u·∇v only: you dropped the u v term of A(u, v) — the reaction term "
                             "+u of (11) becomes +∫u v in (14)")
            else:
                hints.append("f_v = <−∇²u, v>: that is f of the Poisson problem −∇²u = f; the source of (11) is "
                             "f = −∇²u + u")
        elif _close(val, mass - grad, 1e-8):
            hints.append(f"{name} = ∫u v − ∫∇u·∇v: a sign error — ∫(−∇²u) v = +∫∇u·∇v − ∮∂u/∂n v "
                         "(Green's identity), so the gradient term enters with a PLUS sign; check also that "
                         "f = −∇²u + u (with ∇²u = u_xx + u_yy, not its negative)")
        elif _close(val, grad - mass, 1e-8):
            hints.append(f"{name} = ∫∇u·∇v − ∫u v: the u v term has the wrong sign — (11) is −∇²u + u = f")
        elif _close(val, gx + mass, 1e-8) or _close(val, gy + mass, 1e-8):
            hints.append(f"{name} has only one of the two derivative terms: "
                         + ("∇u·∇v = u_x v_x + u_y v_y" if name == "a_uv" else "∇²u = u_xx + u_yy"))
        elif _close(val, mass, 1e-8):
            hints.append(f"{name} = ∫u v alone: the gradient term ∫∇u·∇v is missing")
    if ok_a != ok_b and not hints:
        wrong = "f_v" if ok_a else "a_uv"
        hints.append(f"{'a_uv' if ok_a else 'f_v'} is right, {wrong} is not — (14) says they must agree")
    hint = "; ".join(hints) if hints else (
        "integrate over the unit square (0 < x < 1, 0 < y < 1) with the exercise's u and v, "
        "f = −(u_xx + u_yy) + u")
    raise ExerciseError(f"a_uv = {a:.6g}, f_v = {b:.6g}; both should be {right:.6g} — {hint}.")


def check_kronecker_defect(value, nodes, rho, order=1, window=None):
    """Check max_IJ |Ψ_I(x_J) − δ_IJ| for a node set (Exercise 4.2, claim no-kronecker-delta).

    The checker recomputes the MLS values at the nodes with
    ``meshfree_lab.galerkin.shape_matrices`` (window parameter ``rho``, basis order
    ``order``, default window the quartic spline of the chapter).

    Parameters
    ----------
    value : float
        The student's defect.
    nodes : array_like, shape (N, 2)
    rho : float
    order : int
    window : Kernel, optional
    """
    if _not_attempted(value, "your Kronecker-delta defect, defect"):
        return False
    from meshfree_lab.galerkin import shape_matrices
    from meshfree_lab.kernels import QuarticSpline

    v = _number(value, "defect")
    window = QuarticSpline(2) if window is None else window
    pts = np.asarray(nodes, dtype=float)

    def matrix(m):
        return shape_matrices(pts, pts, rho, m, window, where="nodes", gradients=False)[(0, 0)].toarray()

    s = matrix(order)
    d = s - np.eye(len(pts))
    right = float(np.max(np.abs(d)))
    if _close(v, right, 1e-8):
        return _ok(f"max |Ψ_I(x_J) − δ_IJ| = {right:.4f}: O(1), the MLS functions do not interpolate, and "
                   "setting the coefficients u_I of the boundary nodes does not set u^h on Γ.")
    off = d - np.diag(np.diag(d))
    candidates = [
        (float(np.max(d)), ("you took the largest SIGNED difference; the largest deviation is negative "
                            "(Ψ_I(x_I) < 1 at the node itself): take the absolute value")),
        (float(np.max(np.abs(s))), ("that is max |Ψ_I(x_J)|: you did not subtract δ_IJ (the identity "
                                    "matrix, np.eye(N))")),
        (float(np.max(np.abs(s - 1.0))), ("δ_IJ is 1 only for I = J and 0 otherwise: subtract the identity "
                                          "matrix, not 1 from every entry")),
        (float(np.max(np.abs(off))), ("you left out the diagonal I = J, where Ψ_I(x_I) ≠ 1 gives the "
                                      "largest deviation")),
        (float(np.max(np.abs(np.diag(d)))) if np.max(np.abs(off)) > np.max(np.abs(np.diag(d))) else None,
         "you looked only at the diagonal; some off-diagonal Ψ_I(x_J) is larger"),
    ]
    for m in {1, 2} - {order}:
        try:
            candidates.append((float(np.max(np.abs(matrix(m) - np.eye(len(pts))))),
                               f"that is the defect of the basis of order m = {m}; the exercise asks for m = {order}"))
        except ValueError:
            pass
    hints = [msg for val, msg in candidates if val is not None and _close(v, val, 1e-8)]
    hint = "; or ".join(hints[:2]) if hints else (
        "evaluate the shape functions AT THE NODES (points = nodes) with the exercise's ρ, order and window, "
        "and take max over all I, J of |Ψ_I(x_J) − δ_IJ|")
    raise ExerciseError(f"your defect is {v:.4g}; expected {right:.4g} — {hint}.")


#: the integrand of Exercise 4.3 on the unit square: ∇u·∇v + u v for u = x³ y, v = x⁴ (1 + y)
GAUSS_43 = {"u": "x**3*y", "v": "x**4*(1 + y)", "degree_x": 7, "degree_y": 2}


def check_gauss_points(n):
    """Check the smallest n for which the n × n Gauss–Legendre rule is exact (Exercise 4.3).

    The integrand ∇u·∇v + u v of ``GAUSS_43`` has degree 7 in x and 2 in y (total degree 9);
    an n-point Gauss–Legendre rule is exact up to degree 2n − 1 in each variable of the
    tensor rule, so n = 4.

    Parameters
    ----------
    n : int
        The student's number of points per direction.
    """
    if _not_attempted(n, "your number of Gauss points per direction, n_exact"):
        return False
    v = _number(n, "n_exact")
    if v != round(v) or v < 1:
        raise ExerciseError(f"n_exact = {v:g}: the number of Gauss points per direction is a positive integer")
    v = round(v)
    dx, dy = GAUSS_43["degree_x"], GAUSS_43["degree_y"]
    right = (max(dx, dy) + 2) // 2
    if v == right:
        return _ok(f"n = {right}: the {right}-point rule is exact to degree 2·{right} − 1 = {2 * right - 1} ≥ {dx} "
                   f"in x (and {dy} in y); {right - 1} points reach only degree {2 * right - 3}.")
    total = dx + dy
    hints = {
        dx: f"{dx} is the degree in x, not the number of points: n Gauss points integrate degree 2n − 1",
        dx + 1: f"{dx + 1} points is what an interpolatory rule with FIXED (e.g. equidistant) points needs for "
                f"degree {dx}; Gauss points are chosen freely, which doubles the exactness to 2n − 1",
        2 * dx - 1: f"2·{dx} − 1 = {2 * dx - 1}: you applied 2n − 1 to the degree; solve 2n − 1 ≥ {dx} for n",
        (total + 2) // 2: f"you used the total degree {total}; the tensor-product rule is exact for "
                          f"x^a y^b with a ≤ 2n − 1 and b ≤ 2n − 1 separately, so the degree per variable counts",
        total: f"{total} is the total degree, and n Gauss points integrate degree 2n − 1 per variable",
    }
    if v < right:
        msg = hints.get(v, f"{v} points integrate exactly only up to degree {2 * v - 1} per variable, "
                           f"and the integrand has degree {dx} in x: compare with the exact integral")
    else:
        msg = hints.get(v, f"{v} points are exact, but not the smallest number; try fewer and compare with the "
                           "exact integral")
    verdict = "that rule is not exact" if v < right else "that rule is exact, but not the smallest one"
    raise ExerciseError(f"n_exact = {v}; {verdict} — {msg}.")



# ---------------------------------------------------------------- chapter 8

def check_energy_pairing(factor, drift_full=None, drift_half=None):
    """Exercise 8.1: the factor c of Π_ij in the energy equation (10') that conserves energy.

    Parameters
    ----------
    factor : float
        The student's c in dE_i/dt = Σ_j m_j (σ_i/ρ_i² + c Π_ij)(U_i − U_j)·∇_iW_ij.
    drift_full, drift_half : float, optional
        The relative energy drifts the student measured with the printed (c = 1) and the
        corrected pairing; checked for plausibility.
    """
    if _not_attempted(factor, "your factor c in front of Π_ij"):
        return False
    c = _number(factor, "factor")
    if drift_full is not None and drift_half is not None:
        df, dh = abs(_number(drift_full, "drift_full")), abs(_number(drift_half, "drift_half"))
        if not df > 10 * dh:
            raise ExerciseError(
                f"your drifts are {df:.2e} (printed) and {dh:.2e} (corrected): the printed pairing should "
                "drift by far more; did you pass energy_pairing='full' for the printed form?")
    if math.isclose(c, 0.5):
        return _ok("c = 1/2: the momentum equation (8') carries the full Π_ij, and the work of the pair "
                   "force is shared equally by the two particles, so each gets half the heating.")
    if math.isclose(c, 1.0):
        raise ExerciseError(
            "c = 1 is the form printed in (10'): with the full Π_ij in (8') as well, the shock heating is "
            "counted twice and the total energy grows (about 0.6 % over a Sod run, independent of Δt)")
    if math.isclose(c, 0.0):
        raise ExerciseError(
            "c = 0 drops the viscous heating: kinetic energy removed by Π_ij in (8') then disappears, the "
            "total energy falls and the shock produces no entropy")
    if math.isclose(c, 2.0):
        raise ExerciseError("c = 2 counts the heating four times over; the pair force's work is split, not doubled")
    raise ExerciseError(f"c = {c:g}; work out the rate of change of Σ m_i(½U_i² + E_i) with (8') and (10').")


def check_rkpm_reference(number):
    """Exercise 8.2: the entry of the paper's list that is the reproducing kernel particle method paper."""
    if _not_attempted(number, "your reference number"):
        return False
    v = _number(number, "reference number")
    if v != round(v) or not 1 <= v <= 29:
        raise ExerciseError(f"{v:g} is not an entry of the list [1]-[29]")
    v = int(round(v))
    if v == 17:
        return _ok("[17] Liu, Jun, Zhang 1995, 'Reproducing kernel particle methods' ([18] applies RKPM to "
                   "structural dynamics).")
    hints = {
        14: "that is what section 1 prints, but [14] is Li & Liu's reproducing kernel hierarchical partition "
            "of unity (1999): read the titles in the list",
        15: "that is what section 1 prints, but [15] is part II of Li & Liu's hierarchical partition of unity",
        18: "[18] is RKPM applied to structural dynamics; the paper that introduces the method comes first",
        19: "[19] is the moving least square reproducing kernel method (MLSRK), the later generalisation",
        16: "[16] is Li & Liu's book (2004), not the paper that introduced RKPM",
    }
    raise ExerciseError(f"[{v}] — " + hints.get(v, "read the titles of the list: look for 'Reproducing kernel "
                                                   "particle methods'") + ".")
