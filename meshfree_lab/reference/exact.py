"""Manufactured solutions: a sympy expression for u turned into numpy callables.

The reference never imports a method it checks: f is derived symbolically from u
by the differential operator, then lambdified.  Points are arrays of shape
(N, dim); the symbols are ``x`` (1D), ``x, y`` (2D) or ``x, y, z`` (3D).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

__all__ = ["Manufactured", "manufactured", "OPERATORS", "SYMBOLS"]

SYMBOLS = sp.symbols("x y z", real=True)


def _laplacian(u, xs):
    return sum(sp.diff(u, s, 2) for s in xs)


#: name -> (description, f(u, symbols))
OPERATORS = {
    "poisson": ("f = −Δu (section 4)", lambda u, xs: -_laplacian(u, xs)),
    "reaction_diffusion": ("f = −Δu + u (eq. 11)", lambda u, xs: -_laplacian(u, xs) + u),
    "laplace": ("f = Δu", lambda u, xs: _laplacian(u, xs)),
}


def _vectorise(expr, xs):
    fn = sp.lambdify(xs, expr, modules="numpy")

    def call(points):
        pts = np.asarray(points, dtype=float)
        if pts.ndim == 1 and len(xs) == 1:
            pts = pts[:, None]
        if pts.ndim != 2 or pts.shape[1] != len(xs):
            raise ValueError(f"points must have shape (N, {len(xs)}), got {pts.shape}")
        out = fn(*pts.T)
        return np.broadcast_to(np.asarray(out, dtype=float), (len(pts),)).copy()

    return call


@dataclass(frozen=True)
class Manufactured:
    """A manufactured solution and its data.

    Attributes
    ----------
    u_expr, f_expr : sympy.Expr
    grad_expr : tuple of sympy.Expr
    symbols : tuple of sympy.Symbol
    operator : str
    """

    u_expr: sp.Expr
    f_expr: sp.Expr
    grad_expr: tuple
    symbols: tuple
    operator: str

    @property
    def dim(self):
        return len(self.symbols)

    def u(self, points):
        """u at points of shape (N, dim) → (N,)."""
        return self._u(points)

    def f(self, points):
        """Right-hand side f at points (N, dim) → (N,)."""
        return self._f(points)

    def grad(self, points):
        """∇u at points (N, dim) → (N, dim)."""
        return np.stack([g(points) for g in self._grad], axis=1)

    def normal_derivative(self, points, normals):
        """∂u/∂n = ∇u · n at points (N, dim) with unit normals (N, dim) → (N,)."""
        return np.einsum("nk,nk->n", self.grad(points), np.asarray(normals, dtype=float))

    def __post_init__(self):
        object.__setattr__(self, "_u", _vectorise(self.u_expr, self.symbols))
        object.__setattr__(self, "_f", _vectorise(self.f_expr, self.symbols))
        object.__setattr__(self, "_grad", tuple(_vectorise(g, self.symbols) for g in self.grad_expr))


def manufactured(u_expr, operator="poisson", dim=None):
    """Build a manufactured solution from a sympy expression.

    Parameters
    ----------
    u_expr : sympy.Expr or str
        The exact solution in the symbols x, y, z (a string is parsed by sympy).
    operator : str or callable
        ``"poisson"`` (f = −Δu), ``"reaction_diffusion"`` (f = −Δu + u, the model
        problem (11)), ``"laplace"`` (f = Δu), or a callable ``op(u, symbols)``
        returning the sympy expression of f.
    dim : int, optional
        Spatial dimension; by default the highest of x, y, z that appears
        (at least 1).

    Returns
    -------
    Manufactured
    """
    if isinstance(u_expr, str):
        u_expr = sp.sympify(u_expr, locals={s.name: s for s in SYMBOLS})
    u_expr = sp.sympify(u_expr)
    # map any plain symbols named x, y, z onto the real ones used here
    u_expr = u_expr.subs({sp.Symbol(s.name): s for s in SYMBOLS})
    free = {s.name for s in u_expr.free_symbols}
    unknown = free - {"x", "y", "z"}
    if unknown:
        raise ValueError(f"u_expr may use only x, y, z; it also uses {sorted(unknown)}")
    if dim is None:
        dim = max([1] + [i + 1 for i, s in enumerate(SYMBOLS) if s.name in free])
    if dim not in (1, 2, 3):
        raise ValueError(f"dim must be 1, 2 or 3 (got {dim})")
    xs = SYMBOLS[:dim]
    if callable(operator):
        name, op = getattr(operator, "__name__", "custom"), operator
    elif operator in OPERATORS:
        name, op = operator, OPERATORS[operator][1]
    else:
        raise ValueError(f"unknown operator {operator!r}; choose one of {sorted(OPERATORS)} or pass a callable")
    f_expr = sp.simplify(op(u_expr, xs))
    grad = tuple(sp.diff(u_expr, s) for s in xs)
    return Manufactured(u_expr, f_expr, grad, xs, name)
