"""Hostile input over the whole public API: a contract for every public name.

Every module's ``__all__`` is enumerated; each name has an entry in ``CONTRACTS`` (a test
fails when a new public name appears without one).  A callable's entry gives valid
arguments and the kind of each argument a user supplies; the entry is then fed every input
class a user meets — NaN/inf, empty, a single node, duplicate and nearly coincident nodes,
collinear nodes, lists, int/float32/complex dtypes, non-contiguous arrays, wrong shapes,
callables that return the wrong shape, options of the wrong type or range — hypothesis moves
the bad entry through the array, and the result is held to the contract:

* refused with a ``ValueError``/``TypeError`` whose message names the argument, or
* a result equal to the one for the same data in the canonical form (float64,
  contiguous), with no NaN or inf the caller did not put in.

Then properties with exact answers, over extreme scales and offsets: translation and scale
invariance (neighbour pairs,
kernels, nodes, MLS shape functions, SPH interpolation), Galilean and scale invariance
of the exact Riemann solution, refusal to extrapolate outside a solution's domain, and
solvers that stop early on an impossible tolerance, runs that leave a model's assumptions.
Derandomised (conftest's profile).  A known violation not fixed yet is an xfail whose reason
names the module and the fault; it turns into a failure once fixed (remove the xfail then).
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re
import time
from dataclasses import dataclass, field

import numpy as np
import pytest
import scipy.sparse as sps
from hypothesis import given, settings
from hypothesis import strategies as st

import meshfree_lab
import meshfree_lab.edition
from meshfree_lab import (
    boundary_conditions,
    collocation,
    galerkin,
    geometry,
    kernels,
    mls,
    mls_space,
    neighbors,
    nodes,
    paper,
    quadrature,
    rates,
    small_linalg,
    verify,
)
from meshfree_lab.problems import (
    collocation_order,
    duct,
    gresho_chan,
    taylor_green,
    tensile_2d,
    variable_h_cloud,
)
from meshfree_lab.reference import exact, fem
from meshfree_lab.sph import (
    approximation,
    correction,
    density,
    equations,
    errors,
    integrate,
    physical_viscosity,
    riemann,
    shock_tube_sod,
    tensile,
    viscosity,
)
from meshfree_lab.verify import adapters as vadapters

# ------------------------------------------------------------------------------------------
# input classes
# ------------------------------------------------------------------------------------------
REFUSE, SAME, EITHER = "refuse", "same", "either"


@dataclass(frozen=True)
class Case:
    """One hostile value: ``make(valid)`` builds it from the valid value of the argument.

    ``expect`` is ``REFUSE`` (a clear error naming the argument), ``SAME`` (a result
    equal to the one for ``canonical(valid)``, by default the valid value itself) or
    ``EITHER`` (one of the two: e.g. numeric strings may be read as numbers).
    """

    label: str
    make: object
    expect: str
    canonical: object = None


def _with(arr, pos, value):
    out = np.array(arr, dtype=float)
    out.flat[pos % out.size] = value
    return out


def _noncontiguous(a):
    a = np.asarray(a, dtype=float)
    wide = np.zeros(a.shape + (2,)) if a.ndim else np.zeros(2)
    wide[..., 0] = a
    view = wide[..., 0]
    assert a.ndim == 0 or not view.flags.c_contiguous or a.size <= 1
    return view


def array_cases(nonempty=True, single=True):
    """Hostile forms of a float array argument (points, masses, ...)."""
    cases = [
        Case("nan", lambda v, k=0: _with(v, k, np.nan), REFUSE),
        Case("inf", lambda v, k=0: _with(v, k, np.inf), REFUSE),
        Case("-inf", lambda v, k=0: _with(v, k, -np.inf), REFUSE),
        Case("complex", lambda v, k=0: np.asarray(v, dtype=float) + 1j, REFUSE),
        Case("strings", lambda v, k=0: np.asarray(v, dtype=float).astype(str), EITHER),
        Case("None", lambda v, k=0: None, REFUSE),
        Case("wrong-ndim", lambda v, k=0: np.asarray(v, dtype=float)[..., None, None], REFUSE),
        Case("list", lambda v, k=0: np.asarray(v, dtype=float).tolist(), SAME),
        Case(
            "float32",
            lambda v, k=0: np.asarray(v, dtype=np.float32),
            SAME,
            lambda v: np.asarray(v, dtype=np.float32).astype(float),
        ),
        Case("non-contiguous", lambda v, k=0: _noncontiguous(v), SAME),
        Case("fortran", lambda v, k=0: np.asfortranarray(np.asarray(v, dtype=float)), SAME),
        Case(
            "int",
            lambda v, k=0: np.rint(np.asarray(v, dtype=float) * 8).astype(int),
            EITHER,
            lambda v: np.rint(np.asarray(v, dtype=float) * 8),
        ),
    ]
    if nonempty:
        cases.append(
            Case(
                "empty",
                lambda v, k=0: np.asarray(v, dtype=float)[:0],
                EITHER,
                lambda v: np.asarray(v, dtype=float)[:0],
            )
        )
    return cases


def _same_input(v):
    return np.asarray(v, dtype=float)


def _single(v, k=0):
    return np.asarray(v, dtype=float)[:1]


def _duplicate(v, k=0):
    a = np.asarray(v, dtype=float)
    return np.concatenate([a, a[k % len(a) : k % len(a) + 1]])


def _nearly_coincident(v, k=0):
    a = np.asarray(v, dtype=float)
    extra = a[k % len(a) : k % len(a) + 1] + 1e-13 * (1.0 + np.abs(a).max())
    return np.concatenate([a, extra])


def _collinear(v, k=0):
    a = np.array(v, dtype=float)
    if a.ndim == 2 and a.shape[1] > 1:
        a[:, 1:] = a[:, :1]
    return a


def point_cases(dim_refuse=True):
    """Hostile forms of an (N, dim) point array.

    Besides the array classes: a single point, a duplicated and a nearly coincident point,
    and all points on a line — refused naming the argument or answered without a NaN.
    """
    cases = array_cases() + [
        Case("single", _single, EITHER, _single),
        Case("duplicate", _duplicate, EITHER, _duplicate),
        Case("nearly-coincident", _nearly_coincident, EITHER, _nearly_coincident),
        Case("collinear", _collinear, EITHER, _collinear),
    ]
    if dim_refuse:
        cases.append(
            Case(
                "wrong-dim",
                lambda v, k=0: np.hstack([np.asarray(v, float), np.asarray(v, float)[:, :1]]),
                REFUSE,
            )
        )
    return cases


def scalar_cases(positive=True, integral=False):
    """Hostile forms of a real (positive) scalar."""
    cases = [
        Case("nan", lambda v, k=0: float("nan"), REFUSE),
        Case("inf", lambda v, k=0: float("inf"), REFUSE),
        Case("complex", lambda v, k=0: complex(v) + 1j, REFUSE),
        Case("string", lambda v, k=0: str(v), EITHER),
        Case("None", lambda v, k=0: None, REFUSE),
        Case("np.float64", lambda v, k=0: np.float64(v), SAME),
    ]
    if positive:
        cases += [
            Case("zero", lambda v, k=0: 0.0, REFUSE),
            Case("negative", lambda v, k=0: -abs(float(v)) - 1.0, REFUSE),
        ]
    if integral:
        cases = [c for c in cases if c.label != "np.float64"]
        cases += [
            Case("fraction", lambda v, k=0: v + 0.5, REFUSE),
            Case("bool", lambda v, k=0: True, REFUSE),
            Case("np.int64", lambda v, k=0: np.int64(v), SAME),
        ]
    return cases


def choice_cases():
    """Hostile forms of a string option."""
    return [
        Case("unknown", lambda v, k=0: "no-such-option", REFUSE),
        Case("int", lambda v, k=0: 3, REFUSE),
        Case("unhashable", lambda v, k=0: ["x"], REFUSE),
    ]


def field_cases():
    """Hostile forms of a callable datum f(points) → (N,)."""
    return [
        Case("wrong-shape", lambda v, k=0: lambda p, *a: np.zeros(len(np.asarray(p)) + 1), REFUSE),
        Case("nan", lambda v, k=0: lambda p, *a: np.full(len(np.asarray(p)), np.nan), REFUSE),
        Case("complex", lambda v, k=0: lambda p, *a: np.ones(len(np.asarray(p))) * 1j, REFUSE),
        Case("not-callable-string", lambda v, k=0: "sin(x)", REFUSE),
        Case("returns-list", lambda v, k=0: lambda p, *a: np.asarray(v(p, *a)).tolist(), SAME),
    ]


def rng_cases():
    return [
        Case("None", lambda v, k=0: None, REFUSE),
        Case("float", lambda v, k=0: 1.5, REFUSE),
        Case("string", lambda v, k=0: "seed", REFUSE),
        Case("generator", lambda v, k=0: np.random.default_rng(v), SAME),
    ]


POINTS, ARRAY, POS, REAL, INT, CHOICE, FIELD, RNG = (
    point_cases(),
    array_cases(),
    scalar_cases(),
    scalar_cases(positive=False),
    scalar_cases(integral=True),
    choice_cases(),
    field_cases(),
    rng_cases(),
)


def refusals(cases):
    """Only the cases that must be refused (for entry points too slow to run many times)."""
    return [c for c in cases if c.expect == REFUSE]


#: points whose dimension is free (it sets the dimension of the problem)
PARTICLES = point_cases(dim_refuse=False)
#: a positive scalar whose default None means "choose for me"
POS_OR_NONE = [c for c in POS if c.label != "None"]
#: a non-negative scalar (zero allowed: an amplitude, a clearance)
NONNEG = [c for c in POS if c.label != "zero"]
#: a non-negative scalar whose default None means "choose for me"
NONNEG_OPT = [c for c in NONNEG if c.label != "None"]
#: elementwise arrays of any shape (distances r, positions x of the exact solution)
ELEMENTWISE = [c for c in ARRAY if c.label != "wrong-ndim"]


# ------------------------------------------------------------------------------------------
# contracts
# ------------------------------------------------------------------------------------------
@dataclass
class Contract:
    """The contract of one public name.

    call : callable or None
        ``call(**kwargs)``; None for data, result types and tooling (``note`` says
        where they are covered).
    valid : dict
        Arguments for which ``call`` succeeds.
    args : dict
        Argument name → list of ``Case``.
    names : dict
        Argument name → extra words accepted in a refusal's message.
    allow_nan : tuple
        Result fields documented to hold NaN.
    xfail : str
        Reason for a known violation in a module edited elsewhere ("mls.py: ...").
    """

    call: object = None
    valid: dict = field(default_factory=dict)
    args: dict = field(default_factory=dict)
    names: dict = field(default_factory=dict)
    allow_nan: tuple = ()
    xfail: dict = field(default_factory=dict)
    note: str = ""
    errors: tuple = (ValueError, TypeError)


def data(note="a constant"):
    return Contract(note=note)


def result(producer):
    return Contract(note=f"a result type, built by {producer} (whose contract covers it)")


def tooling(where):
    return Contract(note=f"tooling, exercised by {where}")


# small, fast fixtures
P2 = nodes.lattice((0.0, 0.0), (1.0, 1.0), 0.25)  # 25 points
P1 = np.linspace(0.0, 1.0, 11)[:, None]
H2 = 0.3
BOX = nodes.box((0.0, 0.0), (1.0, 1.0), 0.2)
SOD = ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))


def _sph_pairs():
    x = np.linspace(0, 1, 12)[:, None]
    pairs = neighbors.find_pairs(x, x, 0.25)
    return x, pairs


X1, PAIRS1 = _sph_pairs()
N1 = len(X1)
PK1 = equations.pair_kernel(kernels.CubicSpline(1), PAIRS1, np.full(N1, 0.12))


def _quad(p):
    return 1.0 + p[:, 0] - 2.0 * p[:, 1] + p[:, 0] * p[:, 1]


BRULE = geometry.Rectangle().boundary_rule(0.25, 2)
_BOPS = galerkin.shape_matrices(BRULE.points, P2, 0.6, 1, kernels.QuarticSpline(2))
BTERMS = boundary_conditions.BoundaryTerms(
    _BOPS, _BOPS, BRULE.weights, BRULE.normals, np.ones(len(BRULE))
)


CONTRACTS = {
    # -------------------------------------------------------------------- nodes
    "meshfree_lab.nodes.NodeSet": Contract(
        lambda **k: nodes.NodeSet(**k),
        dict(points=BOX.points, labels=BOX.labels, normals=BOX.normals, spacing=0.2),
        {"points": POINTS, "normals": POINTS, "spacing": POS},
    ),
    "meshfree_lab.nodes.as_rng": Contract(
        lambda **k: nodes.as_rng(**k).random(3), dict(rng=3), {"rng": RNG}
    ),
    "meshfree_lab.nodes.lattice": Contract(
        lambda **k: nodes.lattice(**k),
        dict(lower=(0.0, 0.0), upper=(1.0, 2.0), spacing=0.25),
        {"lower": ARRAY[:7], "upper": ARRAY[:7], "spacing": POS},
    ),
    "meshfree_lab.nodes.jittered_lattice": Contract(
        lambda **k: nodes.jittered_lattice(**k),
        dict(lower=(0.0, 0.0), upper=(1.0, 1.0), spacing=0.25, rng=1, amplitude=0.25),
        {"lower": ARRAY[:7], "spacing": POS, "rng": RNG, "amplitude": NONNEG},
    ),
    "meshfree_lab.nodes.uniform_random": Contract(
        lambda **k: nodes.uniform_random(**k),
        dict(n=10, lower=(0.0, 0.0), upper=(1.0, 1.0), rng=2),
        {"n": INT, "upper": ARRAY[:7], "rng": RNG},
    ),
    "meshfree_lab.nodes.sobol": Contract(
        lambda **k: nodes.sobol(**k),
        dict(n=16, lower=(0.0, 0.0), upper=(1.0, 1.0), rng=2),
        {"n": INT, "lower": ARRAY[:7], "rng": RNG},
    ),
    "meshfree_lab.nodes.halton": Contract(
        lambda **k: nodes.halton(**k),
        dict(n=10, lower=(0.0, 0.0), upper=(1.0, 1.0), rng=2),
        {"n": INT, "lower": ARRAY[:7], "rng": RNG},
    ),
    "meshfree_lab.nodes.box": Contract(
        lambda **k: nodes.box(**k),
        dict(
            lower=(0.0, 0.0), upper=(1.0, 1.0), spacing=0.2, interior="jittered", rng=0, jitter=0.2
        ),
        {
            "lower": ARRAY[:7],
            "upper": ARRAY[:7],
            "spacing": POS,
            "interior": CHOICE,
            "rng": RNG,
            "jitter": NONNEG,
        },
    ),
    "meshfree_lab.nodes.cloud": Contract(
        lambda **k: nodes.cloud(**k),
        dict(kind="halton", lower=(0.0, 0.0), upper=(1.0, 1.0), spacing=0.25, rng=0),
        {"kind": CHOICE, "lower": ARRAY[:7], "spacing": POS, "rng": RNG},
    ),
    "meshfree_lab.nodes.mirror_particles": Contract(
        lambda **k: nodes.mirror_particles(**k),
        dict(points=P2 * 0.9 + 0.05, lower=(0.0, 0.0), upper=(1.0, 1.0), width=0.3),
        {"points": POINTS, "lower": ARRAY[:7], "width": POS},
    ),
    "meshfree_lab.nodes.box_minus_disk": Contract(
        lambda **k: nodes.box_minus_disk(**k),
        dict(
            lower=(-1.0, -1.0),
            upper=(1.0, 1.0),
            center=(0.0, 0.0),
            radius=0.4,
            spacing=0.2,
            interior="lattice",
            clearance=0.5,
        ),
        {
            "lower": ARRAY[:7],
            "center": ARRAY[:7],
            "radius": POS,
            "spacing": POS,
            "interior": CHOICE,
            "clearance": NONNEG,
        },
    ),
    "meshfree_lab.nodes.graded_box_minus_disk": Contract(
        lambda **k: nodes.graded_box_minus_disk(**k),
        dict(
            lower=(-2.0, -1.0),
            upper=(2.0, 1.0),
            center=(0.0, 0.0),
            radius=0.4,
            spacing_near=0.15,
            spacing_far=0.3,
            fine_radius=0.8,
            coarse_radius=1.5,
        ),
        {
            "lower": ARRAY[:7],
            "center": ARRAY[:7],
            "radius": POS,
            "spacing_near": POS,
            "spacing_far": POS,
            "fine_radius": POS_OR_NONE,
            "coarse_radius": POS_OR_NONE,
        },
    ),
    "meshfree_lab.nodes.disk_boundary": Contract(
        lambda **k: nodes.disk_boundary(**k),
        dict(center=(0.0, 0.0), radius=0.5, spacing=0.1, fluid="inside"),
        {"center": ARRAY[:7], "radius": POS, "spacing": POS, "fluid": CHOICE},
    ),
    # -------------------------------------------------------------------- neighbours
    "meshfree_lab.compiled.available": tooling("tests/test_compiled.py (no arguments)"),
    "meshfree_lab.compiled.enabled": tooling("tests/test_compiled.py (no arguments)"),
    "meshfree_lab.compiled.set_enabled": tooling(
        "tests/test_compiled.py::test_switch_sizes_and_refusal (refuses a non-bool flag)"
    ),
    "meshfree_lab.compiled.use_for": tooling("tests/test_compiled.py (sizes, no refusals)"),
    "meshfree_lab.compiled.MIN_POINTS": data(),
    "meshfree_lab.compiled.MIN_PAIRS": data(),
    "meshfree_lab.neighbors.Pairs": result("neighbors.find_pairs"),
    "meshfree_lab.neighbors.find_pairs": Contract(
        lambda **k: neighbors.find_pairs(**k),
        dict(x_eval=P2[::2], x_nodes=P2, radius=0.3),
        {"x_eval": POINTS, "x_nodes": POINTS, "radius": POS},
    ),
    "meshfree_lab.neighbors.as_points": Contract(
        lambda **k: neighbors.as_points(**k), dict(x=P2, name="x", dim=2), {"x": POINTS}
    ),
    "meshfree_lab.neighbors.per_node_radius": Contract(
        lambda **k: neighbors.per_node_radius(**k), dict(radius=0.3, n=4), {"radius": POS}
    ),
    # -------------------------------------------------------------------- kernels
    "meshfree_lab.kernels.Kernel": result("the kernel classes (abstract base)"),
    **{
        f"meshfree_lab.kernels.{name}": Contract(
            (
                lambda cls: (
                    lambda r, h, dim=2: (cls(dim)(r, h), cls(dim).dr(r, h), cls(dim).d2r(r, h))
                )
            )(getattr(kernels, name)),
            dict(r=np.linspace(0.0, 0.5, 6), h=0.2, dim=2),
            {
                "r": ELEMENTWISE[:-1]
                + [Case("negative", lambda v, k=0: -np.asarray(v) - 0.1, REFUSE)],
                "h": POS,
                "dim": INT[:5],
            },
        )
        for name in ("Gaussian", "CubicSpline", "QuarticSpline", "KimKimWindow", "WendlandC2")
    },
    "meshfree_lab.kernels.get_kernel": Contract(
        lambda **k: kernels.get_kernel(**k)(np.array([0.1]), 0.3),
        dict(name="cubic", dim=2),
        {"name": CHOICE, "dim": INT[:5]},
    ),
    "meshfree_lab.kernels.KERNELS": data(),
    # -------------------------------------------------------------------- quadrature
    "meshfree_lab.quadrature.gauss_legendre": Contract(
        lambda **k: quadrature.gauss_legendre(**k), dict(order=3), {"order": INT}
    ),
    "meshfree_lab.quadrature.QuadratureRule": result("geometry.Domain.interior_rule"),
    "meshfree_lab.quadrature.BoundaryRule": result("geometry.Domain.boundary_rule"),
    "meshfree_lab.geometry.Domain": result("geometry.Rectangle / Disk (abstract base)"),
    "meshfree_lab.geometry.Rectangle": Contract(
        lambda lower, upper, points, cell_size: (
            geometry.Rectangle(lower, upper).inside(points),
            geometry.Rectangle(lower, upper).interior_rule(cell_size, 2).weights.sum(),
        ),
        dict(lower=(0.0, 0.0), upper=(1.0, 2.0), points=P2, cell_size=0.5),
        {"lower": ARRAY[:7], "upper": ARRAY[:7], "points": POINTS, "cell_size": POS},
    ),
    "meshfree_lab.geometry.Disk": Contract(
        lambda center, radius, points: (
            geometry.Disk(center, radius).inside(points),
            geometry.Disk(center, radius).area,
        ),
        dict(center=(0.0, 0.0), radius=1.0, points=P2),
        {"center": ARRAY[:7], "radius": POS, "points": POINTS},
    ),
    "meshfree_lab.geometry.as_domain": Contract(
        lambda **k: geometry.as_domain(**k).bounds, dict(domain="square"), {"domain": CHOICE}
    ),
    "meshfree_lab.geometry.DOMAINS": data(),
    # -------------------------------------------------------------------- rates
    "meshfree_lab.rates.fit_rate": Contract(
        lambda **k: rates.fit_rate(**k),
        dict(h=[0.4, 0.2, 0.1], err=[1.6e-2, 4e-3, 1e-3]),
        {"h": ARRAY, "err": ARRAY},
    ),
    "meshfree_lab.rates.pairwise_rates": Contract(
        lambda **k: rates.pairwise_rates(**k),
        dict(h=[0.4, 0.2, 0.1], err=[1.6e-2, 4e-3, 1e-3]),
        {"h": ARRAY, "err": ARRAY},
    ),
    # -------------------------------------------------------------------- paper
    "meshfree_lab.paper.Record": data("registry entries; fields checked by edition.check_records"),
    "meshfree_lab.paper.REGISTRY": data("the registry; tests/test_paper.py checks every record"),
    "meshfree_lab.paper.VERDICTS": data(),
    "meshfree_lab.paper.CITATION": data(),
    "meshfree_lab.paper.ORIGINS": data(),
    "meshfree_lab.paper.Figure": data("a figure quoted by a record; checked by paper.check"),
    "meshfree_lab.paper.figure": Contract(
        lambda **k: paper.figure(**k),
        dict(record_id="eq:6", name="corrected"),
        {"record_id": CHOICE, "name": CHOICE},
        errors=(KeyError, TypeError),
        names={"record_id": ["registry record", "no record"], "name": ["no figure"]},
    ),
    "meshfree_lab.paper.check": Contract(
        lambda **k: paper.check(**k),
        dict(record_id="eq:6", name="corrected", measured=1.0),
        {"measured": [c for c in REAL if c.expect == REFUSE]},
        errors=(ValueError, TypeError, AssertionError),
        names={"measured": ["evidence", "corrected"]},
    ),
    "meshfree_lab.paper.record": Contract(
        lambda **k: paper.record(**k).id,
        dict(id="eq:1"),
        {"id": CHOICE},
        names={"id": ["registry record"]},
        errors=(KeyError, TypeError),
    ),  # a lookup
    "meshfree_lab.paper.records": Contract(
        lambda **k: len(paper.records(**k)), dict(verdict="holds")
    ),
    "meshfree_lab.paper.counts": Contract(lambda: paper.counts()),
    "meshfree_lab.paper.resolve": Contract(
        lambda **k: paper.resolve(**k), dict(dotted="meshfree_lab.kernels.Gaussian")
    ),
    "meshfree_lab.paper.as_markdown": Contract(
        lambda **k: paper.as_markdown(**k), dict(text="|x| < 1")
    ),
    # -------------------------------------------------------------------- references
    "meshfree_lab.reference.exact.Manufactured": result("reference.exact.manufactured"),
    "meshfree_lab.reference.exact.manufactured": Contract(
        lambda u_expr, points, operator="poisson": exact.manufactured(u_expr, operator).f(points),
        dict(u_expr="sin(pi*x)*y**2", points=P2, operator="reaction_diffusion"),
        {"points": POINTS, "operator": CHOICE},
    ),
    "meshfree_lab.reference.exact.parse_solution": Contract(
        lambda **k: exact.parse_solution(**k), dict(text="x**2 + sin(y)")
    ),
    "meshfree_lab.reference.exact.OPERATORS": data(),
    "meshfree_lab.reference.exact.SYMBOLS": data(),
    "meshfree_lab.reference.exact.FUNCTIONS": data("the whitelist of parse_solution"),
    "meshfree_lab.reference.fem.FemSolution": result("reference.fem.solve"),
    "meshfree_lab.reference.fem.DuctFemSolution": result("reference.fem.duct_flow"),
    "meshfree_lab.reference.fem.ELEMENTS": data(),
    "meshfree_lab.reference.fem.square_mesh": Contract(
        lambda **k: fem.square_mesh(**k).p,
        dict(n=4, lower=(0.0, 0.0), upper=(1.0, 1.0)),
        {"n": INT, "lower": ARRAY[:7]},
    ),
    "meshfree_lab.reference.fem.solve": Contract(
        lambda mesh, f, element="P1", points=P2[6:9] * 0.9: fem.solve(
            fem.square_mesh(mesh), f, dirichlet=_quad, element=element
        ).u(points),
        dict(mesh=4, f=lambda p: np.ones(len(p)), element="P1", points=P2[6:9] * 0.9),
        {"f": FIELD, "element": CHOICE, "points": POINTS},
        names={"mesh": ["n"]},
    ),
    "meshfree_lab.reference.fem.duct_mesh": Contract(
        lambda **k: fem.duct_mesh(**k).p, dict(n=4), {"n": INT, "radius": POS}
    ),
    "meshfree_lab.reference.fem.duct_flow": Contract(
        lambda points, **k: fem.duct_flow(**k).u(points),
        dict(n=4, element="P1", points=np.array([[-2.5, 0.5], [2.0, -0.8]])),
        {"n": INT, "element": CHOICE, "points": POINTS},
    ),
    # -------------------------------------------------------------------- MLS
    "meshfree_lab.mls.DEFAULT_DERIVATIVES": data(),
    "meshfree_lab.mls.COND_MAX": data(),
    "meshfree_lab.mls.basis_exponents": Contract(
        lambda **k: mls.basis_exponents(**k), dict(dim=2, order=2), {"order": INT[:5]}
    ),
    "meshfree_lab.mls.basis_size": Contract(
        lambda **k: mls.basis_size(**k), dict(dim=2, order=2), {"dim": INT[:5], "order": INT[:5]}
    ),
    "meshfree_lab.mls.polynomial_basis": Contract(
        lambda **k: mls.polynomial_basis(**k),
        dict(xi=P2 - 0.5, order=2),
        {"xi": PARTICLES},
    ),
    "meshfree_lab.mls.multi_indices": Contract(
        lambda **k: mls.multi_indices(**k),
        dict(dim=2, max_order=2),
        {"max_order": INT[:5]},
    ),
    "meshfree_lab.mls.shape_functions": Contract(
        lambda **k: mls.shape_functions(**k),
        dict(x_eval=P2[6:9] + 0.05, nodes=P2, rho=0.6, order=1, method="fast"),
        {"x_eval": POINTS, "nodes": POINTS, "rho": POS, "order": INT[:5], "method": CHOICE},
        names={"nodes": ["neighbour"]},
    ),
    "meshfree_lab.mls.knn_support": Contract(
        lambda **k: mls.knn_support(**k),
        dict(nodes=P2, order=1, neighbours=4, factor=1.5),
        {"nodes": PARTICLES, "neighbours": [c for c in INT if c.label != "None"], "factor": POS},
        names={"nodes": ["neighbours"]},
    ),
    "meshfree_lab.mls.rk_shape_functions": Contract(
        lambda **k: mls.rk_shape_functions(**k),
        dict(x_eval=P2[6:9] + 0.05, nodes=P2, rho=0.6, order=1),
        {"x_eval": POINTS, "nodes": POINTS, "rho": POS},
        names={"nodes": ["neighbour"]},
    ),
    "meshfree_lab.mls.moment_matrices": Contract(
        lambda **k: mls.moment_matrices(**k),
        dict(x_eval=P2[6:9] + 0.05, nodes=P2, rho=0.6, order=1),
        {"x_eval": POINTS, "nodes": POINTS, "rho": POS},
    ),
    "meshfree_lab.mls.moment_condition": Contract(
        lambda **k: mls.moment_condition(**k),
        dict(x_eval=P2[6:9] + 0.05, nodes=P2, rho=0.6, order=1),
        {"x_eval": POINTS, "nodes": POINTS, "rho": POS},
        allow_nan=("result",),
    ),  # cond = inf is the answer for a singular moment matrix
    "meshfree_lab.mls.apply": Contract(
        lambda **k: mls.apply(**k),
        dict(
            operators=mls.shape_functions(P2[6:9] + 0.05, P2, 0.6, order=1, derivatives=((0, 0),)),
            u_nodes=_quad(P2),
        ),
        {"u_nodes": ARRAY[:-1] + [Case("wrong-length", lambda v, k=0: np.asarray(v)[1:], REFUSE)]},
    ),
    "meshfree_lab.mls.combine": Contract(
        lambda **k: mls.combine(**k).toarray(),
        dict(
            operators=mls.shape_functions(P2[6:9] + 0.05, P2, 0.6, order=2, method="fast"),
            weights={(2, 0): 1.0, (0, 2): 1.0},
        ),
        {
            "weights": [
                Case("empty", lambda v, k=0: {}, REFUSE),
                Case("None", lambda v, k=0: None, REFUSE),
                Case("list", lambda v, k=0: list(v.items()), REFUSE),
                Case("nan", lambda v, k=0: {a: np.nan for a in v}, REFUSE),
                Case("inf", lambda v, k=0: {a: np.inf for a in v}, REFUSE),
                Case("complex", lambda v, k=0: {a: 1j for a in v}, REFUSE),
                Case("unknown-alpha", lambda v, k=0: {(3, 0): 1.0}, REFUSE),
                Case("int", lambda v, k=0: {a: 1 for a in v}, SAME),
            ],
            "operators": [
                Case("None", lambda v, k=0: None, REFUSE),
                Case("dense", lambda v, k=0: {a: m.toarray() for a, m in v.items()}, REFUSE),
            ],
        },
    ),
    # -------------------------------------------------------------------- collocation
    "meshfree_lab.collocation.CollocationSolution": result("collocation.solve_poisson"),
    "meshfree_lab.collocation.CollocationSystem": result("collocation.assemble"),
    "meshfree_lab.collocation.DEFAULT_RHO_FACTOR": data(),
    "meshfree_lab.collocation.default_rho": Contract(
        lambda **k: collocation.default_rho(**k),
        dict(spacing=0.1, order=2),
        {"spacing": POS, "order": INT[:5]},
    ),
    "meshfree_lab.collocation.assemble": Contract(
        lambda **k: collocation.assemble(**k)[0].rhs,
        dict(nodes=BOX, f=lambda p: np.ones(len(p)), dirichlet=_quad, order=2, rho=0.6),
        {"f": FIELD, "dirichlet": FIELD, "order": INT[:5], "rho": POS_OR_NONE},
    ),
    "meshfree_lab.collocation.solve_poisson": Contract(
        lambda points=BOX.points[7:9] * 0.9 + 0.05, **k: collocation.solve_poisson(**k).u(points),
        dict(
            nodes=BOX,
            f=lambda p: np.full(len(p), -4.0),
            dirichlet=lambda p: (p**2).sum(1),
            neumann=lambda p, n: 2 * (p * n).sum(1),
            neumann_labels=("right",),
            solver="iterative",
            rtol=1e-12,
            maxiter=50,
            rho=0.6,
            time_limit=60.0,
            ilu_drop_tol=1e-5,
            ilu_fill_factor=20.0,
            iterative_method="gmres",
            points=BOX.points[7:9] * 0.9 + 0.05,
        ),
        {
            "f": FIELD,
            "dirichlet": FIELD,
            "neumann": FIELD,
            "neumann_labels": CHOICE,
            "solver": CHOICE,
            "rtol": POS,
            "maxiter": INT,
            "rho": POS_OR_NONE,
            "order": INT[:5],
            "points": POINTS,
            "time_limit": POS,
            "ilu_drop_tol": REAL[:5],
            "iterative_method": CHOICE,
        },
        names={"neumann_labels": ["no nodes labelled", "boundary label"]},
    ),
    # -------------------------------------------------------------------- Galerkin
    "meshfree_lab.galerkin.BC_METHODS": data(),
    "meshfree_lab.galerkin.DEFAULT_SUPPORT": data(),
    "meshfree_lab.galerkin.DEFAULT_QUADRATURE": data(),
    "meshfree_lab.galerkin.DEFAULT_BETA": data(),
    "meshfree_lab.galerkin.EFGSolution": result("galerkin.solve"),
    "meshfree_lab.galerkin.solve": Contract(
        lambda points, **k: galerkin.solve(**k).u(points),
        dict(
            f=lambda p: np.ones(len(p)),
            domain="square",
            spacing=0.25,
            order=1,
            bc="nitsche",
            points=np.array([[0.3, 0.6], [0.5, 0.5]]),
        ),
        {
            "f": FIELD,
            "spacing": POS_OR_NONE,
            "order": INT[:5],
            "bc": CHOICE,
            "points": POINTS,
            "domain": CHOICE,
        },
    ),
    "meshfree_lab.galerkin.shape_matrices": Contract(
        lambda **k: galerkin.shape_matrices(**k),
        dict(points=P2[6:9] + 0.05, nodes=P2, rho=0.6, order=1, window=kernels.QuarticSpline(2)),
        {"points": POINTS, "nodes": POINTS, "rho": POS, "order": INT[:5]},
    ),
    "meshfree_lab.galerkin.stiffness": Contract(
        lambda **k: galerkin.stiffness(**k),
        dict(
            trial=galerkin.shape_matrices(P2[6:9] + 0.05, P2, 0.6, 1, kernels.QuarticSpline(2)),
            weights=np.full(3, 0.1),
        ),
        {"weights": ARRAY},
    ),
    "meshfree_lab.galerkin.load": Contract(
        lambda **k: galerkin.load(**k),
        dict(
            test=galerkin.shape_matrices(P2[6:9] + 0.05, P2, 0.6, 1, kernels.QuarticSpline(2)),
            weights=np.full(3, 0.1),
            f_values=np.ones(3),
        ),
        {"weights": ARRAY, "f_values": ARRAY},
    ),
    "meshfree_lab.galerkin.boundary_matrices": Contract(
        lambda **k: galerkin.boundary_matrices(**k),
        dict(
            trial=galerkin.shape_matrices(P2[6:9] + 0.05, P2, 0.6, 1, kernels.QuarticSpline(2)),
            weights=np.full(3, 0.1),
            normals=np.tile([1.0, 0.0], (3, 1)),
        ),
        {"weights": ARRAY, "normals": POINTS},
    ),
    "meshfree_lab.galerkin.nodal_interpolation_error": Contract(
        lambda **k: galerkin.nodal_interpolation_error(**k),
        dict(nodes=P2, rho=0.6, order=1, window=kernels.QuarticSpline(2)),
        {"nodes": POINTS, "rho": POS},
    ),
    "meshfree_lab.galerkin.nitsche_constant": Contract(
        lambda **k: galerkin.nitsche_constant(**k),
        dict(domain="square", spacing=0.25, order=1),
        {"spacing": POS, "order": INT[:5]},
    ),
    "meshfree_lab.galerkin.condition_number": Contract(
        lambda **k: galerkin.condition_number(**k),
        dict(matrix=np.array([[2.0, 1.0, 0.0], [1.0, 3.0, 0.5], [0.0, 0.5, 4.0]])),
        {"matrix": ARRAY[:7]},
    ),
    # -------------------------------------------------------------------- problems
    "meshfree_lab.problems.duct.DuctFlow": result("problems.duct.duct_flow"),
    "meshfree_lab.problems.duct.PROBES": data(),
    "meshfree_lab.problems.duct.duct_flow": Contract(
        lambda points, **k: duct.duct_flow(**k).psi(points),
        dict(spacing=0.25, points=np.array([[-2.5, 0.5], [2.0, -0.8]])),
        {"spacing": POS, "points": POINTS, "radius": POS, "interior": CHOICE},
    ),
    "meshfree_lab.problems.duct.duct_nodes": Contract(
        lambda **k: duct.duct_nodes(**k).points,
        dict(spacing=0.25),
        {"spacing": POS, "interior": CHOICE, "radius": POS},
    ),
    # -------------------------------------------------------------------- SPH
    "meshfree_lab.sph.shock_tube": Contract(
        lambda **k: shock_tube_sod.shock_tube(**k).rho,
        dict(n_particles=40, t_end=0.02),
        {"n_particles": INT, "t_end": NONNEG, "gamma": POS, "kernel": CHOICE},
    ),
    "meshfree_lab.sph.approximation.KernelPairs": result("sph.approximation.kernel_pairs"),
    "meshfree_lab.sph.approximation.H_MODES": data(),
    "meshfree_lab.sph.approximation.GRADIENT_FORMS": data(),
    "meshfree_lab.sph.approximation.as_kernel": Contract(
        lambda **k: approximation.as_kernel(**k)(np.array([0.1]), 0.3),
        dict(kernel="cubic", dim=2),
        {"kernel": CHOICE, "dim": INT[:5]},
    ),
    "meshfree_lab.sph.approximation.check_particles": Contract(
        lambda **k: approximation.check_particles(**k),
        dict(x=P2, h=np.full(25, H2), m=np.full(25, 1 / 25), rho=np.ones(25)),
        {"x": PARTICLES, "h": ARRAY[:5], "m": ARRAY[:5], "rho": ARRAY[:5]},
    ),
    "meshfree_lab.sph.approximation.kernel_pairs": Contract(
        lambda **k: approximation.kernel_pairs(**k),
        dict(x=P2, h=H2, kernel="cubic"),
        {"x": PARTICLES, "h": POS, "kernel": CHOICE, "h_mode": CHOICE},
    ),
    **{
        f"meshfree_lab.sph.approximation.{name}": Contract(
            (lambda fn: lambda **k: fn(**k))(getattr(approximation, name)),
            dict(x=P2, h=H2, m=np.full(25, 1 / 25), rho=np.ones(25)),
            {"x": PARTICLES, "h": POS, "m": ARRAY[:7], "rho": ARRAY[:7], "kernel": CHOICE},
        )
        for name in ("interpolation_matrix", "gradient_matrices", "printed_gradient_eq4")
    },
    "meshfree_lab.sph.approximation.apply_gradient": Contract(
        lambda **k: approximation.apply_gradient(**k),
        dict(
            G=approximation.gradient_matrices(P2, H2, np.full(25, 1 / 25), np.ones(25)), f=_quad(P2)
        ),
        {"f": ARRAY[:7]},
    ),
    "meshfree_lab.sph.correction.shepard_matrix": Contract(
        lambda **k: correction.shepard_matrix(**k),
        dict(A=approximation.interpolation_matrix(P2, H2, np.full(25, 1 / 25), np.ones(25))),
    ),
    **{
        f"meshfree_lab.sph.correction.{name}": Contract(
            (lambda fn: lambda **k: fn(**k))(getattr(correction, name)),
            dict(x=P2, h=H2, m=np.full(25, 1 / 25), rho=np.ones(25)),
            {"x": PARTICLES, "h": POS, "m": ARRAY[:7], "rho": ARRAY[:7], "kernel": CHOICE},
        )
        for name in ("shepard_operators", "rk_linear_operators", "bonet_lok_gradient")
    },
    "meshfree_lab.sph.correction.ghost_extension": Contract(
        lambda **k: correction.ghost_extension(**k),
        dict(x=P2 * 0.9 + 0.05, lower=(0.0, 0.0), upper=(1.0, 1.0), width=0.3),
        {"x": POINTS, "lower": ARRAY[:7], "width": POS, "parity": CHOICE},
    ),
    "meshfree_lab.sph.density.summation_density": Contract(
        lambda **k: density.summation_density(**k),
        dict(x=P2, m=np.full(25, 1 / 25), h=H2),
        {"x": PARTICLES, "m": ARRAY[:7], "h": POS, "kernel": CHOICE, "h_mode": CHOICE},
    ),
    "meshfree_lab.sph.density.neighbour_counts": Contract(
        lambda **k: density.neighbour_counts(**k),
        dict(x=P2, h=H2),
        {"x": PARTICLES, "h": POS, "kernel": CHOICE},
    ),
    "meshfree_lab.sph.density.SmoothingLength": result("sph.density.adapt_smoothing_length"),
    "meshfree_lab.sph.density.adapt_smoothing_length": Contract(
        lambda **k: density.adapt_smoothing_length(**k).h,
        dict(x=P2, m=np.full(25, 1 / 25)),
        {
            "x": PARTICLES,
            "m": ARRAY[:7],
            "eta": POS,
            "tol": POS,
            "max_iter": INT,
            "on_fail": CHOICE,
        },
    ),
    "meshfree_lab.sph.equations.IdealGas": Contract(
        lambda gamma, rho, e: equations.IdealGas(gamma).pressure(rho, e),
        dict(gamma=1.4, rho=np.ones(3), e=np.full(3, 2.5)),
        {"gamma": POS, "rho": ARRAY[:7], "e": ARRAY[:7]},
    ),
    "meshfree_lab.sph.equations.LinearEOS": Contract(
        lambda rho0, c0, rho: equations.LinearEOS(rho0, c0).pressure(rho, None),
        dict(rho0=1.0, c0=1.0, rho=np.ones(3)),
        {"rho0": POS, "c0": POS, "rho": ELEMENTWISE[:6]},
    ),
    "meshfree_lab.sph.equations.PairKernel": result("sph.equations.pair_kernel"),
    "meshfree_lab.sph.equations.pair_kernel": Contract(
        lambda **k: equations.pair_kernel(**k),
        dict(kernel=kernels.CubicSpline(1), pairs=PAIRS1, h_all=np.full(N1, 0.12)),
        {"h_all": ARRAY[:7]},
    ),
    "meshfree_lab.sph.equations.restrict_pairs": Contract(
        lambda **k: equations.restrict_pairs(**k).i, dict(pairs=PAIRS1, keep=PAIRS1.i < 5)
    ),
    "meshfree_lab.sph.equations.summation_density": Contract(
        lambda **k: equations.summation_density(**k),
        dict(pairs=PAIRS1, m_all=np.full(N1, 1 / N1), w=PK1.w),
        {"m_all": ARRAY[:7]},
    ),
    "meshfree_lab.sph.equations.continuity_rate": Contract(
        lambda **k: equations.continuity_rate(**k),
        dict(
            pairs=PAIRS1,
            m_all=np.full(N1, 1 / N1),
            rho_all=np.ones(N1),
            v_all=np.linspace(0, 1, N1)[:, None],
            grad=PK1.grad,
        ),
        {"m_all": ARRAY[:7], "rho_all": ARRAY[:7], "v_all": ARRAY[:7]},
    ),
    "meshfree_lab.sph.equations.momentum_rate": Contract(
        lambda **k: equations.momentum_rate(**k),
        dict(
            pairs=PAIRS1,
            m_all=np.full(N1, 1 / N1),
            rho_all=np.ones(N1),
            p_all=np.linspace(1, 2, N1),
            grad=PK1.grad,
        ),
        {"m_all": ARRAY[:7], "rho_all": ARRAY[:7], "p_all": ARRAY[:6]},
    ),
    "meshfree_lab.sph.equations.energy_rate": Contract(
        lambda **k: equations.energy_rate(**k),
        dict(
            pairs=PAIRS1,
            m_all=np.full(N1, 1 / N1),
            rho_all=np.ones(N1),
            p_all=np.linspace(1, 2, N1),
            v_all=np.linspace(0, 1, N1)[:, None],
            grad=PK1.grad,
        ),
        {"m_all": ARRAY[:7], "p_all": ARRAY[:6], "pairing": CHOICE},
    ),
    "meshfree_lab.sph.equations.total_momentum": Contract(
        lambda **k: equations.total_momentum(**k),
        dict(m=np.full(4, 0.25), v=np.ones((4, 1))),
        {"m": ARRAY[:7], "v": ARRAY[:7]},
    ),
    "meshfree_lab.sph.equations.total_energy": Contract(
        lambda **k: equations.total_energy(**k),
        dict(m=np.full(4, 0.25), v=np.ones((4, 1)), e=np.ones(4)),
        {"m": ARRAY[:7], "v": ARRAY[:7], "e": ARRAY[:7]},
    ),
    "meshfree_lab.sph.errors.kernel_quadrature": Contract(
        lambda **k: errors.kernel_quadrature(**k),
        dict(func=lambda p: np.sin(p[..., 0]), x_eval=P2[:3], h=H2, order=4, n_angles=8),
        {"x_eval": PARTICLES, "h": POS, "order": INT[:5], "n_angles": INT[:5]},
    ),
    "meshfree_lab.sph.errors.kernel_estimate": Contract(
        lambda **k: errors.kernel_estimate(**k),
        dict(f=lambda p: np.sin(p[..., 0]), x_eval=P2[:3], h=H2, order=4, n_angles=8),
        {"x_eval": PARTICLES, "h": POS, "kernel": CHOICE},
    ),
    "meshfree_lab.sph.errors.smoothing_error": Contract(
        lambda **k: errors.smoothing_error(**k),
        dict(f=lambda p: np.sin(p[..., 0]), x_eval=P2[:3], h=H2, order=4, n_angles=8),
        {"x_eval": PARTICLES, "h": POS},
    ),
    "meshfree_lab.sph.errors.truncation_error": Contract(
        lambda **k: errors.truncation_error(**k),
        dict(
            f=lambda p: np.sin(p[..., 0]),
            x_eval=P2[6:9],
            x=P2,
            volume=np.full(25, 1 / 25),
            h=H2,
            order=4,
            n_angles=8,
        ),
        {"x_eval": POINTS, "x": POINTS, "volume": ARRAY[:7], "h": POS},
    ),
    "meshfree_lab.sph.errors.random_truncation_std": Contract(
        lambda **k: errors.random_truncation_std(**k),
        dict(
            f=lambda p: np.sin(p[..., 0]),
            x_eval=P2[6:9],
            h=H2,
            kernel="cubic",
            n=25,
            order=4,
            n_angles=8,
        ),
        {"x_eval": PARTICLES, "h": POS, "n": INT},
    ),
    "meshfree_lab.sph.errors.particles": Contract(
        lambda **k: errors.particles(**k),
        dict(kind="sobol", n_per_axis=4, dim=2, rng=1),
        {"kind": CHOICE, "n_per_axis": INT, "dim": INT[:5], "rng": RNG},
    ),
    "meshfree_lab.sph.errors.PARTICLE_KINDS": data(),
    "meshfree_lab.sph.errors.truncation_study": Contract(
        lambda **k: errors.truncation_study(**k),
        dict(
            f=lambda p: np.sin(p[..., 0]),
            kind="lattice",
            dim=1,
            n_per_axis=[16, 32],
            h=0.05,
            n_eval=5,
        ),
        {"kind": CHOICE, "dim": INT[:5], "n_eval": INT},
    ),
    "meshfree_lab.sph.errors.rms": Contract(
        lambda **k: errors.rms(**k), dict(a=[1.0, 2.0]), {"a": ELEMENTWISE}
    ),
    "meshfree_lab.sph.integrate.ParticleState": Contract(
        lambda **k: integrate.ParticleState(**k),
        dict(
            x=X1,
            v=np.zeros((N1, 1)),
            rho=np.ones(N1),
            e=np.ones(N1),
            m=np.full(N1, 1 / N1),
            h=np.full(N1, 0.12),
        ),
        {"x": POINTS, "v": ARRAY[:6], "rho": ARRAY[:7], "m": ARRAY[:7], "h": ARRAY[:7]},
    ),
    "meshfree_lab.sph.integrate.Free": Contract(lambda: integrate.Free()),
    "meshfree_lab.sph.integrate.Walls": Contract(
        lambda **k: integrate.Walls(**k),
        dict(lower=(0.0,), upper=(1.0,)),
        {"lower": ARRAY[:7], "upper": ARRAY[:7]},
    ),
    "meshfree_lab.sph.integrate.Periodic": Contract(
        lambda **k: integrate.Periodic(**k),
        dict(lower=(0.0,), upper=(1.0,)),
        {"lower": ARRAY[:7], "upper": ARRAY[:7]},
    ),
    "meshfree_lab.sph.integrate.SPHModel": Contract(
        lambda **k: integrate.SPHModel(**k),
        dict(kernel=kernels.CubicSpline(1), alpha=1.0),
        {"alpha": REAL[:5], "eps": POS, "density": CHOICE, "energy_pairing": CHOICE},
    ),
    "meshfree_lab.sph.integrate.Rates": result("sph.integrate.SPHModel.rates"),
    "meshfree_lab.sph.integrate.History": result("sph.integrate.run"),
    "meshfree_lab.sph.integrate.NeighbourCache": Contract(
        lambda **k: integrate.NeighbourCache(**k), dict(skin=0.1), {"skin": NONNEG_OPT}
    ),
    "meshfree_lab.sph.integrate.run": Contract(
        lambda **k: integrate.run(**k)[0].x,
        dict(
            model=integrate.SPHModel(
                kernels.CubicSpline(1), boundary=integrate.Periodic((0.0,), (1.0,))
            ),
            state=integrate.ParticleState(
                X1 * 11 / 12,
                0.01 * np.sin(2 * np.pi * X1),
                np.ones(N1),
                np.ones(N1),
                np.full(N1, 1 / N1),
                np.full(N1, 0.12),
            ),
            t_end=0.01,
        ),
        {"t_end": NONNEG, "cfl": POS, "max_steps": INT},
    ),
    "meshfree_lab.sph.riemann.StarState": result("sph.riemann.star_state"),
    "meshfree_lab.sph.riemann.star_state": Contract(
        lambda **k: dataclasses.astuple(riemann.star_state(**k)),
        dict(left=SOD[0], right=SOD[1], gamma=1.4),
        {"left": ARRAY[:7], "right": ARRAY[:7], "gamma": POS, "tol": POS, "max_iter": INT},
        names={"left": ["density", "pressure"], "right": ["density", "pressure"]},
    ),
    "meshfree_lab.sph.riemann.exact": Contract(
        lambda **k: riemann.exact(**k),
        dict(x=np.linspace(-0.5, 0.5, 9), t=0.2, left=SOD[0], right=SOD[1], x0=0.1),
        {"x": ELEMENTWISE[:-1], "t": POS[:-2], "left": ARRAY[:7], "x0": REAL, "gamma": POS},
        names={"left": ["density", "pressure"]},
    ),
    "meshfree_lab.sph.shock_tube_sod.ShockTubeResult": result("sph.shock_tube_sod.shock_tube"),
    "meshfree_lab.sph.shock_tube_sod.SOD_LEFT": data(),
    "meshfree_lab.sph.shock_tube_sod.SOD_RIGHT": data(),
    "meshfree_lab.sph.shock_tube_sod.initial_state": Contract(
        lambda **k: integrate.ParticleState.__repr__ and shock_tube_sod.initial_state(**k).x,
        dict(n_particles=40),
        {"n_particles": INT, "gamma": POS, "x0": REAL, "h_factor": POS},
    ),
    "meshfree_lab.sph.shock_tube_sod.shock_tube": Contract(
        lambda **k: shock_tube_sod.shock_tube(**k).rho,
        dict(n_particles=40, t_end=0.02),
        {"alpha": REAL[:5], "cfl": POS, "eps": POS},
    ),
    "meshfree_lab.sph.tensile.lattice_density": Contract(
        lambda **k: tensile.lattice_density(**k),
        dict(spacing=1.0, h=1.2),
        {"spacing": POS, "h": POS, "mass": POS, "kernel": CHOICE},
    ),
    "meshfree_lab.sph.tensile.growth_rate_squared": Contract(
        lambda **k: tensile.growth_rate_squared(**k),
        dict(k=np.array([0.5, 1.0])),
        {"k": ELEMENTWISE[:6], "h": POS, "c0": POS},
    ),
    "meshfree_lab.sph.tensile.swegle_unstable": Contract(
        lambda **k: tensile.swegle_unstable(**k), dict(p=-0.1), {"p": REAL[:5], "h": POS}
    ),
    "meshfree_lab.sph.tensile.TensileRun": result("sph.tensile.measure_growth"),
    "meshfree_lab.sph.tensile.perturbed_lattice": Contract(
        lambda **k: tensile.perturbed_lattice(**k)[0],
        dict(n_particles=16),
        {"n_particles": INT, "amplitude": REAL, "spacing": POS},
    ),
    "meshfree_lab.sph.tensile.measure_growth": Contract(
        lambda **k: tensile.measure_growth(**k),
        dict(n_particles=16, t_end=2.0),
        {"n_particles": INT, "h": POS, "t_end": NONNEG_OPT},
        allow_nan=("measured", "measured_omega"),
    ),
    "meshfree_lab.sph.viscosity.monaghan_viscosity": Contract(
        lambda **k: viscosity.monaghan_viscosity(**k),
        dict(
            xij=np.array([[0.1], [0.2]]),
            vij=np.array([[-0.5], [0.3]]),
            h_ij=np.full(2, 0.1),
            rho_i=np.ones(2),
            rho_j=np.ones(2),
            c_i=np.ones(2),
            c_j=np.ones(2),
        ),
        {"xij": ARRAY[:7], "h_ij": ARRAY[:7], "rho_i": ARRAY[:7], "alpha": REAL[:5], "eps": POS},
    ),
    "meshfree_lab.sph.viscosity.artificial_stress": Contract(
        lambda **k: viscosity.artificial_stress(**k),
        dict(
            p=np.array([-1.0, 1.0]),
            rho=np.ones(2),
            w_ij=np.array([0.5]),
            w_dp=0.6,
            i=np.array([0]),
            j=np.array([1]),
        ),
        {"p": ARRAY[:7], "rho": ARRAY[:7], "w_dp": POS, "epsilon": NONNEG, "n": INT[:5]},
    ),
    "meshfree_lab.sph.equations.PAIR_RULES": data(),
    "meshfree_lab.sph.equations.pair_support": Contract(
        lambda **k: equations.pair_support(**k),
        dict(support=2.0, h_i=np.array([0.1, 0.2]), h_j=np.array([0.2, 0.2]), rule="mean"),
        {"support": POS, "h_i": ARRAY[:6], "h_j": ARRAY[:6], "rule": CHOICE},
    ),
    "meshfree_lab.galerkin.MULTIPLIERS": data(),
    "meshfree_lab.mls.lsq_condition": Contract(
        lambda **k: mls.lsq_condition(**k),
        dict(x_eval=P2[6:9] + 0.05, nodes=P2, rho=0.6, order=1),
        {"x_eval": POINTS, "nodes": POINTS, "rho": POS},
        allow_nan=("result",),
    ),  # κ = inf is the answer for rank-deficient neighbours
    "meshfree_lab.small_linalg.cholesky_upper": Contract(
        lambda **k: small_linalg.cholesky_upper(**k),
        dict(m=np.repeat((np.eye(3) * 2.0 + 0.5)[:, :, None], 4, axis=2)),
        {"m": ARRAY[:7]},
    ),
    "meshfree_lab.small_linalg.inv_upper": Contract(
        lambda **k: small_linalg.inv_upper(**k),
        dict(r=np.repeat(np.triu(np.ones((3, 3)) + np.eye(3))[:, :, None], 4, axis=2)),
        {"r": ARRAY[:7]},
    ),
    # -------------------------------------------------------------------- order study
    "meshfree_lab.problems.collocation_order.OrderStudy": result(
        "problems.collocation_order.order_study"
    ),
    "meshfree_lab.problems.collocation_order.n_monomials": Contract(
        lambda **k: collocation_order.n_monomials(**k),
        dict(order=2, dim=2),
        {"order": INT[:5], "dim": INT[:5]},
    ),
    "meshfree_lab.problems.collocation_order.order_study_rho_factor": Contract(
        lambda **k: collocation_order.order_study_rho_factor(**k),
        dict(order=3),
        {"order": INT[:5]},
    ),
    "meshfree_lab.problems.collocation_order.corner_support_threshold": Contract(
        lambda **k: collocation_order.corner_support_threshold(**k),
        dict(order=2),
        {"order": INT[:5]},
    ),
    "meshfree_lab.problems.collocation_order.laplacian_truncation": Contract(
        lambda **k: collocation_order.laplacian_truncation(**k),
        dict(
            nodes=BOX,
            u=lambda p: (p**2).sum(1),
            f=lambda p: np.full(len(p), -4.0),
            order=2,
            rho=0.6,
        ),
        {"u": FIELD[:4], "f": FIELD[:4], "order": INT[:5], "rho": POS},
    ),
    "meshfree_lab.problems.collocation_order.order_study": Contract(
        lambda **k: collocation_order.order_study(**k).errors,
        dict(
            make_nodes=lambda dx: nodes.box((0.0, 0.0), (1.0, 1.0), dx),
            manufactured=exact.manufactured("x**2 + y**2"),
            spacings=(0.25, 0.2, 0.125),
            orders=(2,),
            error_points=np.array([[0.3, 0.4], [0.6, 0.5]]),
        ),
        {"spacings": refusals(ARRAY)[:3], "error_points": refusals(POINTS)[:4]},
    ),
    # -------------------------------------------------------------------- variable-h cloud
    "meshfree_lab.problems.variable_h_cloud.CloudRun": result(
        "problems.variable_h_cloud.cloud_run"
    ),
    "meshfree_lab.problems.variable_h_cloud.random_cloud": Contract(
        lambda **k: variable_h_cloud.random_cloud(**k).x,
        dict(n_particles=40, seed=7),
        {"n_particles": INT, "seed": INT[:5], "eta": POS, "energy": POS},
    ),
    "meshfree_lab.problems.variable_h_cloud.pair_force_imbalance": Contract(
        lambda **k: variable_h_cloud.pair_force_imbalance(**k),
        dict(state=variable_h_cloud.random_cloud(n_particles=40), rule="mean"),
        {"rule": CHOICE},
    ),
    "meshfree_lab.problems.variable_h_cloud.cloud_run": Contract(
        lambda **k: variable_h_cloud.cloud_run(**k),
        dict(rule="mean", state=variable_h_cloud.random_cloud(n_particles=40), t_end=0.01),
        {"rule": CHOICE, "t_end": NONNEG, "cfl": POS, "eta": POS},
    ),
    # -------------------------------------------------------------------- verification kit
    **{
        f"meshfree_lab.verify.{n}": Contract(
            note=f"re-exported; the contract of meshfree_lab.verify.{m}.{n} covers it"
        )
        for m, n in (
            ("report", "Check"),
            ("report", "Report"),
            ("operators", "check_operator"),
            ("bvp", "check_poisson"),
            ("bvp", "check_duct"),
            ("particles", "check_sod"),
            ("particles", "check_conservation"),
            ("bvp", "BoundaryProblem"),
            ("bvp", "POISSON_CASES"),
            ("particles", "SOD"),
        )
    },
    "meshfree_lab.verify.report.Check": result("the verify suites"),
    "meshfree_lab.verify.report.Report": result("the verify suites"),
    "meshfree_lab.verify.bvp.BoundaryProblem": result(
        "verify.bvp.POISSON_CASES, handed to a user's solver by check_poisson"
    ),
    "meshfree_lab.verify.bvp.POISSON_CASES": data(),
    "meshfree_lab.verify.particles.SOD": data(),
    "meshfree_lab.verify.operators.LAPLACIAN": data(),
    "meshfree_lab.verify.adapters.CASES_WITH_REACTION": data(),
    "meshfree_lab.verify.adapters.CASES_WITHOUT_REACTION": data(),
    "meshfree_lab.verify.operators.check_operator": Contract(
        lambda **k: verify.check_operator(**k).passed,
        dict(
            operator=vadapters.mls_operator(order=1),
            order=1,
            kinds=("lattice",),
            spacings=(0.25, 0.2, 0.15),
        ),
        {
            "order": INT[:5],
            "spacings": refusals(ARRAY),
            "rate_tol": refusals(POS),
            "reproduction_tol": refusals(POS),
            "kinds": CHOICE,
        },
    ),
    "meshfree_lab.verify.bvp.check_poisson": Contract(
        lambda **k: verify.check_poisson(**k).passed,
        dict(solver=vadapters.fem_solver("P1"), spacings=(0.5, 0.34, 0.25)),
        {"rate_tol": refusals(POS)[:1]},
    ),  # each accepted case runs the whole study (2 s),
    "meshfree_lab.verify.bvp.check_duct": Contract(
        lambda **k: verify.check_duct(**k).passed,
        dict(solver=vadapters.fem_solver("P1"), spacings=(0.5, 0.4, 0.34)),
        {"rate_tol": refusals(POS)[:1]},
    ),
    "meshfree_lab.verify.bvp.duct_reference": Contract(
        lambda **k: verify.bvp.duct_reference(**k).u(np.array([[-2.5, 0.5]])), dict(n=8), {"n": INT}
    ),
    "meshfree_lab.verify.bvp.duct_errors": Contract(
        lambda **k: verify.bvp.duct_errors(**k)["rms"],
        dict(psi=lambda p: np.asarray(p)[:, 1], reference=verify.bvp.duct_reference(n=8)),
        {"psi": FIELD},
    ),
    "meshfree_lab.verify.bvp.duct_rms_points": Contract(
        lambda **k: verify.bvp.duct_rms_points(**k), {}, {}
    ),
    "meshfree_lab.verify.operators.smooth_values": Contract(
        lambda **k: verify.operators.smooth_values(**k),
        dict(points=P2, alpha=(1, 0)),
        {"points": POINTS},
    ),
    "meshfree_lab.verify.operators.operator_errors": Contract(
        lambda **k: verify.operators.operator_errors(**k)[(0, 0)],
        dict(approximations={(0, 0): np.zeros(len(P2))}, points=P2),
        {"points": POINTS},
    ),
    "meshfree_lab.verify.particles.check_sod": Contract(
        lambda **k: verify.check_sod(**k).passed,
        dict(outputs=vadapters.sph_sod_outputs(n_particles=(40, 80, 160), t_end=0.05), t=0.05),
        {"t": POS, "l1_factor": POS, "position_tol": POS},
    ),
    "meshfree_lab.verify.particles.check_conservation": Contract(
        lambda **k: verify.check_conservation(**k).passed,
        dict(mass=np.ones(5), momentum=np.zeros(5), energy=np.full(5, 2.0)),
        {"mass": ARRAY[:7], "momentum": ARRAY[:7], "energy": ARRAY[:7], "tol": POS},
    ),
    "meshfree_lab.verify.adapters.collocation_solver": Contract(
        lambda **k: callable(vadapters.collocation_solver(**k)), dict(order=2), {"order": INT[:5]}
    ),
    "meshfree_lab.verify.adapters.efg_solver": Contract(
        lambda **k: callable(vadapters.efg_solver(**k)),
        dict(order=1, bc="nitsche"),
        {"order": INT[:5], "bc": CHOICE},
    ),
    "meshfree_lab.verify.adapters.fem_solver": Contract(
        lambda **k: callable(vadapters.fem_solver(**k)), dict(element="P1"), {"element": CHOICE}
    ),
    "meshfree_lab.verify.adapters.mls_operator": Contract(
        lambda **k: callable(vadapters.mls_operator(**k)),
        dict(order=2, support_factor=3.0),
        {"order": INT[:5], "method": CHOICE, "support_factor": refusals(POS_OR_NONE)},
    ),
    "meshfree_lab.verify.adapters.sph_sod_outputs": Contract(
        lambda **k: vadapters.sph_sod_outputs(**k),
        dict(n_particles=(40, 80), t_end=0.02),
        {"t_end": refusals(NONNEG)},
    ),
    # -------------------------------------------------------------------- tooling
    **{
        f"meshfree_lab.edition.{n}": tooling(
            "tests/test_edition_html.py, tests/test_edition_student.py"
        )
        for n in (
            "Chapter",
            "ChapterError",
            "BuildError",
            "chapters",
            "chapter_title",
            "record_anchor",
            "execute",
            "html_exporter",
            "build_html",
            "build_student",
            "main",
            "ROOT",
            "BOOK",
            "OVERVIEW",
            "check_figures",
            "figure_cells",
        )
    },
    "meshfree_lab.edition.check_records": Contract(
        lambda **k: meshfree_lab.edition.check_records(**k), dict(records=paper.REGISTRY)
    ),
    "meshfree_lab.edition.sanitize_html": Contract(
        lambda **k: meshfree_lab.edition.sanitize_html(**k),
        dict(fragment="<p>$x$</p>"),
        {
            "fragment": [
                Case("bytes", lambda v, k=0: b"<p>", REFUSE),
                Case("None", lambda v, k=0: None, REFUSE),
            ]
        },
    ),
    **{
        f"meshfree_lab.plotting.{n}": tooling("the chapters (nbval), figures only")
        for n in ("use_book_style", "figure", "finish", "convergence", "node_set", "field")
    },
    # -------------------------------------------------------------------- architecture
    "meshfree_lab.galerkin.SpaceOptions": data("an option group, validated by galerkin.solve"),
    "meshfree_lab.collocation.SolverOptions": data(
        "an option group, validated by collocation.solve_poisson before assembly"
    ),
    "meshfree_lab.galerkin.QuadratureOptions": data("an option group, validated by galerkin.solve"),
    "meshfree_lab.galerkin.BoundaryOptions": data("an option group, validated by galerkin.solve"),
    "meshfree_lab.geometry.RectangleMinusDisk": Contract(
        lambda lower, upper, center, radius, points: geometry.RectangleMinusDisk(
            lower, upper, center, radius
        ).inside(points),
        dict(
            lower=(-1.0, -1.0), upper=(1.0, 1.0), center=(0.0, 0.0), radius=0.4, points=2 * P2 - 1
        ),
        {"radius": POS, "center": ARRAY[:7], "points": POINTS},
    ),
    "meshfree_lab.geometry.node_set": Contract(
        lambda **k: geometry.node_set(**k).points,
        dict(geometry="square", spacing=0.25),
        {"spacing": POS, "interior": CHOICE},
    ),
    "meshfree_lab.geometry.GeometryNodeSet": result("geometry.node_set"),
    "meshfree_lab.geometry.duct_domain_mask": Contract(
        lambda **k: geometry.duct_domain_mask(**k),
        dict(
            points=np.array([[0.0, 0.0], [2.0, 0.5], [3.5, 0.0]]),
            half_length=3.0,
            half_height=1.0,
            radius=0.5,
        ),
        {"points": [c for c in POINTS if c.label not in ("nan", "inf", "-inf")]},
        note="a mask: a non-finite point is outside (False); require_in_duct refuses it",
    ),
    "meshfree_lab.geometry.require_in_duct": Contract(
        lambda **k: geometry.require_in_duct(**k),
        dict(
            points=np.array([[1.0, 0.0], [2.0, 0.5]]), half_length=3.0, half_height=1.0, radius=0.5
        ),
        {"points": POINTS},
    ),
    "meshfree_lab.geometry.LoopBoundaryRule": result("geometry.RectangleMinusDisk.boundary_rule"),
    "meshfree_lab.mls_space.MLSSpace": Contract(
        lambda points, **k: mls_space.MLSSpace(**k).at(points)[(0, 0)],
        dict(nodes=P2, rho=0.6, order=1, window=kernels.QuarticSpline(2), points=P2[6:9] + 0.05),
        {"points": POINTS, "nodes": POINTS, "rho": POS, "order": INT[:5], "method": CHOICE},
    ),
    "meshfree_lab.mls_space.VALUE": data(),
    "meshfree_lab.mls_space.GRADIENT_2D": data(),
    "meshfree_lab.mls_space.METHODS": data(),
    "meshfree_lab.rates.Convergence": result("rates.convergence"),
    "meshfree_lab.rates.convergence": Contract(
        lambda **k: rates.convergence(**k).rate["error"],
        dict(error_of=lambda h: 2.0 * h**2, h=[0.4, 0.2, 0.1]),
        {"h": ARRAY},
    ),
    "meshfree_lab.rates.rms": Contract(
        lambda **k: rates.rms(**k), dict(a=[1.0, 2.0]), {"a": ELEMENTWISE}
    ),
    "meshfree_lab.sph.density.neighbor_counts": Contract(
        lambda **k: density.neighbor_counts(**k),
        dict(x=P2, h=H2),
        {"x": PARTICLES, "h": POS, "kernel": CHOICE},
    ),
    "meshfree_lab.sph.integrate.NeighborCache": Contract(
        lambda **k: integrate.NeighborCache(**k), dict(skin=0.1), {"skin": NONNEG_OPT}
    ),
    "meshfree_lab.boundary_conditions.BoundaryTerms": result("galerkin.solve (its boundary terms)"),
    "meshfree_lab.boundary_conditions.boundary_matrices": Contract(
        lambda **k: boundary_conditions.boundary_matrices(**k),
        dict(
            trial=galerkin.shape_matrices(P2[6:9] + 0.05, P2, 0.6, 1, kernels.QuarticSpline(2)),
            weights=np.full(3, 0.1),
            normals=np.tile([1.0, 0.0], (3, 1)),
        ),
        {"weights": ARRAY[:7], "normals": ARRAY[:7]},
    ),
    "meshfree_lab.boundary_conditions.penalize": Contract(
        lambda **k: boundary_conditions.penalize(**k)[1],
        dict(K=sps.identity(25, format="csr"), F=np.ones(25), terms=BTERMS, alpha=10.0),
        {"alpha": POS, "F": ARRAY[:7]},
    ),
    "meshfree_lab.boundary_conditions.nitsche": Contract(
        lambda **k: boundary_conditions.nitsche(**k)[1],
        dict(K=sps.identity(25, format="csr"), F=np.ones(25), terms=BTERMS, alpha=10.0),
        {"alpha": POS, "F": ARRAY[:7]},
    ),
    "meshfree_lab.boundary_conditions.multiplier_constraint": Contract(
        lambda **k: boundary_conditions.multiplier_constraint(**k)[2],
        dict(terms=BTERMS, brule=BRULE, multiplier="linear"),
        {"multiplier": CHOICE},
    ),
    "meshfree_lab.boundary_conditions.lagrange": Contract(
        lambda **k: boundary_conditions.lagrange(**k)[1],
        dict(
            K=sps.identity(3, format="csr"),
            F=np.ones(3),
            constraint=sps.csr_matrix(np.eye(3)[:, :1]),
            q=np.ones(1),
        ),
        {"q": ARRAY[:7], "F": ARRAY[:7]},
    ),
    "meshfree_lab.boundary_conditions.replace_rows": Contract(
        lambda **k: boundary_conditions.replace_rows(**k)[1],
        dict(
            K=sps.identity(3, format="csr"),
            F=np.ones(3),
            rows=np.array([0, 2]),
            values=np.array([1.0, 2.0]),
        ),
        {"values": ARRAY[:7], "F": ARRAY[:7]},
    ),
    "meshfree_lab.validation.integer": tooling("tests/test_validation.py (the checks themselves)"),
    "meshfree_lab.validation.positive": tooling("tests/test_validation.py (the checks themselves)"),
    "meshfree_lab.validation.one_of": tooling("tests/test_validation.py (the checks themselves)"),
    "meshfree_lab.validation.callable_or": tooling(
        "tests/test_validation.py (the checks themselves)"
    ),
    "meshfree_lab.validation.as_rng": tooling("tests/test_validation.py (the checks themselves)"),
    "meshfree_lab.validation.deprecated_alias": tooling(
        "tests/test_validation.py (the checks themselves)"
    ),
    "meshfree_lab.validation.real_scalar": tooling(
        "tests/test_validation.py (the checks themselves)"
    ),
    "meshfree_lab.validation.real_array": tooling(
        "tests/test_validation.py (the checks themselves)"
    ),
    "meshfree_lab.validation.field_values": tooling(
        "tests/test_validation.py (the checks themselves)"
    ),
    "meshfree_lab.validation.positive_int": tooling(
        "tests/test_validation.py (the checks themselves)"
    ),
}

# duplicate names (re-exports): the same object, the same contract
for _alias, _target in [
    ("meshfree_lab.problems.duct_flow", "meshfree_lab.problems.duct.duct_flow"),
    ("meshfree_lab.problems.DuctFlow", "meshfree_lab.problems.duct.DuctFlow"),
    ("meshfree_lab.problems.PROBES", "meshfree_lab.problems.duct.PROBES"),
    ("meshfree_lab.problems.duct_nodes", "meshfree_lab.problems.duct.duct_nodes"),
]:
    CONTRACTS[_alias] = CONTRACTS[_target]


def _exercise_contracts():
    """The exercise checkers judge a student's answer: tests/test_exercises.py feeds each one
    wrong answers (this suite does not duplicate that)."""
    import meshfree_lab.exercises as exercises

    out = {}
    modules = [exercises] + [
        importlib.import_module(m.name)
        for m in pkgutil.iter_modules(exercises.__path__, "meshfree_lab.exercises.")
        if not m.name.rsplit(".", 1)[-1].startswith("_")
    ]
    for module in modules:
        for n in getattr(module, "__all__", ()):
            out[f"{module.__name__}.{n}"] = tooling("tests/test_exercises.py (wrong answers)")
    return out


CONTRACTS.update(_exercise_contracts())

#: the SPH method laid out in modules; sph.integrate re-exports them, and sph.shock_tube_sod,
#: sph.tensile, sph.riemann are aliases of the modules that moved to problems/ and reference/
MOVED = {
    **{
        f"sph.integrate.{n}": f"sph.{m}.{n}"
        for n, m in (
            ("ParticleState", "state"),
            ("Free", "boundaries"),
            ("Walls", "boundaries"),
            ("Periodic", "boundaries"),
            ("SPHModel", "model"),
            ("Rates", "model"),
            ("NeighborCache", "model"),
            ("NeighbourCache", "model"),
            ("History", "time_loop"),
            ("run", "time_loop"),
        )
    },
    **{
        k[len("meshfree_lab.") :]: k[len("meshfree_lab.") :].replace("sph.", new, 1)
        for k in list(CONTRACTS)
        for old, new in (
            ("meshfree_lab.sph.riemann.", "reference."),
            ("meshfree_lab.sph.tensile.", "problems."),
            ("meshfree_lab.sph.shock_tube_sod.", "problems."),
        )
        if k.startswith(old)
    },
}
for old, new in MOVED.items():
    CONTRACTS[f"meshfree_lab.{new}"] = CONTRACTS[f"meshfree_lab.{old}"]
    CONTRACTS[f"meshfree_lab.{old}"] = Contract(note=f"the old path of meshfree_lab.{new}")

_TG_STATE = taylor_green.lattice_state(8, 0.01)
_TWO = neighbors.find_pairs(P2, P2, 0.5)
_TWO_PK = equations.pair_kernel(kernels.CubicSpline(2), _TWO, np.full(len(P2), 0.25))
CONTRACTS.update(
    {
        "meshfree_lab.sph.physical_viscosity.morris_factor": Contract(
            lambda **k: physical_viscosity.morris_factor(**k),
            dict(pairs=_TWO, grad=_TWO_PK.grad, h_pair=_TWO_PK.h, eps=0.01),
            {"eps": POS},
        ),
        "meshfree_lab.sph.physical_viscosity.morris_viscous_rate": Contract(
            lambda **k: physical_viscosity.morris_viscous_rate(**k),
            dict(
                pairs=_TWO,
                m_all=np.ones(len(P2)),
                rho_all=np.ones(len(P2)),
                v_all=P2.copy(),
                nu_all=0.01,
                factor=physical_viscosity.morris_factor(_TWO, _TWO_PK.grad, _TWO_PK.h),
            ),
            {"nu_all": NONNEG},
        ),
        "meshfree_lab.sph.physical_viscosity.morris_heating": Contract(
            lambda **k: physical_viscosity.morris_heating(**k),
            dict(
                pairs=_TWO,
                m_all=np.ones(len(P2)),
                rho_all=np.ones(len(P2)),
                v_all=P2.copy(),
                nu_all=0.01,
                factor=physical_viscosity.morris_factor(_TWO, _TWO_PK.grad, _TWO_PK.h),
            ),
            {"nu_all": NONNEG},
        ),
        "meshfree_lab.problems.taylor_green.TaylorGreenRun": result(
            "problems.taylor_green.taylor_green"
        ),
        "meshfree_lab.problems.taylor_green.exact": Contract(
            lambda **k: taylor_green.exact(**k),
            dict(x=P2, t=0.1, nu=0.01),
            {"t": REAL, "nu": NONNEG},
        ),
        "meshfree_lab.problems.taylor_green.relative_l1": Contract(
            lambda **k: taylor_green.relative_l1(**k),
            dict(x=_TG_STATE.x, v=_TG_STATE.v, volume=_TG_STATE.m / _TG_STATE.rho, t=0.0, nu=0.01),
            {"nu": NONNEG},
        ),
        "meshfree_lab.problems.taylor_green.lattice_state": Contract(
            lambda **k: taylor_green.lattice_state(**k).x,
            dict(nx=8, nu=0.01),
            {"nx": INT, "hdx": POS, "perturb": NONNEG},
        ),
        "meshfree_lab.problems.taylor_green.taylor_green": Contract(
            lambda **k: taylor_green.taylor_green(**k).l1,
            dict(nx=8, re=10.0, t_end=0.005),
            {"nx": refusals(INT), "re": refusals(POS), "t_end": refusals(POS)},
        ),
        "meshfree_lab.problems.gresho_chan.P_FAR": data(),
        "meshfree_lab.problems.gresho_chan.GRADIENT_ESTIMATES": data(),
        "meshfree_lab.problems.gresho_chan.GreshoChanRun": result(
            "problems.gresho_chan.gresho_chan"
        ),
        "meshfree_lab.problems.gresho_chan.exact": Contract(
            lambda **k: gresho_chan.exact(**k), dict(x=P2), {}
        ),
        "meshfree_lab.problems.gresho_chan.particles": Contract(
            lambda **k: gresho_chan.particles(**k),
            dict(nx=10, perturb=0.1),
            {"nx": INT, "perturb": NONNEG},
        ),
        "meshfree_lab.problems.gresho_chan.pressure_gradient_error": Contract(
            lambda **k: gresho_chan.pressure_gradient_error(**k)["bonet-lok"],
            dict(nx=20, perturb=0.1),
            {"nx": refusals(INT), "perturb": refusals(NONNEG)},
        ),
        "meshfree_lab.problems.gresho_chan.gresho_chan": Contract(
            lambda **k: gresho_chan.gresho_chan(**k).l1,
            dict(nx=10, t_end=0.005),
            {"nx": refusals(INT)},
        ),
        "meshfree_lab.problems.tensile_2d.LatticeRun": result("problems.tensile_2d.lattice_run"),
        "meshfree_lab.problems.tensile_2d.swegle_sign": Contract(
            lambda **k: tensile_2d.swegle_sign(**k),
            dict(p0=-0.1, hdx=1.2),
            {"hdx": POS},
        ),
        "meshfree_lab.problems.tensile_2d.lattice_run": Contract(
            lambda **k: tensile_2d.lattice_run(**k).rms,
            dict(nx=6, t_end=0.5),
            {"nx": refusals(INT), "amplitude": refusals(POS)},
            allow_nan=("growth_rate",),
        ),
    }
)


def _tooling_contracts():
    """The book tooling (editions, the nbgrader course, the execution cache) and the explorers
    read the repository's own chapters, not a caller's data: their own tests cover them."""
    import meshfree_lab.explorers
    import meshfree_lab.tools

    where = (
        "tests/test_edition_html.py, tests/test_edition_student.py, tests/test_tools.py, "
        "tests/test_nbgrader.py; explorers: the chapters (nbval), tests/test_browser.py"
    )
    modules = [meshfree_lab.edition, meshfree_lab.explorers] + [
        importlib.import_module(m.name)
        for m in pkgutil.iter_modules(meshfree_lab.tools.__path__, "meshfree_lab.tools.")
    ]
    return {
        f"{module.__name__}.{n}": tooling(where)
        for module in modules
        for n in getattr(module, "__all__", ())
    }


for _name, _contract in _tooling_contracts().items():
    CONTRACTS.setdefault(_name, _contract)
# the record check and the sanitiser keep their contracts under their new home
for _n in ("check_records", "sanitize_html"):
    CONTRACTS[f"meshfree_lab.tools.safety.{_n}"] = CONTRACTS[f"meshfree_lab.edition.{_n}"]


def public_names():
    """Every ``module.name`` of every module's ``__all__`` (records are data modules)."""
    out = set()
    for info in pkgutil.walk_packages(meshfree_lab.__path__, "meshfree_lab."):
        if info.name.startswith("meshfree_lab.records") or info.name.split(".")[-1].startswith("_"):
            continue
        module = importlib.import_module(info.name)
        out |= {f"{info.name}.{n}" for n in getattr(module, "__all__", ())}
    return out


