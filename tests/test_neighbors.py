"""Neighbour search against brute force on small random sets."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from meshfree_lab.neighbors import find_pairs


def _brute(xe, xn, R_node=None, R_eval=None):
    d = np.linalg.norm(xn[None, :, :] - xe[:, None, :], axis=2)  # small sets only
    lim = R_node[None, :] if R_node is not None else R_eval[:, None]
    i, j = np.nonzero(d < lim)
    return set(zip(i.tolist(), j.tolist()))


coords = st.floats(-1, 1, allow_nan=False, width=32)


@given(
    xe=arrays(float, st.tuples(st.integers(1, 25), st.just(2)), elements=coords),
    xn=arrays(float, st.tuples(st.integers(1, 25), st.just(2)), elements=coords),
    radius=st.floats(0.05, 1.5),
)
def test_scalar_radius_matches_brute_force(xe, xn, radius):
    p = find_pairs(xe, xn, radius)
    assert set(zip(p.i.tolist(), p.j.tolist())) == _brute(xe, xn, R_node=np.full(len(xn), radius))
    assert np.allclose(p.dx, xn[p.j] - xe[p.i])
    assert np.allclose(p.r, np.linalg.norm(p.dx, axis=1))
    assert np.all(np.diff(p.i) >= 0)


@given(
    xe=arrays(float, st.tuples(st.integers(1, 20), st.just(3)), elements=coords),
    xn=arrays(float, st.tuples(st.integers(1, 20), st.just(3)), elements=coords),
    seed=st.integers(0, 1000),
)
def test_per_node_and_per_eval_radius(xe, xn, seed):
    rng = np.random.default_rng(seed)
    Rn = rng.uniform(0.1, 1.2, len(xn))
    Re = rng.uniform(0.1, 1.2, len(xe))
    p = find_pairs(xe, xn, Rn)
    assert set(zip(p.i.tolist(), p.j.tolist())) == _brute(xe, xn, R_node=Rn)
    q = find_pairs(xe, xn, None, eval_radius=Re)
    assert set(zip(q.i.tolist(), q.j.tolist())) == _brute(xe, xn, R_eval=Re)


def test_coincident_points_are_paired_and_matrix_shape():
    x = np.array([[0.0, 0.0], [0.5, 0.0], [0.0, 0.0]])
    p = find_pairs(x, x, 0.6)
    pairs = set(zip(p.i.tolist(), p.j.tolist()))
    assert {(0, 0), (0, 2), (2, 0), (1, 1)} <= pairs
    m = p.matrix(np.ones(len(p)))
    assert m.shape == (3, 3)
    assert np.array_equal(m.toarray().sum(axis=1), p.counts())


def test_one_dimensional_input_is_a_line_of_points():
    p = find_pairs(np.linspace(0, 1, 11), np.linspace(0, 1, 11), 0.15)
    assert p.dx.shape[1] == 1
    assert p.counts()[0] == 2 and p.counts()[5] == 3


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(x_eval=np.zeros((3, 2)), x_nodes=np.zeros((3, 3)), radius=1.0), "dimension"),
        (dict(x_eval=np.zeros((3, 2)), x_nodes=np.zeros((3, 2)), radius=0.0), "radius"),
        (dict(x_eval=np.zeros((3, 2)), x_nodes=np.zeros((3, 2)), radius=np.ones(2)), "radius"),
        (dict(x_eval=np.full((3, 2), np.nan), x_nodes=np.zeros((3, 2)), radius=1.0), "x_eval"),
        (dict(x_eval=np.zeros((3, 2)), x_nodes=np.zeros((3, 2)), radius=None), "exactly one"),
        (dict(x_eval=np.zeros((2, 2, 2)), x_nodes=np.zeros((3, 2)), radius=1.0), "shape"),
    ],
)
def test_bad_input(kwargs, word):
    with pytest.raises(ValueError, match=word):
        find_pairs(**kwargs)


def test_pairs_from_row_offsets_form_the_point_index_on_demand():
    """Pairs built from indptr (as the compiled search builds them) equal pairs built from i:
    the same i, counts, offsets and CSR matrix; one of the two must be given."""
    from meshfree_lab.neighbors import Pairs

    rng = np.random.default_rng(4)
    x = rng.random((60, 2))
    ref = find_pairs(x, x, 0.2)
    lazy = Pairs(None, ref.j, ref.dx, ref.r, ref.n_eval, ref.n_nodes, indptr=ref.indptr)
    assert lazy._i is None  # nothing formed before it is asked for
    assert np.array_equal(lazy.counts(), ref.counts()) and lazy._i is None
    assert np.array_equal(lazy.i, ref.i) and lazy.i.dtype == np.int64
    assert np.array_equal(ref.indptr, np.r_[0, np.cumsum(np.bincount(ref.i, minlength=60))])
    values = rng.random(len(ref))
    assert (abs(lazy.matrix(values) - ref.matrix(values))).max() == 0.0
    with pytest.raises(ValueError, match="indptr"):
        Pairs(None, ref.j, ref.dx, ref.r, 60, 60)
