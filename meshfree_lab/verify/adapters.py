"""Adapters that put codes through the kit: the workbook's own methods and scikit-fem.

Each adapter returns the callable a check expects (see ``operators``, ``bvp``, ``particles``),
so that the workbook's methods are judged by exactly the checks a third-party code meets.
Adapters for optional peers (pycompadre, PySPH) import them lazily and raise ``ImportError``
with the install hint when they are missing.
"""

from __future__ import annotations

import numpy as np

from meshfree_lab.verify import _options

__all__ = [
    "mls_operator",
    "collocation_solver",
    "efg_solver",
    "fem_solver",
    "sph_sod_outputs",
    "CASES_WITH_REACTION",
    "CASES_WITHOUT_REACTION",
]

CASES_WITHOUT_REACTION = (
    "Dirichlet, lattice",
    "mixed (right, top Neumann), lattice",
    "Dirichlet, jittered",
    "mixed (right, top Neumann), jittered",
)
CASES_WITH_REACTION = ("reaction–diffusion (c = 1), Dirichlet, lattice",)


def mls_operator(order=2, support_factor=None, method="fast", window=None):
    """The workbook's MLS operators Ψ^[α] (``mls.shape_functions``) with ρ = factor · Δx.

    The mapping also has ``"laplacian"``, the sum of the pure second derivatives, when they exist.
    """
    from meshfree_lab.collocation import DEFAULT_RHO_FACTOR
    from meshfree_lab.mls import combine, shape_functions

    order = _options.order(order, high=5)
    method = _options.choice(method, "method", ("fast", "exact"))
    factor = (
        DEFAULT_RHO_FACTOR.get(order, 1.5 + order)
        if support_factor is None
        else _options.positive(support_factor, "support_factor")
    )

    def operator(nodes, points, spacing):
        kwargs = {} if window is None else {"window": window}
        ops = dict(
            shape_functions(points, nodes, factor * spacing, order=order, method=method, **kwargs)
        )
        second = [a for a in ops if sum(a) == 2 and max(a) == 2]
        if len(second) == np.shape(nodes)[1]:
            ops["laplacian"] = combine(ops, dict.fromkeys(second, 1.0))
        return ops

    return operator


def _node_set(problem):
    from meshfree_lab.nodes import NodeSet

    ns = problem.extra.get("node_set")
    if ns is not None:
        return ns
    labels = np.where(problem.kind == "interior", "interior", "boundary")
    return NodeSet(problem.points, labels, problem.normals, problem.spacing)


def collocation_solver(order=2, **options):
    """The workbook's point collocation (``collocation.solve_poisson``); Poisson only (c = 0)."""
    from meshfree_lab.collocation import solve_poisson

    order = _options.order(order, low=1, high=5)

    def solver(problem):
        if problem.c:
            raise NotImplementedError(
                "collocation.solve_poisson solves −Δu = f only (no reaction term)"
            )
        mask = problem.kind == "neumann"
        sol = solve_poisson(
            _node_set(problem),
            problem.f,
            dirichlet=problem.g_D,
            neumann=problem.g_N if mask.any() else None,
            neumann_mask=mask if mask.any() else None,
            order=order,
            domain=problem.contains,
            **options,
        )
        return sol.u

    return solver


def efg_solver(order=1, bc="nitsche"):
    """The workbook's element-free Galerkin method (``galerkin.solve``): −Δu + u = f, Dirichlet."""
    from meshfree_lab import galerkin

    order = _options.order(order, low=1, high=2)
    bc = _options.choice(bc, "bc", tuple(galerkin.BC_METHODS))

    def solver(problem):
        if problem.domain != "square" or problem.c != 1.0 or (problem.kind == "neumann").any():
            raise NotImplementedError(
                "galerkin.solve treats −Δu + u = f with Dirichlet data on the unit square"
            )
        return galerkin.solve(
            problem.f, "square", problem.spacing, order=order, bc=bc, g=problem.g_D
        ).u

    return solver


def fem_solver(element="P1"):
    """scikit-fem Lagrange elements (``reference.fem``) on a structured mesh with h_e ≈ Δx."""
    from meshfree_lab.reference import fem

    element = _options.choice(element, "element", tuple(fem.ELEMENTS))

    def solver(problem):
        if problem.domain == "duct":
            mesh = fem.duct_mesh(max(4, int(round(2.0 / problem.spacing))), element=element)
            return fem.solve(mesh, problem.f, dirichlet=problem.g_D, element=element).u
        n = max(1, int(round(1.0 / problem.spacing)))
        sides = set(problem.neumann_sides)

        def dirichlet_where(mid):
            on = {
                "left": np.isclose(mid[:, 0], 0),
                "right": np.isclose(mid[:, 0], 1),
                "bottom": np.isclose(mid[:, 1], 0),
                "top": np.isclose(mid[:, 1], 1),
            }
            neu = np.zeros(len(mid), bool)
            for s in sides:
                neu |= on[s]
            return ~neu

        sol = fem.solve(
            fem.square_mesh(n),
            problem.f,
            reaction=problem.c,
            dirichlet=problem.g_D,
            dirichlet_where=dirichlet_where if sides else None,
            neumann=problem.g_N if sides else None,
            element=element,
        )
        return sol.u

    return solver