def test_every_public_name_has_a_contract():
    names = public_names()
    missing = sorted(names - set(CONTRACTS))
    assert not missing, f"public names without a hostile-input contract: {missing}"
    stale = sorted(set(CONTRACTS) - names)
    assert not stale, f"contracts for names that are no longer public: {stale}"
    for name, c in CONTRACTS.items():
        assert c.call is not None or c.note, name


CALLABLE = sorted(n for n, c in CONTRACTS.items() if c.call is not None)


@pytest.mark.parametrize("name", CALLABLE)
def test_valid_arguments_give_a_finite_result(name):
    c = CONTRACTS[name]
    out = c.call(**c.valid)
    _assert_finite(out, c.allow_nan, name)


# ------------------------------------------------------------------------------------------
# the contract
# ------------------------------------------------------------------------------------------
def _leaves(obj, path="result", depth=0):
    """(path, ndarray) for every float array or number inside a result."""
    if depth > 4:
        return
    if sps.issparse(obj):
        yield path, obj.data
    elif isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc":
            yield path, obj
    elif isinstance(obj, (float, np.floating)):
        yield path, np.asarray(obj)
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaves(v, f"{path}[{k!r}]", depth + 1)
    elif isinstance(obj, (tuple, list)):
        for k, v in enumerate(obj):
            yield from _leaves(v, f"{path}[{k}]", depth + 1)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from _leaves(getattr(obj, f.name), f"{path}.{f.name}", depth + 1)


