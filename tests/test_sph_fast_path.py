"""The fast path of the SPH dynamics against the slow, checked one.

``SPHModel.evaluate`` fuses the pair arithmetic of ``sph.equations``, ``sph.viscosity``
and ``sph.physical_viscosity`` into one pass over a neighbour list with a skin; the
1D list is built by sorting instead of a k-d tree.  Here each piece is held to the
composition of the public, checked functions on a fresh k-d tree search: the rates
for every option of the model, the pairs of the 1D search, and whole runs whose lists
are reused against runs that search afresh at every step.  The work arrays a cache lends
to the pass are held to two properties: no rate is one of them (a later evaluation leaves
earlier rates as they were), and a warm evaluation allocates no pair-sized array.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from meshfree_lab.kernels import CubicSpline, QuarticSpline, WendlandC2
from meshfree_lab.neighbors import find_pairs
from meshfree_lab.problems import taylor_green as tg
from meshfree_lab.problems import variable_h_cloud as variable_h
from meshfree_lab.problems.shock_tube_sod import initial_state
from meshfree_lab.sph import equations as eq
from meshfree_lab.sph import model as sph_model
from meshfree_lab.sph._neighbour_list import _line_pairs
from meshfree_lab.sph.boundaries import Free, Periodic, Walls
from meshfree_lab.sph.model import NeighborCache, SPHModel
from meshfree_lab.sph.physical_viscosity import (
    morris_factor,
    morris_heating,
    morris_viscous_rate,
)
from meshfree_lab.sph.state import ParticleState
from meshfree_lab.sph.time_loop import run
from meshfree_lab.sph.viscosity import artificial_stress, monaghan_viscosity


def reference_rates(model, state):
    """The right-hand sides composed from the public functions on a fresh k-d tree search."""
    n, dim = state.x.shape
    h = model.smoothing_length(state)
    support = model.kernel.support
    width = support * float(h.max())
    src, flip, place = model.boundary.ghost_map(state.x, width)
    x_all = np.concatenate([state.x, place(state.x)])
    src_all = np.concatenate([np.arange(n), src])
    h_all = h[src_all]
    cand = find_pairs(state.x, x_all, width)
    keep = cand.r < eq.pair_support(support, h_all[cand.i], h_all[cand.j], model.pair_h)
    pairs = eq.restrict_pairs(cand, keep)
    v_all = np.concatenate([state.v, state.v[src] * flip])
    m_all = state.m[src_all]
    pk = eq.pair_kernel(model.kernel, pairs, h_all, model.pair_h)
    if model.density == "summation":
        rho = eq.summation_density(pairs, m_all, pk.w)
        rho_all, drho = rho[src_all], None
    else:
        rho = state.rho
        rho_all = rho[src_all]
        drho = eq.continuity_rate(pairs, m_all, rho_all, v_all, pk.grad)
    e_all = state.e[src_all]
    p_all = model.eos.pressure(rho_all, e_all)
    c_all = model.eos.sound_speed(rho_all, e_all)
    i, j = pairs.i, pairs.j
    pi, mu = None, np.zeros(len(i))
    if model.alpha > 0 or model.beta > 0:
        pi, mu = monaghan_viscosity(
            pk.xij,
            v_all[i] - v_all[j],
            pk.h,
            rho_all[i],
            rho_all[j],
            c_all[i],
            c_all[j],
            model.alpha,
            model.beta,
            model.eps,
        )
    extra = None
    if model.stress is not None:
        w_dp = model.kernel(np.full(len(i), float(model.stress["dp"])), pk.h)
        extra = artificial_stress(
            p_all, rho_all, pk.w, w_dp, i, j, model.stress["epsilon"], model.stress["n"]
        )
    dv = eq.momentum_rate(pairs, m_all, rho_all, p_all, pk.grad, pi=pi, extra=extra)
    de = eq.energy_rate(
        pairs, m_all, rho_all, p_all, v_all, pk.grad, pi=pi, pairing=model.energy_pairing
    )
    if model.nu > 0:
        f = morris_factor(pairs, pk.grad, pk.h)
        dv = dv + morris_viscous_rate(pairs, m_all, rho_all, v_all, model.nu, f)
        de = de + morris_heating(pairs, m_all, rho_all, v_all, model.nu, f)
    mu_max = np.zeros(n)
    np.maximum.at(mu_max, i, np.abs(mu))
    grad_c = eq._sum(pairs, (m_all[j] / rho_all[j])[:, None] * pk.grad)
    return dict(
        dv=dv,
        de=de,
        drho=drho,
        rho=rho,
        p=p_all[:n],
        c=c_all[:n],
        mu_max=mu_max,
        n_pairs=len(i),
        grad_c=grad_c,
    )


def _sod_state(n=160, t=0.03):
    model = SPHModel(CubicSpline(1), boundary=Walls((-0.5,), (0.5,)), h_factor=2.0)
    state, _ = run(model, initial_state(n), t)  # a shock, a contact and a rarefaction
    return state


def _cloud():
    state = variable_h.random_cloud(120, seed=5, eta=1.3)
    state.v = np.stack([-state.x[:, 1], 0.5 * state.x[:, 0]], axis=1) - 0.3 * state.x  # converging
    return state


def _vortex():
    state = tg.lattice_state(12, 0.01, perturb=0.25)
    return state


CASES = {
    "sod": (lambda: dict(boundary=Walls((-0.5,), (0.5,)), h_factor=2.0), 1, _sod_state),
    "sod, continuity, full pairing": (
        lambda: dict(
            boundary=Walls((-0.5,), (0.5,)),
            density="continuity",
            energy_pairing="full",
            alpha=0.5,
            beta=1.0,
            eps=0.05,
        ),
        1,
        _sod_state,
    ),
    "tension, artificial stress": (
        lambda: dict(
            boundary=Periodic((-0.5,), (0.5,)),
            eos=eq.LinearEOS(1.0, 1.0, -0.3),
            alpha=0.0,
            beta=0.0,
            stress={"epsilon": 0.2, "n": 4, "dp": 1.0 / 160},
        ),
        1,
        _sod_state,
    ),
    "cloud, mean": (lambda: dict(boundary=Free(), density="continuity"), 2, _cloud),
    "cloud, kernel-mean": (
        lambda: dict(boundary=Free(), density="continuity", pair_h="kernel-mean"),
        2,
        _cloud,
    ),
    "cloud, printed, adaptive h": (
        lambda: dict(boundary=Free(), pair_h="printed", h_factor=1.3),
        2,
        _cloud,
    ),
    "vortex, Morris viscosity and shifting": (
        lambda: dict(
            boundary=Periodic((0.0, 0.0), (1.0, 1.0)),
            eos=eq.LinearEOS(1.0, 10.0, 0.0),
            alpha=0.0,
            beta=0.0,
            density="continuity",
            nu=0.01,
            shift=0.5,
        ),
        2,
        _vortex,
    ),
}


@pytest.mark.parametrize("block", [None, 97], ids=["one block", "blocks of 97 pairs"])
@pytest.mark.parametrize("kernel", [CubicSpline, QuarticSpline, WendlandC2])
@pytest.mark.parametrize("case", sorted(CASES))
def test_fused_rates_equal_the_checked_equations(case, kernel, block, monkeypatch):
    if block is not None:  # the pass over the pairs in blocks, as for large particle sets
        monkeypatch.setattr(sph_model, "_BLOCK", block)
    options, dim, make_state = CASES[case]
    model = SPHModel(kernel(dim), **options())
    state = make_state()
    if isinstance(model.boundary, Periodic):
        state.x = model.boundary.wrap(state.x)
    got = model.evaluate(state.copy())
    ref = reference_rates(model, state)
    for name in ("dv", "de", "rho", "p", "c", "mu_max", "drho", "grad_c"):
        value, expected = getattr(got, name), ref[name]
        if name == "grad_c" and model.shift == 0:
            assert value is None
            continue
        if expected is None:
            assert value is None, name
            continue
        scale = max(np.abs(expected).max(), 1e-300)
        assert np.abs(value - expected).max() <= 1e-12 * scale, (case, name)
    assert got.n_pairs == ref["n_pairs"]
    if model.alpha > 0 or model.beta > 0:
        assert got.mu_max.max() > 0  # the viscosity acts: the comparison above is not vacuous


@settings(max_examples=30, deadline=None)
@given(
    n=st.integers(5, 60),
    spread=st.floats(0.05, 3.0),
    ratio=st.floats(1.0, 10.0),
    symmetric=st.booleans(),
    seed=st.integers(0, 2**31 - 1),
)
def test_line_search_finds_the_pairs_of_a_tree_search(n, spread, ratio, symmetric, seed):
    # variable reach (a density jump of the shock tube is 8 : 1), ghosts beyond the ends
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, spread, n)
    left, right = np.arange(n // 3), np.arange(n - n // 4, n)  # sources of the ghosts
    x_all = np.concatenate([x, -x[left], 2 * spread - x[right]])
    reach = rng.uniform(0.05, 0.05 * ratio, n)
    scatter = np.concatenate([reach, reach[left], reach[right]])
    a, b = _line_pairs(x, x_all, reach, scatter, symmetric)
    tree = find_pairs(x[:, None], x_all[:, None], float(scatter.max()))
    if symmetric:  # each real pair once (a < b), every real–ghost pair, within either reach
        want = (tree.r < reach[tree.i]) | (tree.r < scatter[tree.j])
        want &= (tree.j >= n) | (tree.i < tree.j)
    else:  # every ordered pair within the reach of its second particle
        want = (tree.r < scatter[tree.j]) & (tree.i != tree.j)
    expected = set(zip(tree.i[want].tolist(), tree.j[want].tolist()))
    found = list(zip(a.tolist(), b.tolist()))
    assert len(found) == len(set(found)) and set(found) == expected


@pytest.mark.parametrize("rule", ["mean", "kernel-mean", "printed"])
def test_cache_pairs_are_the_pairs_of_a_fresh_search(rule):
    state = _sod_state()
    model = SPHModel(CubicSpline(1), boundary=Walls((-0.5,), (0.5,)), h_factor=2.0, pair_h=rule)
    h = model.smoothing_length(state)
    pairs, src, _, x_all = NeighborCache().pairs(model, state, h)
    h_all = h[np.concatenate([np.arange(state.n), src])]
    tree = find_pairs(state.x, x_all, 2.0 * float(h.max()))
    keep = tree.r < eq.pair_support(2.0, h_all[tree.i], h_all[tree.j], rule)
    assert set(zip(pairs.i.tolist(), pairs.j.tolist())) == set(
        zip(tree.i[keep].tolist(), tree.j[keep].tolist())
    )
    order = np.lexsort((pairs.j, pairs.i))
    assert np.allclose(pairs.dx[order], tree.dx[keep], rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    "make",
    [
        lambda: (
            SPHModel(CubicSpline(1), boundary=Walls((-0.5,), (0.5,)), h_factor=2.0),
            initial_state(200),
            0.04,
        ),
        lambda: (
            tg.periodic_model("cubic", 10.0, 0.0, nu=0.01, shift=0.5),
            tg.lattice_state(16, 0.01, perturb=0.25),
            0.02,
        ),
    ],
    ids=["sod", "taylor-green"],
)
@pytest.mark.parametrize("skin", [None, 4.0], ids=["default skin", "skin 4 min h"])
def test_a_run_on_a_reused_list_ends_where_fresh_searches_do(make, skin):
    model, state, t_end = make()
    reused, hist = run(model, state, t_end, skin=None if skin is None else skin * state.h.min())
    fresh, hist_fresh = run(model, state, t_end, skin=0.0)
    assert hist_fresh.rebuilds == hist_fresh.steps + 1 and hist.rebuilds < hist.steps
    assert hist.steps == hist_fresh.steps
    for name in ("x", "v", "rho", "e"):
        a, b = getattr(reused, name), getattr(fresh, name)
        assert np.abs(a - b).max() <= 1e-11 * np.abs(b).max(), name


def _rates_arrays(rates):
    return {k: v.copy() for k, v in vars(rates).items() if isinstance(v, np.ndarray)}


@pytest.mark.parametrize("block", [None, 97], ids=["one block", "blocks of 97 pairs"])
def test_rates_on_a_reused_cache_are_those_of_a_fresh_one(block, monkeypatch):
    # the work arrays a cache lends are overwritten by its next evaluation: no rate may be
    # one of them, and a longer list (more pairs after the rebuild) must not see stale ones
    if block is not None:
        monkeypatch.setattr(sph_model, "_BLOCK", block)
    model = tg.periodic_model("cubic", 10.0, 0.0, nu=0.01, shift=0.5)
    sparse, dense = tg.lattice_state(10, 0.01, perturb=0.25), tg.lattice_state(14, 0.01)
    for state in (sparse, dense):
        state.x = model.boundary.wrap(state.x)
    cache = NeighborCache()
    first = model.evaluate(sparse.copy(), cache)
    kept = _rates_arrays(first)
    second = model.evaluate(dense.copy(), cache)
    third = model.evaluate(sparse.copy(), cache)
    assert cache.rebuilds == 3 and second.n_pairs > first.n_pairs
    for name, value in _rates_arrays(first).items():
        assert np.array_equal(value, kept[name]), name  # untouched by the later evaluations
    for state, got in ((dense, second), (sparse, third)):
        fresh = _rates_arrays(model.evaluate(state.copy(), NeighborCache()))
        for name, value in _rates_arrays(got).items():
            assert np.array_equal(value, fresh[name]), name


def test_an_evaluation_on_a_warm_cache_allocates_no_pair_sized_array():
    import tracemalloc

    model = tg.periodic_model("cubic", 10.0, 0.0, nu=0.01, shift=0.5)
    state = tg.lattice_state(40, 0.01, perturb=0.25)
    state.x = model.boundary.wrap(state.x)
    cache = NeighborCache()
    for _ in range(2):  # the list is built and the work arrays lent once
        model.evaluate(state, cache)
    tracemalloc.start()
    try:
        before, _ = tracemalloc.get_traced_memory()
        model.evaluate(state, cache)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert cache.rebuilds == 1
    pair_array = 8 * len(cache._nb.a)  # bytes of one float array over the pairs
    assert len(cache._nb.a) > 10 * state.n  # a pair array is larger than a particle array
    # what is left are particle-sized arrays (the rates, ghosts' velocities): their peak
    # stays below a few pair arrays, where the pass with temporaries held a few dozen
    assert peak - before < 3 * pair_array


def test_the_trusted_copy_is_a_copy():
    state = initial_state(40)
    twin = state.copy()
    assert isinstance(twin, ParticleState) and twin.x is not state.x
    for name in ("x", "v", "rho", "e", "m", "h"):
        assert np.array_equal(getattr(twin, name), getattr(state, name))


def test_time_step_is_monaghans_rule_with_its_factors():
    model = SPHModel(CubicSpline(1), boundary=Walls((-0.5,), (0.5,)), h_factor=2.0)
    rates = model.evaluate(_sod_state())
    sound = rates.h / (rates.c + 0.6 * (1.0 * rates.c + 2.0 * rates.mu_max))
    pushed = rates.dv[:, 0] != 0  # particles at rest in a uniform state feel no force
    force = np.sqrt(rates.h[pushed] / np.abs(rates.dv[pushed, 0]))
    assert model.time_step(rates) == pytest.approx(min(0.4 * sound.min(), 0.25 * force.min()))
    assert model.time_step(rates, cfl=0.2) == pytest.approx(0.2 * sound.min())  # sound binds
    viscous = SPHModel(CubicSpline(1), boundary=Walls((-0.5,), (0.5,)), h_factor=2.0, nu=50.0)
    assert viscous.time_step(rates) == pytest.approx(0.125 * rates.h.min() ** 2 / 50.0)


def test_a_state_spoiled_in_place_is_refused():
    model = SPHModel(CubicSpline(1), boundary=Walls((-0.5,), (0.5,)), h_factor=2.0)
    state = initial_state(40)
    state.x[3, 0] = np.nan
    with pytest.raises(ValueError, match="state.x"):
        model.evaluate(state)
