"""scikit-fem reference solutions for −∇·∇u + c u = f with Dirichlet and Neumann data.

The finite element method is the familiar reference that every meshfree result in
the book is compared with.  This module uses scikit-fem only (Lagrange P1 and P2
triangles); it imports nothing of the meshfree methods it checks.

Callables take points of shape (N, 2) and return values of shape (N,); the
Neumann datum takes ``(points, normals)``, both (N, 2), and returns ∂u/∂n (N,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import (
    Basis,
    BilinearForm,
    ElementTriP1,
    ElementTriP2,
    FacetBasis,
    Functional,
    LinearForm,
    MeshTri,
    condense,
    solve as skfem_solve,
)
from skfem.helpers import dot, grad

__all__ = ["FemSolution", "solve", "square_mesh", "ELEMENTS"]

ELEMENTS = {"P1": ElementTriP1, "P2": ElementTriP2}


def square_mesh(n, lower=(0.0, 0.0), upper=(1.0, 1.0)):
    """A structured triangle mesh of a rectangle with ``n`` cells per side (2n² triangles)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive integer number of cells per side (got {n!r})")
    xs = np.linspace(lower[0], upper[0], n + 1)
    ys = np.linspace(lower[1], upper[1], n + 1)
    return MeshTri.init_tensor(xs, ys)


def _pointwise(fn, x):
    """Apply fn(points (N, 2)) to scikit-fem's quadrature array x of shape (2, ...)."""
    flat = x.reshape(x.shape[0], -1).T
    return np.asarray(fn(flat), dtype=float).reshape(x.shape[1:])


@dataclass
class FemSolution:
    """A finite element solution that can be evaluated anywhere in the mesh.

    Attributes
    ----------
    mesh : skfem.MeshTri
    basis : skfem.Basis
    coefficients : ndarray, shape (n_dofs,)
    element : str
        ``"P1"`` or ``"P2"``.
    """

    mesh: object
    basis: object
    coefficients: np.ndarray
    element: str

    @property
    def n_dofs(self):
        return int(self.basis.N)

    def _probe(self, points):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise ValueError(f"points must have shape (N, 2), got {pts.shape}")
        x = pts.T
        try:
            cells = self.mesh.element_finder(mapping=self.basis.mapping)(*x)
        except ValueError as exc:
            raise ValueError(f"some points lie outside the mesh: {exc}") from None
        loc = self.basis.mapping.invF(x[:, :, None], tind=cells)
        fields = [self.basis.elem.gbasis(self.basis.mapping, loc, k, tind=cells)[0]
                  for k in range(self.basis.Nbfun)]
        dofs = self.basis.element_dofs[:, cells]  # (Nbfun, N)
        return fields, dofs

    def u(self, points):
        """u_h at points (N, 2) → (N,)."""
        fields, dofs = self._probe(points)
        c = self.coefficients
        return sum(c[dofs[k]] * np.asarray(f)[:, 0] for k, f in enumerate(fields))

    def grad(self, points):
        """∇u_h at points (N, 2) → (N, 2) (piecewise, from the element containing each point)."""
        fields, dofs = self._probe(points)
        c = self.coefficients
        g = sum(c[dofs[k]] * f.grad[:, :, 0] for k, f in enumerate(fields))
        return g.T

    def errors(self, u_exact, grad_exact):
        """L2 and H1-seminorm errors against exact callables, by quadrature on the mesh.

        Returns
        -------
        (float, float)
            ‖u − u_h‖_L2 and ‖∇u − ∇u_h‖_L2.
        """
        uh = self.basis.interpolate(self.coefficients)

        @Functional
        def l2(w):
            return (_pointwise(u_exact, w.x) - w.uh) ** 2

        @Functional
        def h1(w):
            gx = _pointwise(lambda p: grad_exact(p)[:, 0], w.x)
            gy = _pointwise(lambda p: grad_exact(p)[:, 1], w.x)
            return (gx - w.uh.grad[0]) ** 2 + (gy - w.uh.grad[1]) ** 2

        return (float(np.sqrt(l2.assemble(self.basis, uh=uh))),
                float(np.sqrt(h1.assemble(self.basis, uh=uh))))


def solve(mesh, f, *, reaction=0.0, dirichlet=None, dirichlet_where=None, neumann=None,
          element="P2", intorder=None):
    """Solve −Δu + c u = f with u = g on Γ_D and ∂u/∂n = h on Γ_N by Lagrange FEM.

    Parameters
    ----------
    mesh : skfem.MeshTri
    f : callable
        Source, points (N, 2) → (N,).
    reaction : float
        c ≥ 0: 0 for Poisson (section 4), 1 for the model problem (11).
    dirichlet : callable, optional
        g, points (N, 2) → (N,); default 0 (the boundary condition (12)).
    dirichlet_where : callable, optional
        Selects the Dirichlet facets: called with facet midpoints (M, 2), returns a
        boolean mask (M,).  Default: the whole boundary is Dirichlet.
    neumann : callable, optional
        h, called as ``h(points, normals)`` with (N, 2) arrays → (N,), on the
        boundary facets that are not Dirichlet.  Required if there are any.
    element : {"P1", "P2"}
    intorder : int, optional
        Quadrature order (default: twice the element order plus 2).

    Returns
    -------
    FemSolution
    """
    if element not in ELEMENTS:
        raise ValueError(f"element must be one of {sorted(ELEMENTS)}, got {element!r}")
    if reaction < 0:
        raise ValueError(f"reaction must be non-negative (got {reaction})")
    degree = 1 if element == "P1" else 2
    intorder = 2 * degree + 2 if intorder is None else intorder
    basis = Basis(mesh, ELEMENTS[element](), intorder=intorder)

    @BilinearForm
    def a(u, v, w):
        return dot(grad(u), grad(v)) + reaction * u * v

    @LinearForm
    def load(v, w):
        return _pointwise(f, w.x) * v

    A = a.assemble(basis)
    b = load.assemble(basis)

    boundary = mesh.boundary_facets()
    if dirichlet_where is None:
        d_facets, n_facets = boundary, np.zeros(0, dtype=boundary.dtype)
    else:
        mid = mesh.p[:, mesh.facets[:, boundary]].mean(axis=1).T
        mask = np.asarray(dirichlet_where(mid), dtype=bool)
        if mask.shape != (len(boundary),):
            raise ValueError("dirichlet_where must return one boolean per boundary facet")
        d_facets, n_facets = boundary[mask], boundary[~mask]

    if n_facets.size:
        if neumann is None:
            raise ValueError("part of the boundary is not Dirichlet: pass neumann=h(points, normals)")
        fb = FacetBasis(mesh, ELEMENTS[element](), facets=n_facets, intorder=intorder)

        @LinearForm
        def flux(v, w):
            pts = w.x.reshape(2, -1).T
            nrm = w.n.reshape(2, -1).T
            return np.asarray(neumann(pts, nrm), dtype=float).reshape(w.x.shape[1:]) * v

        b = b + flux.assemble(fb)

    D = basis.get_dofs(d_facets).all()
    x = np.zeros(basis.N)
    if D.size:
        g = dirichlet if dirichlet is not None else (lambda p: np.zeros(len(p)))
        x[D] = np.asarray(g(basis.doflocs[:, D].T), dtype=float)
    elif reaction == 0:
        raise ValueError("a pure Neumann Poisson problem is singular: give some Dirichlet boundary")
    if D.size:
        u = skfem_solve(*condense(sp.csr_matrix(A), b, x=x, D=D))
    else:
        u = skfem_solve(A, b)
    return FemSolution(mesh, basis, np.asarray(u, dtype=float), element)