def _assert_finite(out, allow_nan, name):
    for path, arr in _leaves(out):
        if any(path.endswith(a) or f".{a}" in path for a in allow_nan):
            continue
        assert np.all(np.isfinite(arr)), f"{name}: {path} holds NaN or inf nobody put in"


TIMING = ("wall_time", "timings", "seconds")


def _assert_same(a, b, name, rtol=1e-9):
    la = [(p, x) for p, x in _leaves(a) if not any(t in p for t in TIMING)]
    lb = [(p, x) for p, x in _leaves(b) if not any(t in p for t in TIMING)]
    assert [p for p, _ in la] == [p for p, _ in lb], name
    for (path, x), (_, y) in zip(la, lb):
        assert x.shape == y.shape, f"{name}: {path} shape {x.shape} != {y.shape}"
        scale = max(1.0, float(np.max(np.abs(y)))) if y.size else 1.0
        assert np.allclose(x, y, rtol=rtol, atol=rtol * scale, equal_nan=True), f"{name}: {path}"


#: the phrases a message may use for an argument of these names
ALIASES = {
    "points": ["point(s)", "evaluation points"],
    "x_eval": ["evaluation point"],
    # particle positions: a refusal may name the particle set's consequence (a length
    # that no longer matches m or h, a singular moment at an evaluation point)
    "x": ["particle", "evaluation point", "smoothing length"],
}


