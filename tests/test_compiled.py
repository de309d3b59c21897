"""The optional compiled kernels (``meshfree_lab.compiled``) against the NumPy reference.

The search must return exactly the reference's pairs, displacements and distances (the same
floating-point operations in the same order); the MLS operators must agree to a few units of
round-off, refuse the same points, and report the same conditioning.  Skipped without Numba.
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from meshfree_lab import compiled, kernels, mls
from meshfree_lab.neighbors import find_pairs

needs_numba = pytest.mark.skipif(not compiled.available(), reason="numba is not installed")


def _both(fn, *args, **kwargs):
    """(compiled result, NumPy result) of one call."""
    old = compiled.set_enabled(True)
    try:
        fast = fn(*args, **kwargs)
        compiled.set_enabled(False)
        ref = fn(*args, **kwargs)
    finally:
        compiled.set_enabled(old)
    return fast, ref


def _same_pairs(a, b):
    assert (a.n_eval, a.n_nodes) == (b.n_eval, b.n_nodes)
    for name in ("i", "j", "dx", "r"):
        got, want = getattr(a, name), getattr(b, name)
        assert got.shape == want.shape, name
        assert np.array_equal(got, want), f"{name} differs"
        assert got.dtype == want.dtype, name


def test_switch_sizes_and_refusal(monkeypatch):
    old = compiled.set_enabled(False)
    try:
        assert not compiled.enabled() and not compiled.use_for(points=10**9)
        compiled.set_enabled(True)
        assert compiled.use_for(points=1) == compiled.available()
        compiled.set_enabled(None)
        monkeypatch.setenv("MESHFREE_LAB_COMPILED", "0")
        assert not compiled.enabled() and not compiled.use_for(pairs=10**9)
        monkeypatch.setenv("MESHFREE_LAB_COMPILED", "1")
        assert compiled.use_for() == compiled.available()
        monkeypatch.delenv("MESHFREE_LAB_COMPILED")
        # by default: small inputs stay on NumPy (loading Numba would cost more than it saves)
        assert not compiled.use_for(points=compiled.MIN_POINTS - 1, pairs=compiled.MIN_PAIRS - 1)
        assert compiled.use_for(points=compiled.MIN_POINTS) == compiled.available()
        assert compiled.use_for(pairs=compiled.MIN_PAIRS) == compiled.available()
        with pytest.raises(TypeError, match="flag must be True, False or None"):
            compiled.set_enabled("yes")
    finally:
        compiled.set_enabled(old)


def _cloud(n, dim, seed):
    return np.random.default_rng(seed).random((n, dim))


@needs_numba
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("mode", ["scalar", "scatter", "gather", "other points"])
def test_search_returns_the_reference_pairs_exactly(dim, mode):
    x = _cloud(400, dim, dim)
    spacing = 400 ** (-1 / dim)
    radius = 2.5 * spacing * (1 + np.random.default_rng(7).random(400))
    if mode == "scalar":
        fast, ref = _both(find_pairs, x, x, 2.5 * spacing)
    elif mode == "scatter":
        fast, ref = _both(find_pairs, x, x, radius)
    elif mode == "gather":
        fast, ref = _both(find_pairs, x, x, None, eval_radius=radius)
    else:
        y = _cloud(150, dim, 10 + dim) * 1.2 - 0.1  # some points outside the nodes' box
        fast, ref = _both(find_pairs, y, x, radius)
    assert len(ref) > 400
    _same_pairs(fast, ref)


@needs_numba
def test_search_on_a_lattice_with_points_on_the_rims():
    """Lattice points lie exactly on cell faces and at exactly the radius (excluded: strict)."""
    g = np.arange(12) * 0.1
    x = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    for radius in (0.1, 0.2, 0.15, np.sqrt(0.02)):
        fast, ref = _both(find_pairs, x, x, radius)
        _same_pairs(fast, ref)
        assert not np.any(fast.r >= radius)


@needs_numba
def test_search_declines_where_a_cell_list_would_be_slow_and_stays_exact():
    from meshfree_lab.compiled._search import MAX_RADIUS_SPREAD, radius_pairs

    x = _cloud(300, 2, 3)
    spread = np.full(300, 0.05)
    spread[0] = 0.05 * 2 * MAX_RADIUS_SPREAD
    assert radius_pairs(x, x, spread, False) is None
    _same_pairs(*_both(find_pairs, x, x, spread))
    far = np.vstack([x, [[1e6, 1e6]]])  # one outlier: the cells would have to grow
    assert radius_pairs(far, far, np.full(301, 0.05), False) is None
    _same_pairs(*_both(find_pairs, far, far, 0.05))


@needs_numba
@given(
    n=st.integers(1, 60),
    m=st.integers(1, 40),
    dim=st.integers(1, 3),
    seed=st.integers(0, 2**16),
    scale=st.sampled_from([1e-6, 1.0, 1e4]),
    gather=st.booleans(),
)
def test_search_matches_the_reference_on_random_clouds(n, m, dim, seed, scale, gather):
    rng = np.random.default_rng(seed)
    nodes = scale * rng.random((n, dim))
    points = scale * (rng.random((m, dim)) * 1.4 - 0.2)
    radius = scale * (0.05 + 0.6 * rng.random(m if gather else n))
    if gather:
        fast, ref = _both(find_pairs, points, nodes, None, eval_radius=radius)
    else:
        fast, ref = _both(find_pairs, points, nodes, radius)
    _same_pairs(fast, ref)


ALPHAS_2D = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))


@needs_numba
@pytest.mark.parametrize(
    "dim,order", [(1, 0), (1, 1), (1, 3), (2, 0), (2, 1), (2, 2), (2, 3), (3, 2)]
)
def test_mls_operators_agree_with_the_reference_to_round_off(dim, order):
    x = _cloud(500, dim, 20 + dim)
    rho = mls.knn_support(x, order)
    alphas = [a for a in mls.multi_indices(dim, order)]
    (fast, info_f), (ref, info_r) = _both(
        mls.shape_functions, x, x, rho, order, derivatives=alphas, return_info=True
    )
    for a in alphas:
        scale = abs(ref[a]).max()
        assert abs(fast[a] - ref[a]).max() <= 1e-13 * scale, a
        assert np.array_equal(fast[a].indices, ref[a].indices)
    np.testing.assert_allclose(info_f["lsq_cond"], info_r["lsq_cond"], rtol=1e-10)


@needs_numba
def test_mls_compiled_refuses_the_same_point_with_the_same_message():
    x = _cloud(60, 2, 4)
    x[:12] = np.c_[np.linspace(0.4, 0.6, 12), np.full(12, 0.5)]  # a collinear cluster
    rho = np.full(60, 0.09)
    messages = []
    for flag in (True, False):
        old = compiled.set_enabled(flag)
        try:
            with pytest.raises(ValueError) as err:
                mls.shape_functions(x[:12], x, rho, 2)
            messages.append(str(err.value))
        finally:
            compiled.set_enabled(old)
    assert messages[0] == messages[1]
    assert "ill-conditioned" in messages[0]


def test_the_library_runs_without_numba():
    """With Numba unimportable the NumPy reference runs, and ``enabled()`` says so."""
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['numba'] = None\n"
        "import importlib.util, numpy as np\n"
        "importlib.util.find_spec = (lambda f: lambda name, *a: None if name == 'numba' "
        "else f(name, *a))(importlib.util.find_spec)\n"
        "from meshfree_lab import compiled, mls\n"
        "assert not compiled.available() and not compiled.enabled()\n"
        "x = np.random.default_rng(0).random((200, 2))\n"
        "ops = mls.shape_functions(x, x, mls.knn_support(x), 2)\n"
        "u = 1 + x[:, 0] ** 2\n"
        "assert abs(ops[(2, 0)] @ u - 2).max() < 1e-8\n"
        "assert 'numba' not in sys.modules or sys.modules['numba'] is None\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@needs_numba
def test_search_with_long_rows_in_shuffled_order():
    """Hundreds of neighbours per point, nodes in random order: rows sorted by node index."""
    rng = np.random.default_rng(2)
    x = rng.permutation(np.linspace(0.0, 1.0, 3000))[:, None]
    fast, ref = _both(find_pairs, x, x, 0.1)
    assert fast.counts().max() > 500
    _same_pairs(fast, ref)


# --- the support rule's k nearest search (compiled._knn) ---------------------------------------
def _lattice(n, dim):
    g = np.linspace(0.0, 1.0, n)
    return np.stack(np.meshgrid(*[g] * dim), -1).reshape(-1, dim)


@needs_numba
@pytest.mark.parametrize(
    "layout", ["random 1D", "random 2D", "random 3D", "lattice 2D", "lattice 3D", "line in 2D"]
)
def test_knn_support_compiled_equals_the_tree_rule(layout):
    """The cell-list k nearest search gives the k-d tree path's radii (ties included), with and
    without separate evaluation points; it ran (did not hand over to the tree)."""
    from meshfree_lab.compiled._knn import knn_reach

    rng = np.random.default_rng(5)
    nodes = {
        "random 1D": rng.random((300, 1)),
        "random 2D": rng.random((700, 2)),
        "random 3D": rng.random((500, 3)),
        "lattice 2D": _lattice(25, 2),
        "lattice 3D": _lattice(8, 3),
        "line in 2D": np.c_[rng.random(80), np.zeros(80)],
    }[layout]
    dim = nodes.shape[1]
    x_eval = rng.random((120, dim)) * 1.1 - 0.05  # a few just outside the nodes' box
    if layout == "line in 2D":
        x_eval[:, 1] *= 0.01  # near the line (far from it, the tree takes over)
    for x in (None, x_eval):
        for k in (4, 7, 12):
            assert knn_reach(nodes, x, k) is not None
            fast, ref = _both(mls.knn_support, nodes, 1, x_eval=x, neighbours=k)
            np.testing.assert_allclose(fast, ref, rtol=4e-16, atol=0)


@needs_numba
def test_knn_support_hands_over_to_the_tree_and_agrees():
    """Crowded cells (a tight cluster) and evaluation points far outside the nodes' box send
    the search to the tree; the radii are the same either way."""
    from meshfree_lab.compiled._knn import knn_reach

    rng = np.random.default_rng(8)
    clustered = np.vstack([rng.random((200, 2)), 0.5 + 1e-6 * rng.random((300, 2))])
    far = np.array([[5.0, 5.0]])
    nodes = rng.random((200, 2))
    assert knn_reach(clustered, None, 7) is None
    assert knn_reach(nodes, far, 7) is None
    for args in ((clustered, None), (nodes, far)):
        fast, ref = _both(mls.knn_support, args[0], 2, x_eval=args[1])
        np.testing.assert_array_equal(fast, ref)


# --- the one-pass build of the fast operators (compiled._build) --------------------------------
def _fused_and_reference(x_eval, nodes, rho, order, window=None, weights=None, alphas=None):
    dim = nodes.shape[1]
    alphas = alphas or list(mls.multi_indices(dim, order))
    inputs = mls._inputs(x_eval, nodes, rho, order, window, weights)
    old = compiled.set_enabled(True)
    try:
        fused = mls._compiled_build(inputs, alphas, mls.COND_MAX)
    finally:
        compiled.set_enabled(old)
    old = compiled.set_enabled(False)
    try:
        ref = mls.shape_functions(x_eval, nodes, rho, order, window, alphas, node_weights=weights)
    finally:
        compiled.set_enabled(old)
    return fused, ref, alphas


def _same_operators(fused, ref, alphas, rtol=1e-13):
    assert fused is not None, "the one-pass build declined"
    for a in alphas:
        assert fused[a].shape == ref[a].shape
        assert np.array_equal(fused[a].indptr, ref[a].indptr), a
        assert np.array_equal(fused[a].indices, ref[a].indices), a
        scale = abs(ref[a]).max()
        assert abs(fused[a] - ref[a]).max() <= rtol * scale, a


@needs_numba
@pytest.mark.parametrize(
    "dim,order", [(1, 0), (1, 1), (1, 3), (2, 0), (2, 1), (2, 2), (2, 3), (3, 2)]
)
@pytest.mark.parametrize("radii", ["per node", "uniform"])
def test_one_pass_build_equals_the_reference(dim, order, radii):
    x = _cloud(600, dim, 30 + dim)
    rho = mls.knn_support(x, order)
    if radii == "uniform":
        rho = float(rho.max())
    fused, ref, alphas = _fused_and_reference(x, x, rho, order)
    _same_operators(fused, ref, alphas)


@needs_numba
@pytest.mark.parametrize(
    "window", [kernels.KimKimWindow(2, j=3), kernels.KimKimWindow(2, j=6), kernels.WendlandC2(2)]
)
def test_one_pass_build_with_other_windows_weights_and_points(window):
    """Other windows it evaluates, node weights, and evaluation points that are not the nodes
    (some outside the nodes' box)."""
    rng = np.random.default_rng(12)
    nodes = rng.random((500, 2))
    x_eval = rng.random((200, 2)) * 1.2 - 0.1
    rho = mls.knn_support(nodes, 2, x_eval=x_eval)
    weights = 0.5 + rng.random(500)
    fused, ref, alphas = _fused_and_reference(x_eval, nodes, rho, 2, window, weights)
    _same_operators(fused, ref, alphas)


@needs_numba
def test_one_pass_build_long_rows_and_declines():
    """Rows longer than the insertion sort's limit (merge sort), and the hand-over: a window it
    cannot evaluate, and radii spread too far for a cell list, leave it to the NumPy path."""
    x = np.random.default_rng(3).permutation(np.linspace(0.0, 1.0, 2000))[:, None]
    fused, ref, alphas = _fused_and_reference(x, x, 0.05, 2)
    assert ref[(0,)].getnnz(axis=1).max() > 150
    _same_operators(fused, ref, alphas)
    y = _cloud(300, 2, 1)
    rho = mls.knn_support(y, 2)
    gauss = kernels.Gaussian(2)
    assert mls._compiled_build(mls._inputs(y, y, rho, 2, gauss), [(0, 0)], mls.COND_MAX) is None
    spread = rho.copy()
    spread[0] *= 50.0
    inputs = mls._inputs(y, y, spread, 2, None)
    assert mls._compiled_build(inputs, [(0, 0)], mls.COND_MAX) is None
    for window, radii in ((gauss, 3 * rho), (None, spread)):
        fast, slow = _both(mls.shape_functions, y, y, radii, 2, window)
        for a in fast:
            assert abs(fast[a] - slow[a]).max() <= 1e-13 * abs(slow[a]).max()


@needs_numba
def test_one_pass_build_refuses_too_few_neighbours_like_the_reference():
    x = _cloud(200, 2, 9)
    messages = []
    for flag in (True, False):
        old = compiled.set_enabled(flag)
        try:
            with pytest.raises(ValueError, match="neighbour") as err:
                mls.shape_functions(x, x, 0.03, 2)
            messages.append(str(err.value))
        finally:
            compiled.set_enabled(old)
    assert messages[0] == messages[1]


@needs_numba
@pytest.mark.parametrize("dim", [2, 3])
def test_one_pass_build_on_lattice_rims(dim):
    """Supports that end exactly on lattice nodes: the one-pass build keeps the pairs the NumPy
    search keeps (its distances are formed without fused multiply-adds, like the search's)."""
    g = np.linspace(0.0, 1.0, 11 if dim == 2 else 6)
    x = np.stack(np.meshgrid(*[g] * dim), -1).reshape(-1, dim)
    spacing = g[1] - g[0]
    radii = (np.sqrt(5.0), 3.0, np.sqrt(10.0)) if dim == 2 else (3.0, np.sqrt(10.0), np.sqrt(11.0))
    for rho in np.array(radii) * spacing:
        fused, ref, alphas = _fused_and_reference(x, x, rho, 2)
        _same_operators(fused, ref, alphas)


BOUNDS_CHECKED_CALLS = """
import numpy as np
from meshfree_lab import compiled, kernels, mls
from meshfree_lab.neighbors import find_pairs
compiled.set_enabled(True)
rng = np.random.default_rng(0)
for dim in (1, 2, 3):
    x = rng.random((200, dim))
    y = rng.random((50, dim)) * 1.2 - 0.1
    find_pairs(x, x, 0.3)
    find_pairs(y, x, 0.2 + 0.2 * rng.random(200))
    find_pairs(y, x, None, eval_radius=0.2 + 0.2 * rng.random(50))
    # every basis size of each dimension (the loops' extents), the value alone: each number
    # of derivatives compiles the loops anew, and the indexing depends on k, not on it
    value = [(0,) * dim]
    for order in {1: (0, 1, 2, 3), 2: (0, 1, 2), 3: (0, 1, 2)}[dim]:
        rho = mls.knn_support(x, order, x_eval=y)
        mls.shape_functions(y, x, rho, order, derivatives=value)
        mls.shape_functions(x, x, mls.knn_support(x, order), order, derivatives=value)
        mls.shape_functions(y, x, rho, order, kernels.WendlandC2(dim), value,
                            node_weights=0.5 + rng.random(200), return_info=True)
mls.shape_functions(x[:, :2], x[:, :2], mls.knn_support(x[:, :2], 2), 2)  # all six α
"""


@needs_numba
def test_compiled_loops_stay_in_bounds(tmp_path):
    """The compiled loops index no array out of bounds (Numba does not check by default: a
    stray write corrupts memory silently): every loop recompiled with bounds checks, on each
    dimension, order, search mode and solve path."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path))
    done = subprocess.run(
        [sys.executable, "-c", BOUNDS_CHECKED_CALLS], env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-3000:]
