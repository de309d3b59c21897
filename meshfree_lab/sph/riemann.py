"""Exact solution of the Riemann problem of the 1D Euler equations (ideal gas).

The reference for the Sod shock tube of ``book/03_sph_dynamics.ipynb``.  The
solver follows the classical construction (Toro, *Riemann Solvers and Numerical
Methods for Fluid Dynamics*, ch. 4): the pressure p* between the two nonlinear
waves is the root of

    f(p) = f_L(p) + f_R(p) + (u_R − u_L) = 0,

    f_K(p) = (p − p_K) √(A_K / (p + B_K))                       p > p_K  (shock)
           = 2 c_K / (γ − 1) · ((p / p_K)^((γ−1)/(2γ)) − 1)     p ≤ p_K  (rarefaction)

with A_K = 2 / ((γ + 1) ρ_K), B_K = (γ − 1)/(γ + 1) p_K and c_K = √(γ p_K / ρ_K).
f is monotone increasing and concave, so after one step from the two-rarefaction
guess Newton's method climbs monotonically to the root (safeguarded by bisection).  Then
u* = (u_L + u_R)/2 + (f_R(p*) − f_L(p*))/2 and the solution is sampled on the
similarity variable ξ = (x − x0)/t for every wave configuration (shock or
rarefaction on each side, left- or right-moving contact).  Initial data that
would open a vacuum, u_R − u_L ≥ 2 (c_L + c_R)/(γ − 1), are rejected.

Nothing here imports the SPH code it is used to check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StarState", "star_state", "exact"]


def _state(name, s):
    try:
        rho, u, p = (float(v) for v in s)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a triple (rho, u, p) of numbers, got {s!r}") from None
    if not np.isfinite([rho, u, p]).all():
        raise ValueError(f"{name} = {s!r} contains non-finite values")
    if rho <= 0:
        raise ValueError(f"{name}: density must be positive (got rho = {rho}); vacuum states are not supported")
    if p <= 0:
        raise ValueError(f"{name}: pressure must be positive (got p = {p})")
    return rho, u, p


def _gamma(gamma):
    g = float(gamma)
    if not np.isfinite(g) or g <= 1.0:
        raise ValueError(f"gamma must be > 1 for an ideal gas (got {gamma!r}); air is 1.4")
    return g


def _f_side(p, rho, pk, g):
    """f_K(p) and f_K'(p) for one side (scalar p)."""
    c = np.sqrt(g * pk / rho)
    if p > pk:
        a = 2.0 / ((g + 1.0) * rho)
        b = (g - 1.0) / (g + 1.0) * pk
        s = np.sqrt(a / (p + b))
        return (p - pk) * s, s * (1.0 - 0.5 * (p - pk) / (p + b))
    ratio = p / pk
    f = 2.0 * c / (g - 1.0) * (ratio ** ((g - 1.0) / (2.0 * g)) - 1.0)
    df = ratio ** (-(g + 1.0) / (2.0 * g)) / (rho * c)
    return f, df


@dataclass(frozen=True)
class StarState:
    """The star region between the two nonlinear waves.

    Attributes
    ----------
    p, u : float
        Pressure and velocity of the star region.
    rho_left, rho_right : float
        Densities left and right of the contact.
    left_wave, right_wave : str
        ``"shock"`` or ``"rarefaction"``.
    iterations : int
        Newton iterations used.
    """

    p: float
    u: float
    rho_left: float
    rho_right: float
    left_wave: str
    right_wave: str
    iterations: int


def star_state(left, right, gamma=1.4, tol=1e-14, max_iter=100):
    """Pressure and velocity in the star region (Newton iteration on f(p) = 0).

    Parameters
    ----------
    left, right : sequence of 3 floats
        (ρ, u, p) left and right of the initial discontinuity; ρ, p > 0.
    gamma : float
        Ratio of specific heats, > 1.
    tol : float
        Relative change of p at which Newton stops.
    max_iter : int

    Returns
    -------
    StarState

    Raises
    ------
    ValueError
        Non-positive density or pressure, γ ≤ 1, or data that generate vacuum.
    """
    rl, ul, pl = _state("left", left)
    rr, ur, pr = _state("right", right)
    g = _gamma(gamma)
    cl, cr = np.sqrt(g * pl / rl), np.sqrt(g * pr / rr)
    du = ur - ul
    if 2.0 * (cl + cr) / (g - 1.0) <= du:
        raise ValueError(
            "these data generate a vacuum: u_R − u_L = "
            f"{du:.6g} ≥ 2(c_L + c_R)/(γ − 1) = {2.0 * (cl + cr) / (g - 1.0):.6g}; "
            "the exact solver handles non-vacuum data only (reduce the velocity jump)"
        )

    def f(p):
        fl, dfl = _f_side(p, rl, pl, g)
        fr, dfr = _f_side(p, rr, pr, g)
        return fl + fr + du, dfl + dfr

    # two-rarefaction guess: exact when both waves are rarefactions and at or above the
    # root otherwise (a shock branch lies above the rarefaction formula); f is concave,
    # so the first Newton step lands at or below the root and the rest climb monotonically
    z = (g - 1.0) / (2.0 * g)
    p = ((cl + cr - 0.5 * (g - 1.0) * du) / (cl / pl**z + cr / pr**z)) ** (1.0 / z)
    lo, hi = 0.0, np.inf
    it = 0
    for it in range(1, max_iter + 1):
        fp, dfp = f(p)
        if fp == 0.0:
            break
        if fp < 0:
            lo = max(lo, p)
        else:
            hi = min(hi, p)
        p_new = p - fp / dfp
        if abs(p_new - p) <= tol * 0.5 * (p_new + p):
            p = p_new
            break
        if not lo < p_new < hi:  # safeguard (never needed for smooth data): bisect
            p_new = 0.5 * (lo + hi) if np.isfinite(hi) else 2.0 * p
        p = p_new
    else:  # pragma: no cover - f is smooth, monotone and concave: Newton does not stall
        raise RuntimeError("Newton iteration for p* did not converge")
    fl, _ = _f_side(p, rl, pl, g)
    fr, _ = _f_side(p, rr, pr, g)
    u = 0.5 * (ul + ur) + 0.5 * (fr - fl)
    gm = (g - 1.0) / (g + 1.0)

    def rho_star(rho, pk):
        if p > pk:
            return rho * (p / pk + gm) / (gm * p / pk + 1.0)
        return rho * (p / pk) ** (1.0 / g)

    return StarState(
        p=float(p),
        u=float(u),
        rho_left=float(rho_star(rl, pl)),
        rho_right=float(rho_star(rr, pr)),
        left_wave="shock" if p > pl else "rarefaction",
        right_wave="shock" if p > pr else "rarefaction",
        iterations=it,
    )