def _names_argument(message, arg, extra):
    words = [arg, *extra, *ALIASES.get(arg, ())]
    return any(re.search(rf"(?<![A-Za-z_]){re.escape(w)}(?![A-Za-z_])", message) for w in words)


CASES = [
    (name, arg, k)
    for name in CALLABLE
    for arg, cases in CONTRACTS[name].args.items()
    for k in range(len(cases))
]


def _run_case(name, arg, k, position):
    c = CONTRACTS[name]
    case = c.args[arg][k]
    valid = c.valid[arg] if arg in c.valid else _default(name, arg)
    kwargs = dict(c.valid)
    kwargs[arg] = (
        case.make(valid, position)
        if "k" in inspect.signature(case.make).parameters
        else case.make(valid)
    )
    if case.expect in (REFUSE, EITHER):
        try:
            got = c.call(**kwargs)
        except c.errors as exc:
            msg = str(exc)
            assert _names_argument(msg, arg, c.names.get(arg, ())), (
                f"{name}({arg}={case.label}): {type(exc).__name__} does not name {arg!r}: {msg}"
            )
            return
        if case.expect == REFUSE:
            pytest.fail(
                f"{name}({arg}={case.label}) was accepted; it must be refused naming {arg!r}"
            )
    canonical = dict(c.valid)
    if case.canonical is None:
        canonical[arg] = valid
    elif "k" in inspect.signature(case.canonical).parameters:
        canonical[arg] = case.canonical(valid, position)
    else:
        canonical[arg] = case.canonical(valid)
    expected = c.call(**canonical)
    if case.expect == SAME:
        got = c.call(**kwargs)
    _assert_same(
        got, expected, f"{name}({arg}={case.label})", rtol=1e-5 if case.label == "float32" else 1e-9
    )
    _assert_finite(got, c.allow_nan, name)