def sph_sod_outputs(n_particles=(200, 400, 800), t_end=0.2, **options):
    """Shock-tube outputs (x, ρ, v, p) of the workbook's SPH (``sph.shock_tube``)."""
    from meshfree_lab import sph

    out = []
    for n in n_particles:
        r = sph.shock_tube(n_particles=n, t_end=t_end, **options)
        out.append((r.x, r.rho, r.velocity, r.pressure))
    return out


# ---------------------------------------------------------------- optional peers

_KOKKOS = []
_LIVE = {}  # key -> (gmls, helper): Kokkos objects must be freed before Kokkos finalises


def _kokkos(pc):
    if not _KOKKOS:
        import atexit

        _KOKKOS.append(pc.KokkosParser())  # one Kokkos session for the process

        def _finalise():
            _LIVE.clear()
            _KOKKOS.clear()

        atexit.register(_finalise)


def compadre_operator(order=2, epsilon_multiplier=1.8):
    """pycompadre's GMLS (Sandia's Compadre toolkit) as an operator: value, gradient, Laplacian.

    Targets and sources are separate point sets (``ParticleHelper`` with a k-d tree on the
    nodes); the window is the power weight (1 − r/ε)⁴ like the workbook's (1 − r/ρ)⁴, with ε
    set per target by pycompadre from its k-nearest-neighbour search times
    ``epsilon_multiplier``. GMLS gives the gradient and the Laplacian as targets of their
    own, so the mapping has keys (0, 0), (1, 0), (0, 1) and ``"laplacian"``.
    """
    try:
        import pycompadre as pc
    except ImportError as exc:
        raise ImportError(
            "pycompadre is not installed: pip install pycompadre (or the bench extra)"
        ) from exc
    _kokkos(pc)
    T = pc.TargetOperation

    def operator(nodes, points, spacing):
        nodes = np.ascontiguousarray(nodes, dtype=float)
        points = np.ascontiguousarray(points, dtype=float)
        gmls = pc.GMLS(order, nodes.shape[1], "QR", "STANDARD")
        gmls.setWeightingType("power")
        gmls.setWeightingParameter(4)
        helper = pc.ParticleHelper(gmls)
        helper.generateKDTree(nodes)
        helper.generateNeighborListsFromKNNSearchAndSet(
            points, order, nodes.shape[1], epsilon_multiplier
        )
        for t in (
            T.ScalarPointEvaluation,
            T.GradientOfScalarPointEvaluation,
            T.LaplacianOfScalarPointEvaluation,
        ):
            gmls.addTargets(t)
        gmls.generateAlphas(1, False)
        key = len(_LIVE) and max(_LIVE) + 1
        _LIVE[key] = (gmls, helper)
        for old in sorted(_LIVE)[:-4]:  # keep the last few stencil sets alive, free the rest
            del _LIVE[old]

        def stencil(u, target):
            if key not in _LIVE:
                raise RuntimeError("this pycompadre operator was freed; build it again")
            u = np.ascontiguousarray(u, dtype=float)
            return np.asarray(_LIVE[key][1].applyStencil(u, target))

        return {
            (0, 0): lambda u: stencil(u, T.ScalarPointEvaluation).ravel(),
            (1, 0): lambda u: stencil(u, T.GradientOfScalarPointEvaluation).reshape(
                len(points), -1
            )[:, 0],
            (0, 1): lambda u: stencil(u, T.GradientOfScalarPointEvaluation).reshape(
                len(points), -1
            )[:, 1],
            "laplacian": lambda u: stencil(u, T.LaplacianOfScalarPointEvaluation).ravel(),
        }

    return operator


def pysph_sod_outputs(left_particles=(160, 320, 640), t_end=0.2, workdir=None):
    """Shock-tube outputs (x, ρ, v, p) of PySPH's own ``gas_dynamics.sod_shocktube`` example.

    The example runs unchanged through its Application in a subprocess (its default ADKE
    scheme), ``--nl`` left particles (9/8 nl in all), output read back with
    ``pysph.solver.utils.load``.
    """
    import importlib.util
    import subprocess
    import sys
    import tempfile

    if importlib.util.find_spec("pysph") is None:
        raise ImportError("PySPH is not installed: pip install pysph (or the bench extra)")
    from pysph.solver.utils import get_files, load

    driver = (
        "from pysph.examples.gas_dynamics.sod_shocktube import SodShockTube; SodShockTube().run()"
    )
    outputs = []
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        for nl in left_particles:
            out = f"{tmp}/nl{nl}"
            cmd = [
                sys.executable,
                "-c",
                driver,
                "--nl",
                str(nl),
                "--tf",
                str(t_end),
                "-d",
                out,
                "--pfreq",
                "1000000",
            ]
            proc = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
            if proc.returncode != 0:
                raise RuntimeError(
                    f"PySPH's sod_shocktube failed ({proc.returncode}): {proc.stderr[-500:]}"
                )
            data = load(get_files(out)[-1])
            pa = data["arrays"]["fluid"]
            outputs.append(
                # copies: the arrays PySPH hands out share memory with its particle array
                tuple(np.array(pa.get(k), dtype=float, copy=True) for k in ("x", "rho", "u", "p"))
            )
            outputs[-1] = outputs[-1] + (float(data["solver_data"]["t"]),)
    return outputs
