"""Node and particle sets: lattices, random and quasi-random clouds, labelled domains.

Point arrays are ``(N, dim)``.  Randomness is always passed in: ``rng`` is a
``numpy.random.Generator`` or an integer seed (``numpy.random.default_rng(rng)``);
there is no hidden global state.

The labelled sets (``NodeSet``) carry, for each node, a boundary label
(``"interior"`` or the name of the boundary piece) and the outward unit normal
(zero for interior nodes): what collocation and Galerkin methods need to impose
boundary conditions (section 3 and 4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from meshfree_lab.validation import as_rng, integer, real_array, real_scalar

__all__ = [
    "NodeSet",
    "as_rng",
    "lattice",
    "jittered_lattice",
    "uniform_random",
    "sobol",
    "halton",
    "box",
    "cloud",
    "mirror_particles",
    "box_minus_disk",
    "graded_box_minus_disk",
    "disk_boundary",
]


#: the placements of ``cloud`` (and of the interior of ``box``)
CLOUD_KINDS = ("lattice", "jittered", "random", "sobol", "halton")


def _box_bounds(lower, upper):
    lower = np.atleast_1d(real_array(lower, "lower", finite=False))
    upper = np.atleast_1d(real_array(upper, "upper", finite=False))
    if lower.shape != upper.shape or lower.ndim != 1 or lower.size not in (1, 2, 3):
        raise ValueError(
            f"lower and upper must be sequences of 1-3 coordinates of equal length "
            f"(got {lower.shape} and {upper.shape})"
        )
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise ValueError("lower and upper must be finite")
    if np.any(upper <= lower):
        raise ValueError(f"upper must exceed lower in every coordinate (got {lower}, {upper})")
    return lower, upper


def _counts(lower, upper, spacing):
    spacing = real_scalar(spacing, "spacing", finite=False)
    if not np.isfinite(spacing) or spacing <= 0:
        raise ValueError(f"spacing must be positive and finite (got {spacing})")
    n = np.rint((upper - lower) / spacing).astype(int)
    if np.any(n < 1):
        raise ValueError(f"spacing {spacing} is larger than the box; make it smaller")
    return n


def lattice(lower, upper, spacing, *, centred=False):
    """A regular lattice in the box [lower, upper].

    Parameters
    ----------
    lower, upper : sequence of float, length dim
        Corners of the box.
    spacing : float
        Target spacing Δx; the number of intervals per axis is rounded so the
        lattice fits the box exactly (the actual spacing per axis is returned
        implicitly by the coordinates).
    centred : bool
        False: vertices, boundary included (n+1 points per axis).  True: cell
        centres (n points per axis), each point standing for a cell of volume Δxⁿ,
        which is the particle placement of SPH.

    Returns
    -------
    ndarray, shape (N, dim)
    """
    lower, upper = _box_bounds(lower, upper)
    n = _counts(lower, upper, spacing)
    axes = []
    for lo, hi, k in zip(lower, upper, n):
        if centred:
            d = (hi - lo) / k
            axes.append(lo + d * (np.arange(k) + 0.5))
        else:
            axes.append(np.linspace(lo, hi, k + 1))
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def jittered_lattice(lower, upper, spacing, rng, *, amplitude=0.25, centred=True):
    """A lattice with every point moved uniformly by up to ``amplitude · Δx`` per axis.

    Parameters
    ----------
    rng : numpy.random.Generator or int
    amplitude : float
        Jitter in units of the spacing, 0 <= amplitude <= 0.5 (so points stay
        in their own cell and the set stays quasi-uniform).
    """
    amplitude = real_scalar(amplitude, "amplitude", finite=False)
    if not 0 <= amplitude <= 0.5:
        raise ValueError(f"amplitude must lie in [0, 0.5] (units of spacing), got {amplitude}")
    rng = as_rng(rng)
    pts = lattice(lower, upper, spacing, centred=centred)
    lower, upper = _box_bounds(lower, upper)
    d = (upper - lower) / _counts(lower, upper, spacing)
    pts = pts + rng.uniform(-amplitude, amplitude, size=pts.shape) * d
    return np.clip(pts, lower, upper)


def uniform_random(n, lower, upper, rng):
    """``n`` independent uniform points in the box (Monte Carlo placement)."""
    lower, upper = _box_bounds(lower, upper)
    n = _check_n(n)
    rng = as_rng(rng)
    return lower + (upper - lower) * rng.random((n, lower.size))


def _check_n(n):
    return integer(n, "n", lo=1, must="a positive integer number of points")


def _qmc(engine_cls, n, lower, upper, rng, scramble):
    lower, upper = _box_bounds(lower, upper)
    n = _check_n(n)
    rng = as_rng(rng)
    engine = engine_cls(d=lower.size, scramble=scramble, seed=rng)
    return qmc.scale(engine.random(n), lower, upper) if lower.size > 0 else engine.random(n)


def sobol(n, lower, upper, rng, *, scramble=True):
    """``n`` points of a (scrambled) Sobol sequence in the box (low discrepancy).

    Use a power of two for ``n`` to keep the balance properties of the sequence.
    """
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*balance properties.*")
        return _qmc(qmc.Sobol, n, lower, upper, rng, scramble)


def halton(n, lower, upper, rng, *, scramble=True):
    """``n`` points of a (scrambled) Halton sequence in the box (low discrepancy)."""
    return _qmc(qmc.Halton, n, lower, upper, rng, scramble)


def cloud(kind, lower, upper, spacing, rng=0, **kwargs):
    """Particles of a given kind with mean spacing ``spacing`` in the box.

    Parameters
    ----------
    kind : {"lattice", "jittered", "random", "sobol", "halton"}
    spacing : float
        Mean spacing Δx: the number of points is the box volume / Δxⁿ.

    Returns
    -------
    ndarray, shape (N, dim)
    """
    lower, upper = _box_bounds(lower, upper)
    if not isinstance(kind, str):
        raise TypeError(f"kind must be a str, one of {', '.join(CLOUD_KINDS)} (got {kind!r})")
    if kind == "lattice":
        return lattice(lower, upper, spacing, centred=True)
    if kind == "jittered":
        return jittered_lattice(lower, upper, spacing, rng, **kwargs)
    n = int(np.prod(_counts(lower, upper, spacing)))
    makers = {"random": uniform_random, "sobol": sobol, "halton": halton}
    if kind not in makers:
        raise ValueError(
            f"unknown kind {kind!r}; choose one of lattice, jittered, random, sobol, halton"
        )
    return makers[kind](n, lower, upper, rng, **kwargs)


@dataclass(frozen=True)
class NodeSet:
    """Nodes of a domain with boundary labels and outward normals.

    Attributes
    ----------
    points : ndarray, shape (N, dim)
    labels : ndarray of str, shape (N,)
        ``"interior"`` or the name of the boundary piece the node lies on.
    normals : ndarray, shape (N, dim)
        Outward unit normal at boundary nodes; zeros at interior nodes.  At a
        corner the normal is the normalised sum of the two sides' normals.
    spacing : float
        The nominal node spacing Δx.
    """

    points: np.ndarray
    labels: np.ndarray
    normals: np.ndarray
    spacing: float

    def __post_init__(self):
        points = real_array(self.points, "points")
        if points.ndim != 2 or points.shape[1] not in (1, 2, 3):
            raise ValueError(f"points must have shape (N, dim) with dim 1-3, got {points.shape}")
        n, dim = points.shape
        normals = real_array(self.normals, "normals")
        labels = np.asarray(self.labels)
        if labels.shape != (n,) or labels.dtype.kind not in "UO":
            raise ValueError(
                f"labels must be strings of shape ({n},) for points {points.shape}, "
                f"got {labels.dtype} of shape {labels.shape}"
            )
        if normals.shape != (n, dim):
            raise ValueError(
                f"normals must have shape ({n}, {dim}) like points, got {normals.shape}"
            )
        spacing = real_scalar(self.spacing, "spacing", positive=True)
        for name, value in (
            ("points", points),
            ("labels", labels.astype(str)),
            ("normals", normals),
            ("spacing", spacing),
        ):
            object.__setattr__(self, name, value)

    def __len__(self):
        return len(self.points)

    @property
    def dim(self):
        return self.points.shape[1]

    @property
    def interior(self):
        """Boolean mask of interior nodes, shape (N,)."""
        return self.labels == "interior"

    @property
    def boundary(self):
        """Boolean mask of boundary nodes, shape (N,)."""
        return ~self.interior

    def on(self, *names):
        """Boolean mask of nodes whose label is one of ``names``."""
        unknown = set(names) - set(np.unique(self.labels))
        if unknown:
            raise ValueError(f"no nodes labelled {sorted(unknown)}; labels are {self.names}")
        return np.isin(self.labels, names)

    @property
    def names(self):
        """Sorted list of the labels present."""
        return sorted(set(self.labels.tolist()))


def box(lower, upper, spacing, *, interior="lattice", rng=0, names=None, jitter=0.25):
    """Nodes of a 2D rectangle with labelled boundary nodes and outward normals.

    Parameters
    ----------
    lower, upper : sequence of 2 floats
    spacing : float
        Node spacing Δx on the boundary and (on average) inside.
    interior : {"lattice", "jittered", "random", "sobol", "halton"}
        Placement of the interior nodes.  Scattered interiors keep a margin of
        Δx/2 from the boundary so that no interior node crowds a boundary node.
    rng : numpy.random.Generator or int
        Used by the scattered placements.
    names : dict, optional
        Labels of the sides, default ``{"left", "right", "bottom", "top"}`` keyed
        by the same names; pass e.g. ``{"left": "inlet"}`` to rename.

    Returns
    -------
    NodeSet
        Corners are labelled like the side that comes first in the order
        bottom, right, top, left.
    """
    lower, upper = _box_bounds(lower, upper)
    if lower.size != 2:
        raise ValueError("box builds 2D node sets; lower and upper must have two coordinates")
    if not isinstance(interior, str) or interior not in CLOUD_KINDS:
        raise ValueError(f"interior must be one of {', '.join(CLOUD_KINDS)} (got {interior!r})")
    jitter = real_scalar(jitter, "jitter", finite=False)
    if interior == "jittered" and not 0 <= jitter <= 0.5:
        raise ValueError(f"jitter must lie in [0, 0.5] (units of spacing), got {jitter}")
    n = _counts(lower, upper, spacing)
    side = {"left": "left", "right": "right", "bottom": "bottom", "top": "top"}
    side.update(names or {})
    xs = np.linspace(lower[0], upper[0], n[0] + 1)
    ys = np.linspace(lower[1], upper[1], n[1] + 1)
    pts, labels, normals = [], [], []
    # bottom (with both corners), right, top (with both corners), left: each corner once
    # corners are the first and last lattice columns, decided by index: a coordinate test
    # (np.isclose at fixed tolerances) misfires on boxes that are tiny or far from the origin
    for k, x in enumerate(xs):
        pts.append((x, lower[1]))
        labels.append(side["bottom"])
        normals.append(_corner_normal(k, len(xs), -1.0))
    for y in ys[1:-1]:
        pts.append((upper[0], y))
        labels.append(side["right"])
        normals.append((1.0, 0.0))
    for k, x in enumerate(xs):
        pts.append((x, upper[1]))
        labels.append(side["top"])
        normals.append(_corner_normal(k, len(xs), 1.0))
    for y in ys[1:-1]:
        pts.append((lower[0], y))
        labels.append(side["left"])
        normals.append((-1.0, 0.0))
    bpts = np.array(pts)
    if interior == "lattice":
        g = np.meshgrid(xs[1:-1], ys[1:-1], indexing="ij")
        ipts = np.stack([g[0].ravel(), g[1].ravel()], axis=1)
    else:
        # the inner box [lower + Δx/2, upper - Δx/2] holds (n-1) cells per axis whose
        # centres are the interior lattice nodes; scattered sets fill the same box
        margin = 0.5 * (upper - lower) / n
        extra = {"amplitude": jitter} if interior == "jittered" else {}
        ipts = cloud(interior, lower + margin, upper - margin, spacing, rng=rng, **extra)
    points = np.concatenate([bpts, ipts])
    labels = np.array(labels + ["interior"] * len(ipts))
    normals = np.concatenate([np.array(normals), np.zeros_like(ipts)])
    return NodeSet(points, labels, normals, float(spacing))


def _corner_normal(k, count, ny):
    """Normal of node ``k`` of ``count`` along the bottom (ny = −1) or top (ny = +1) side."""
    nx = -1.0 if k == 0 else (1.0 if k == count - 1 else 0.0)
    v = np.array([nx, ny])
    return tuple(v / np.linalg.norm(v))


def mirror_particles(points, lower, upper, width, *, axes=None):
    """Ghost (mirror) particles across the faces of a box.

    Every particle closer than ``width`` to a face is reflected across it; a
    particle near a corner is reflected across both faces (and the corner), so
    the ghosts fill a layer of thickness ``width`` all around the box.

    Parameters
    ----------
    points : array_like, shape (N, dim)
        Particles inside the box [lower, upper].
    lower, upper : sequence of float, length dim
    width : float
        Thickness of the ghost layer (use the kernel support, e.g. 2h for the
        cubic spline).
    axes : sequence of int, optional
        Mirror only across the faces normal to these axes (default: all).

    Returns
    -------
    ghosts : ndarray, shape (G, dim)
        Ghost positions.
    source : ndarray of int, shape (G,)
        Index of the particle each ghost mirrors.
    flip : ndarray, shape (G, dim)
        −1 on the axes across which the ghost was reflected, +1 elsewhere: multiply
        a vector field (velocity) of the source by ``flip`` for a free-slip,
        no-penetration wall; a scalar field is copied as it is.
    """
    pts = real_array(points, "points")
    lower, upper = _box_bounds(lower, upper)
    if pts.ndim != 2 or pts.shape[1] != lower.size:
        raise ValueError(f"points must have shape (N, {lower.size}), got {pts.shape}")
    width = real_scalar(width, "width", finite=False)
    if not np.isfinite(width) or width <= 0:
        raise ValueError(f"width must be positive and finite (got {width})")
    axes = range(lower.size) if axes is None else axes
    pos, src, flip = pts, np.arange(len(pts)), np.ones_like(pts)
    for ax in axes:
        new_pos, new_src, new_flip = [], [], []
        for face in (lower[ax], upper[ax]):
            near = np.abs(pos[:, ax] - face) < width
            p = pos[near].copy()
            p[:, ax] = 2.0 * face - p[:, ax]
            f = flip[near].copy()
            f[:, ax] *= -1.0
            new_pos.append(p)
            new_src.append(src[near])
            new_flip.append(f)
        pos = np.concatenate([pos, *new_pos])
        src = np.concatenate([src, *new_src])
        flip = np.concatenate([flip, *new_flip])
    n = len(pts)
    return pos[n:], src[n:], flip[n:]


def disk_boundary(center, radius, spacing, *, fluid="outside"):
    """Equally spaced nodes on a circle, with the normal pointing out of the domain.

    Parameters
    ----------
    center : sequence of 2 floats
    radius : float
    spacing : float
        Target arc length between neighbouring nodes; the count is the multiple of
        four nearest to 2π radius / spacing (at least 8), so the circle closes exactly
        and the nodes are symmetric under reflection in both axes through the
        centre (the first node is at angle 0).
    fluid : {"outside", "inside"}
        Which side of the circle is the domain.  ``"outside"`` (a hole, e.g. the
        obstacle of eq. 17): the outward normal of the domain points *into* the
        disk, n = −(x − c)/radius.  ``"inside"`` (a disk-shaped domain):
        n = +(x − c)/radius.

    Returns
    -------
    points, normals : ndarray, shape (M, 2)
    """
    center, radius, spacing = _check_disk(center, radius, spacing)
    if fluid not in ("outside", "inside"):
        raise ValueError(f"fluid must be 'outside' (a hole) or 'inside' (a disk), got {fluid!r}")
    m = max(8, 4 * int(np.rint(0.5 * np.pi * radius / spacing)))
    theta = 2.0 * np.pi * np.arange(m) / m
    radial = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    sign = -1.0 if fluid == "outside" else 1.0
    return center + radius * radial, sign * radial


def box_minus_disk(
    lower,
    upper,
    center,
    radius,
    spacing,
    *,
    interior="lattice",
    rng=0,
    names=None,
    jitter=0.25,
    clearance=0.5,
):
    """Nodes of a rectangle with a circular hole, labelled, with outward normals.

    The domain is Ω = [lower, upper] minus the open disk |x − center| < radius,
    e.g. the duct with an obstacle of eq. (17): ``box_minus_disk((-3, -1), (3, 1),
    (0, 0), 0.5, dx)``.

    Construction: the nodes of :func:`box` (outer boundary and interior, with
    the same ``interior`` placement), minus every interior node closer than
    ``radius + clearance · spacing`` to the centre (inside the disk, or so close
    to the circle that it would crowd the circle's nodes), plus
    :func:`disk_boundary` nodes on the circle with arc spacing ≈ ``spacing``.

    Parameters
    ----------
    lower, upper : sequence of 2 floats
        Corners of the box.
    center : sequence of 2 floats
        Centre of the hole.
    radius : float
        Radius of the hole; the closed disk must lie strictly inside the box, at
        least one spacing from its sides.
    spacing : float
        Node spacing Δx (outer boundary, circle, and on average inside).
    interior : {"lattice", "jittered", "random", "sobol", "halton"}
        Placement of the interior nodes (as in :func:`box`).
    rng : numpy.random.Generator or int
        Used by the scattered placements.
    names : dict, optional
        Renames the pieces: keys ``"left", "right", "bottom", "top", "obstacle"``.
    jitter : float
        Jitter amplitude in units of Δx for ``interior="jittered"``.
    clearance : float
        Interior nodes closer than ``clearance · spacing`` to the circle are
        removed (default 0.5).

    Returns
    -------
    NodeSet
        Labels ``"left", "right", "bottom", "top"`` on the box sides (corners as in
        :func:`box`), ``"obstacle"`` on the circle, ``"interior"`` elsewhere.  The
        normals point out of the domain: on the obstacle that is *into* the disk,
        n = −(x − center)/radius.
    """
    lower, upper = _box_bounds(lower, upper)
    if lower.size != 2:
        raise ValueError("box_minus_disk builds 2D node sets; lower and upper need two coordinates")
    center, radius, spacing = _check_disk(center, radius, spacing)
    gap = min(np.min(center - lower), np.min(upper - center)) - radius
    if gap < spacing:
        raise ValueError(
            f"the disk (center {center.tolist()}, radius {radius}) must lie inside the box at "
            f"least one spacing ({spacing}) from its sides (gap {gap:.3g}); move or shrink it"
        )
    clearance = real_scalar(clearance, "clearance", finite=False)
    if not 0 <= clearance < 2:
        raise ValueError(f"clearance must lie in [0, 2) (units of spacing), got {clearance}")
    side = {"obstacle": "obstacle"}
    side.update(names or {})
    box_names = {k: v for k, v in side.items() if k != "obstacle"}
    outer = box(lower, upper, spacing, interior=interior, rng=rng, names=box_names, jitter=jitter)
    dist = np.linalg.norm(outer.points - center, axis=1)
    keep = outer.boundary | (dist >= radius + clearance * spacing)
    cpts, cnrm = disk_boundary(center, radius, spacing, fluid="outside")
    points = np.concatenate([outer.points[keep], cpts])
    labels = np.concatenate([outer.labels[keep], np.full(len(cpts), side["obstacle"])])
    normals = np.concatenate([outer.normals[keep], cnrm])
    return NodeSet(points, labels.astype(str), normals, spacing)


def _check_disk(center, radius, spacing):
    center = real_array(center, "center", finite=False)
    if center.shape != (2,) or not np.all(np.isfinite(center)):
        raise ValueError(f"center must be two finite coordinates (got {center!r})")
    radius = real_scalar(radius, "radius", finite=False)
    spacing = real_scalar(spacing, "spacing", finite=False)
    if not np.isfinite(radius) or radius <= 0:
        raise ValueError(f"radius must be positive and finite (got {radius})")
    if not np.isfinite(spacing) or spacing <= 0:
        raise ValueError(f"spacing must be positive and finite (got {spacing})")
    return center, radius, spacing


def _bounding_box(points):
    """The smallest and largest coordinate of each axis, ``(lo, hi)``, each shape (dim,).

    ``points.min(axis=0)`` on an (N, dim) array reduces with an inner loop of length dim,
    about ten times slower than one reduction per column (1.9 ms against 0.14 ms at 10⁵
    points in 2D); the k nearest query of the support rule and ``spatial_order`` use it.

    Parameters
    ----------
    points : ndarray, shape (N, dim), N ≥ 1
    """
    columns = range(points.shape[1])
    lo = np.array([points[:, d].min() for d in columns], dtype=float)
    hi = np.array([points[:, d].max() for d in columns], dtype=float)
    return lo, hi


def spatial_order(points, cell):
    """A permutation that sorts points cell by cell on a grid of side ``cell``.

    Operators assembled on sorted nodes touch memory in order: second-order MLS
    assembly on random points in 2D ran 1.45× faster on 3·10⁵ points and 1.65× faster
    on 10⁶ after ``points = points[spatial_order(points, rho)]``.  Opt-in: reordering
    changes the node numbering of every result.

    Parameters
    ----------
    points : array_like, shape (N, dim)
    cell : float
        Side of the sorting cells, e.g. the support radius.

    Returns
    -------
    ndarray of int, shape (N,)
        ``points[perm]`` is sorted by cell (last coordinate slowest), ties kept in order.
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or not np.all(np.isfinite(pts)):
        raise ValueError(f"points must be a finite array of shape (N, dim), got shape {pts.shape}")
    cell = float(cell)
    if not np.isfinite(cell) or cell <= 0:
        raise ValueError(f"cell must be positive and finite (got {cell})")
    lo = _bounding_box(pts)[0] if len(pts) else 0.0
    idx = np.floor((pts - lo) / cell).astype(np.int64)
    # one reduction per column (see _bounding_box)
    sizes = np.array([idx[:, d].max(initial=0) for d in range(pts.shape[1])], np.int64) + 1
    if np.prod(sizes.astype(float)) >= 2.0**62:  # one combined key would overflow
        return np.lexsort(idx.T)
    key = np.zeros(len(pts), dtype=np.int64)
    for d in range(pts.shape[1] - 1, -1, -1):  # the last coordinate most significant
        key = key * sizes[d] + idx[:, d]
    return np.argsort(key, kind="stable")  # the permutation of lexsort, one sort


def graded_box_minus_disk(
    lower,
    upper,
    center,
    radius,
    spacing_near,
    spacing_far,
    *,
    fine_radius=None,
    coarse_radius=None,
    names=None,
):
    """Nodes of a rectangle with a circular hole, fine around the hole and coarse far from it.

    The node spacing is a function of the distance d from the centre of the hole:

        Δx(d) = spacing_near                        for d ≤ fine_radius,
        Δx(d) = linear from spacing_near to spacing_far on fine_radius ≤ d ≤ coarse_radius,
        Δx(d) = spacing_far                         beyond.

    Around the hole the nodes lie on concentric circles r_0 = radius, r_{k+1} = r_k + Δx(r_k),
    each with the multiple of four of nodes nearest to 2π r_k / Δx(r_k), every other circle
    turned by half a step, laid while they stay Δx inside the box.  Elsewhere they lie on
    columns x_{c+1} = x_c + Δx(|x_c − center_x|) from the centre to both ends (the last
    column on the side, positions stretched to fit), each with equally spaced nodes from the
    bottom to the top side, every other column shifted by half a step; column nodes closer
    to the centre than the last circle plus half its spacing are left out.  No mesh is
    built: the result is a node cloud with one spacing per node, from which per-node
    supports follow (ρ_I = c Δx_I).

    Parameters
    ----------
    lower, upper : sequence of 2 floats
        Corners of the box.
    center : sequence of 2 floats
    radius : float
        The hole; it must lie inside the box at least ``spacing_near`` from its sides.
    spacing_near, spacing_far : float
        Δx near the hole and far from it, 0 < spacing_near ≤ spacing_far.
    fine_radius, coarse_radius : float, optional
        Distances from the centre where the grading starts and ends, radius ≤ fine_radius ≤
        coarse_radius; default: the distance from the centre to the nearest side, and twice it.
    names : dict, optional
        As in :func:`box_minus_disk`.

    Returns
    -------
    nodes : NodeSet
        Labels and outward normals as in :func:`box_minus_disk` (corners as in :func:`box`);
        ``spacing`` is ``spacing_near`` (the finest).
    local_spacing : ndarray, shape (N,)
        Δx_I of every node.
    """
    lower, upper = _box_bounds(lower, upper)
    if lower.size != 2:
        raise ValueError(
            "graded_box_minus_disk builds 2D node sets; lower and upper need two coordinates"
        )
    spacing_near = real_scalar(spacing_near, "spacing_near", positive=True)
    center, radius, spacing_near = _check_disk(center, radius, spacing_near)
    spacing_far = real_scalar(spacing_far, "spacing_far", positive=True)
    if not spacing_far >= spacing_near:
        raise ValueError(
            f"spacing_far must be finite and at least spacing_near "
            f"({spacing_near}); got {spacing_far!r}"
        )
    wall = min(np.min(center - lower), np.min(upper - center))
    if wall - radius < spacing_near:
        raise ValueError(
            f"the disk (center {center.tolist()}, radius {radius}) must lie inside the box at "
            f"least spacing_near ({spacing_near}) from its sides; move or shrink it"
        )
    fine = wall if fine_radius is None else real_scalar(fine_radius, "fine_radius")
    coarse = 2.0 * wall if coarse_radius is None else real_scalar(coarse_radius, "coarse_radius")
    if not radius <= fine <= coarse:
        raise ValueError(
            f"need radius ({radius}) <= fine_radius <= coarse_radius < inf; got "
            f"fine_radius={fine!r}, coarse_radius={coarse!r}"
        )

    def local(d):
        """Δx at distance d from the centre (a float: it is called in loops)."""
        t = min(max((d - fine) / max(coarse - fine, 1e-300), 0.0), 1.0)
        return spacing_near + (spacing_far - spacing_near) * t

    side = {
        "bottom": "bottom",
        "right": "right",
        "top": "top",
        "left": "left",
        "obstacle": "obstacle",
    }
    side.update(names or {})
    rings, ring_dx = [], []
    r, k = radius, 0
    while True:
        dx = local(r)
        if rings and r > radius + (wall - radius) - dx:
            break
        m = max(8, 4 * int(np.rint(0.5 * np.pi * r / dx)))
        theta = 2.0 * np.pi * (np.arange(m) + 0.5 * (k % 2)) / m
        rings.append(center + r * np.stack([np.cos(theta), np.sin(theta)], axis=1))
        ring_dx.append(np.full(m, dx))
        r_last, dx_last = r, dx
        r, k = r + dx, k + 1
    columns = []
    for end in (lower[0], upper[0]):
        xs = [0.0]
        while xs[-1] < abs(end - center[0]):
            xs.append(xs[-1] + local(xs[-1]))
        xs = np.array(xs[1:]) * abs(end - center[0]) / xs[-1]
        columns.append(center[0] + np.sign(end - center[0]) * xs)
    x_cols = np.concatenate([columns[0][::-1], [center[0]], columns[1]])
    pts, labels, normals, dxs = _graded_columns(
        x_cols, lower, upper, center, np.array([local(abs(x - center[0])) for x in x_cols]), side
    )
    # column nodes that would crowd the last ring are left out (boundary nodes never)
    keep = (labels != "interior") | (
        np.linalg.norm(pts - center, axis=1) > r_last + 0.5 * np.maximum(dx_last, dxs)
    )
    pts, labels, normals, dxs = [pts[keep]], [labels[keep]], [normals[keep]], [dxs[keep]]
    circle = rings[0]
    points = np.concatenate(pts + rings)
    labels = np.concatenate(
        labels
        + [
            np.full(len(circle), side["obstacle"], dtype=object),
            np.full(len(points) - len(circle) - sum(len(q) for q in pts), "interior", dtype=object),
        ]
    )
    normals = np.concatenate(
        normals
        + [
            -(circle - center) / radius,
            np.zeros((len(points) - len(circle) - sum(len(q) for q in pts), 2)),
        ]
    )
    local_spacing = np.concatenate(dxs + ring_dx)
    return NodeSet(points, labels.astype(str), normals, spacing_near), local_spacing


def _graded_columns(x_cols, lower, upper, center, col_dx, side):
    """The column nodes of ``graded_box_minus_disk``: points, labels, normals, Δx (all columns).

    Column c at x_cols[c] with spacing col_dx[c] holds n_c = max(2, ⌈height/Δx⌉) intervals:
    y_k = lower + height (k + s_c)/n_c, s_c = ½ on odd columns, the nodes strictly inside
    plus one node on the bottom and one on the top side, bottom to top.
    """
    n_cols = len(x_cols)
    height = upper[1] - lower[1]
    n = np.maximum(2, np.ceil(height / col_dx).astype(int))
    col = np.repeat(np.arange(n_cols), n + 1)
    k = np.arange(len(col)) - np.repeat(np.concatenate([[0], np.cumsum(n + 1)[:-1]]), n + 1)
    y = lower[1] + height * (k + np.where(col % 2 == 1, 0.5, 0.0)) / n[col]
    inside = (y > lower[1]) & (y < upper[1])
    col, y, k = col[inside], y[inside], k[inside] + 1
    # one bottom (slot 0) and one top node (slot n_c + 2) per column, then sort into columns
    ends = np.arange(n_cols)
    col = np.concatenate([ends, col, ends])
    y = np.concatenate([np.full(n_cols, lower[1]), y, np.full(n_cols, upper[1])])
    slot = np.concatenate([np.zeros(n_cols, dtype=int), k, n + 2])
    order = np.lexsort((slot, col))
    col, y, slot = col[order], y[order], slot[order]
    bottom, top = slot == 0, slot == n[col] + 2
    labels = np.full(len(col), "interior", dtype=object)
    labels[col == 0] = side["left"]
    labels[col == n_cols - 1] = side["right"]
    labels[bottom], labels[top] = side["bottom"], side["top"]
    normals = np.zeros((len(col), 2))
    normals[col == 0, 0], normals[col == n_cols - 1, 0] = -1.0, 1.0
    for mask, ny in ((bottom, -1.0), (top, 1.0)):  # one node per column: a short loop
        normals[mask] = [_corner_normal(c, n_cols, ny) for c in col[mask]]
    return np.stack([x_cols[col], y], axis=1), labels, normals, col_dx[col]