def _default(name, arg):
    """The default of ``arg`` in the signature of the public object ``name``."""
    obj = paper.resolve(name)
    sig = inspect.signature(obj.__init__ if inspect.isclass(obj) else obj)
    if arg not in sig.parameters or sig.parameters[arg].default is inspect.Parameter.empty:
        raise KeyError(f"{name}: give a valid value for {arg!r} in the contract")
    return sig.parameters[arg].default


def _xfail_reason(name, arg, label):
    c = CONTRACTS[name]
    return c.xfail.get((arg, label)) or c.xfail.get(arg)


def _check_cases(name, cases, position, failures):
    c = CONTRACTS[name]
    for arg, k in cases:
        label = c.args[arg][k].label
        reason = _xfail_reason(name, arg, label)
        try:
            _run_case(name, arg, k, position)
        except (Exception, pytest.fail.Exception) as exc:  # every failure: reported or xfailed
            if reason:
                failures.setdefault(reason, []).append(f"{arg}={label}")
                continue
            raise AssertionError(f"{name}({arg}={label}): {type(exc).__name__}: {exc}") from exc


@pytest.mark.parametrize("name", CALLABLE)
def test_hostile_arguments_are_refused_or_answered_correctly(name):
    """Every input class once, then hypothesis moves the bad entry around the array."""
    c = CONTRACTS[name]
    cases = [(arg, k) for arg, cs in c.args.items() for k in range(len(cs))]
    if not cases:
        return
    failures = {}
    _check_cases(name, cases, 0, failures)
    moved = [
        (arg, k)
        for arg, k in cases
        if c.args[arg][k].label in ("nan", "inf", "-inf")
        and not _xfail_reason(name, arg, c.args[arg][k].label)
    ]
    if moved:

        @settings(max_examples=4, database=None)
        @given(st.sampled_from(moved), st.integers(0, 10**6))
        def probe(case, position):
            _check_cases(name, [case], position, failures)

        probe()
    expected = {r for (key, r) in c.xfail.items()}
    unexpected_pass = [
        r
        for r in expected
        if r not in failures
        and any(_xfail_reason(name, arg, c.args[arg][k].label) == r for arg, k in cases)
    ]
    assert not unexpected_pass, f"{name}: fixed, remove the xfail: {unexpected_pass}"
    if failures:
        pytest.xfail("; ".join(f"{r} [{', '.join(sorted(set(v)))}]" for r, v in failures.items()))