def exact(x, t, left, right, gamma=1.4, x0=0.0):
    """Exact solution of the Riemann problem at positions ``x`` and time ``t``.

    Parameters
    ----------
    x : array_like, shape (n,)
        Positions.
    t : float
        Time, >= 0 (at t = 0 the initial data are returned).
    left, right : sequence of 3 floats
        (ρ, u, p) for x < x0 and x > x0; ρ, p > 0.
    gamma : float
        Ratio of specific heats, > 1.
    x0 : float
        Position of the initial discontinuity.

    Returns
    -------
    rho, u, p, e : ndarray, shape (n,) each
        Density, velocity, pressure and specific internal energy e = p/((γ − 1) ρ).

    Raises
    ------
    ValueError
        Non-positive density or pressure, γ ≤ 1, t < 0, non-finite x, or vacuum
        generation.
    """
    rl, ul, pl = _state("left", left)
    rr, ur, pr = _state("right", right)
    g = _gamma(gamma)
    t = float(t)
    if not np.isfinite(t) or t < 0:
        raise ValueError(f"t must be a finite time >= 0 (got {t})")
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("x contains non-finite positions")
    shape = x.shape
    x = x.ravel()
    if t == 0.0:
        is_left = x < x0
        rho = np.where(is_left, rl, rr)
        u = np.where(is_left, ul, ur)
        p = np.where(is_left, pl, pr)
        return tuple(a.reshape(shape) for a in (rho, u, p, p / ((g - 1.0) * rho)))

    st = star_state(left, right, g)
    xi = (x - x0) / t
    rho = np.empty_like(xi)
    u = np.empty_like(xi)
    p = np.empty_like(xi)
    gm = (g - 1.0) / (g + 1.0)

    def side(mask_side, rk, uk, pk, rho_star, sgn):
        """Fill the points on one side of the contact; sgn = −1 left, +1 right."""
        ck = np.sqrt(g * pk / rk)
        xs = xi[mask_side]
        r = np.empty_like(xs)
        v = np.empty_like(xs)
        q = np.empty_like(xs)
        if st.p > pk:  # shock
            s = uk + sgn * ck * np.sqrt((g + 1.0) / (2.0 * g) * st.p / pk + (g - 1.0) / (2.0 * g))
            outside = sgn * (xs - s) > 0
            r[:], v[:], q[:] = rho_star, st.u, st.p
            r[outside], v[outside], q[outside] = rk, uk, pk
        else:  # rarefaction: head moves at u_K ∓ c_K, tail at u* ∓ c*
            cs = ck * (st.p / pk) ** ((g - 1.0) / (2.0 * g))
            head = uk + sgn * ck
            tail = st.u + sgn * cs
            outside = sgn * (xs - head) > 0
            inside = sgn * (xs - tail) <= 0
            fan = ~outside & ~inside
            r[:], v[:], q[:] = rho_star, st.u, st.p
            r[outside], v[outside], q[outside] = rk, uk, pk
            xf = xs[fan]
            # inside the fan: c = 2/(γ+1) c_K ∓ (γ−1)/(γ+1) (u_K − ξ) (upper sign left)
            c = 2.0 / (g + 1.0) * ck - sgn * gm * (uk - xf)
            v[fan] = 2.0 / (g + 1.0) * (-sgn * ck + 0.5 * (g - 1.0) * uk + xf)
            r[fan] = rk * (c / ck) ** (2.0 / (g - 1.0))
            q[fan] = pk * (c / ck) ** (2.0 * g / (g - 1.0))
        rho[mask_side], u[mask_side], p[mask_side] = r, v, q

    is_left = xi < st.u
    side(is_left, rl, ul, pl, st.rho_left, -1.0)
    side(~is_left, rr, ur, pr, st.rho_right, +1.0)
    e = p / ((g - 1.0) * rho)
    return tuple(a.reshape(shape) for a in (rho, u, p, e))