# ------------------------------------------------------------------------------------------
# exact answers: invariances
# ------------------------------------------------------------------------------------------
offsets = st.sampled_from([0.0, 1e-8, -3.5, 1e3, -7e4, 1e6])
scales = st.sampled_from([1e-8, 1e-4, 0.3, 1.0, 7.0, 1e4, 1e6])


@given(st.integers(0, 2**31), offsets, scales)
def test_neighbour_pairs_do_not_depend_on_position_or_units(seed, offset, scale):
    rng = np.random.default_rng(seed)
    x = rng.random((40, 2))
    radius = 0.2
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    if np.min(np.abs(d - radius)) < 1e-6:  # a pair on the rim is a tie of round-off
        return
    ref = neighbors.find_pairs(x, x, radius)
    got = neighbors.find_pairs(x * scale + offset, x * scale + offset, radius * scale)
    assert np.array_equal(ref.i, got.i) and np.array_equal(ref.j, got.j)
    # distances carry the round-off of the coordinates: a few ulps of |offset| + scale
    assert np.allclose(got.r, ref.r * scale, rtol=1e-9, atol=1e-14 * (abs(offset) + scale))


@pytest.mark.parametrize("name", sorted(kernels.KERNELS))
@given(scale=scales, dim=st.sampled_from([1, 2, 3]))
def test_kernels_scale_exactly(name, scale, dim):
    kern = kernels.get_kernel(name, dim=dim)
    r, h = np.linspace(0.0, 0.9, 10), 0.4
    assert np.allclose(kern(r * scale, h * scale) * scale**dim, kern(r, h), rtol=1e-12, atol=0)
    assert np.allclose(
        kern.dr(r * scale, h * scale) * scale ** (dim + 1), kern.dr(r, h), rtol=1e-12, atol=1e-300
    )


@given(offsets, scales)
def test_box_nodes_move_and_scale_with_the_box(offset, scale):
    ref = nodes.box((0.0, 0.0), (2.0, 1.0), 0.1)
    got = nodes.box((offset, offset), (offset + 2.0 * scale, offset + 1.0 * scale), 0.1 * scale)
    assert np.array_equal(got.labels, ref.labels) and np.array_equal(got.normals, ref.normals)
    assert np.allclose(
        (got.points - offset) / scale, ref.points, atol=1e-9 * (1 + abs(offset) / scale)
    )


@given(offsets, scales)
def test_mls_shape_functions_do_not_depend_on_position_or_units(offset, scale):
    x = nodes.jittered_lattice((0.0, 0.0), (1.0, 1.0), 0.125, 4)
    ev = np.array([[0.3, 0.4], [0.55, 0.61]])
    alphas = ((0, 0), (1, 0), (0, 2))
    ref = mls.shape_functions(ev, x, 0.4, order=2, derivatives=alphas)
    got = mls.shape_functions(
        ev * scale + offset, x * scale + offset, 0.4 * scale, order=2, derivatives=alphas
    )
    for a in alphas:
        # Ψ^[α] carries the units of ∂^α: length^−|α|
        want = ref[a].toarray() / scale ** sum(a)
        tol = 1e-7 * (1 + abs(offset) / scale) * np.max(np.abs(want))
        assert np.allclose(got[a].toarray(), want, rtol=1e-7, atol=tol), (a, offset, scale)


@given(offsets, scales)
def test_sph_interpolation_does_not_depend_on_position_or_units(offset, scale):
    x = nodes.jittered_lattice((0.0, 0.0), (1.0, 1.0), 0.125, 5)
    m = np.full(len(x), 1.0 / len(x))
    ref = approximation.interpolation_matrix(x, 0.15, m, np.ones(len(x))).toarray()
    got = approximation.interpolation_matrix(
        x * scale + offset, 0.15 * scale, m * scale**2, np.ones(len(x))
    ).toarray()
    assert np.allclose(got, ref, rtol=1e-8, atol=1e-8 * (1 + abs(offset) / scale))


@given(st.floats(-50.0, 50.0), st.sampled_from([1e-6, 1e-2, 1.0, 1e3]))
def test_exact_riemann_solution_is_galilean_and_scale_invariant(shift, scale):
    (rl, ul, pl), (rr, ur, pr) = SOD
    x = np.linspace(-0.45, 0.45, 31)
    ref = riemann.exact(x, 0.2, SOD[0], SOD[1])
    moved = riemann.exact(x + shift * 0.2, 0.2, (rl, ul + shift, pl), (rr, ur + shift, pr))
    for a, b, k in zip(ref, moved, range(4)):
        assert np.allclose(
            b - (shift if k == 1 else 0.0), a, rtol=1e-10, atol=1e-9 * (1 + abs(shift))
        )
    zoomed = riemann.exact(x * scale, 0.2 * scale, SOD[0], SOD[1])
    for a, b in zip(ref, zoomed):
        assert np.allclose(a, b, rtol=1e-12, atol=0)


# ------------------------------------------------------------------------------------------
# no extrapolation, no endless solves
# ------------------------------------------------------------------------------------------
OUTSIDE = np.array([[0.5, 0.5], [1.5, 0.5]])


def test_solutions_refuse_to_extrapolate_outside_their_domain():
    efg = galerkin.solve(lambda p: np.ones(len(p)), "square", 0.25, order=1)
    col = collocation.solve_poisson(BOX, 1.0)
    ref = fem.solve(fem.square_mesh(4), lambda p: np.ones(len(p)), element="P1")
    for name, fn in [("galerkin", efg.u), ("collocation", col.u), ("fem", ref.u)]:
        with pytest.raises(ValueError, match="outside"):
            fn(OUTSIDE)
        assert np.all(np.isfinite(fn(OUTSIDE[:1]))), name


def test_sph_interpolation_reports_points_no_particle_reaches():
    x = nodes.lattice((0.0, 0.0), (1.0, 1.0), 0.125)
    m, rho = np.full(len(x), 1 / len(x)), np.ones(len(x))
    with pytest.raises(ValueError, match="x_eval"):
        approximation.interpolation_matrix(
            x, 0.1, m, rho, x_eval=np.array([[0.5, 0.5], [3.0, 3.0]])
        )


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"rtol": float("nan")}, "rtol"),
        ({"rtol": 0.0}, "rtol"),
        ({"rtol": -1.0}, "rtol"),
        ({"rtol": 1.0}, "rtol"),
        ({"rtol": 1e-20}, "rtol"),
        ({"rtol": "1e-8"}, "rtol"),
        ({"rtol": True}, "rtol"),
        ({"maxiter": 0}, "maxiter"),
        ({"maxiter": -5}, "maxiter"),
        ({"maxiter": 2.5}, "maxiter"),
        ({"maxiter": None}, "maxiter"),
        ({"ilu_drop_tol": -1e-3}, "ilu_drop_tol"),
        ({"ilu_fill_factor": 0.5}, "ilu_fill_factor"),
        ({"time_limit": 0.0}, "time_limit"),
        ({"iterative_method": "cg"}, "iterative_method"),
    ],
)
def test_iterative_solver_controls_are_checked_before_any_work(kwargs, word):
    ns = nodes.box((0.0, 0.0), (1.0, 1.0), 0.1)  # 121 nodes
    t0 = time.perf_counter()
    with pytest.raises((ValueError, TypeError), match=rf"\b{word} must\b|{word}=|\b{word}\b must"):
        collocation.solve_poisson(ns, 1.0, solver="iterative", **kwargs)
    assert time.perf_counter() - t0 < 5.0


def _nearly_singular_box():
    ns = nodes.box((0.0, 0.0), (1.0, 1.0), 0.1)
    k = np.flatnonzero(ns.interior)[20]
    pts = np.vstack([ns.points, ns.points[k] + 1e-10])  # a nearly coincident node
    return nodes.NodeSet(
        pts, np.append(ns.labels, "interior"), np.vstack([ns.normals, [0, 0]]), 0.1
    )


def test_an_unreachable_tolerance_stops_early_with_a_clear_message():
    ns = _nearly_singular_box()
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="stagnated"):
        collocation.solve_poisson(
            ns,
            1.0,
            solver="iterative",
            iterative_method="bicgstab",
            rtol=1e-14,
            maxiter=10**6,
            ilu_drop_tol=0.2,
            ilu_fill_factor=1,
        )
    with pytest.raises(ValueError, match=r"time limit \(time_limit=0.001 s\)"):
        collocation.solve_poisson(
            ns,
            1.0,
            solver="iterative",
            rtol=1e-14,
            maxiter=10**6,
            ilu_drop_tol=0.2,
            ilu_fill_factor=1,
            time_limit=1e-3,
        )
    assert time.perf_counter() - t0 < 10.0


def test_a_run_that_leaves_the_ideal_gas_model_is_refused():
    # two streams moving apart without viscosity: the expansion drives e below zero (on the
    # main line before this check the run returned e = -2.4e-4 silently)
    n = 100
    x = np.linspace(-0.5, 0.5, n)[:, None]
    dx = 1.0 / (n - 1)
    state = integrate.ParticleState(
        x, np.sign(x) * 2.0, np.ones(n), np.full(n, 1e-3), np.full(n, dx), np.full(n, 2 * dx)
    )
    model = integrate.SPHModel(kernels.CubicSpline(1), alpha=0.0, beta=0.0)
    with pytest.raises(ValueError, match="left the ideal-gas model .* e = -"):
        integrate.run(model, state, 0.05)
