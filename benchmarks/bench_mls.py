"""MLS operators (meshfree_lab.mls) against pycompadre's GMLS: time from points to operators.

Both sides build, on N uniform random points of the unit square (seeded), targets = sources,
second-order stencils of the value, the gradient and the Laplacian:

* ours: ``shape_functions(x, x, rho, order=2, derivatives=((0,0),(1,0),(0,1),(2,0),(0,2)),
  method="fast")`` (Kim & Kim's fast derivatives, window (1 − r/ρ)⁴), five CSR operators;
  the Laplacian operator is D₂₀ + D₀₂ (``mls.combine``, on the operators' shared pattern);
* pycompadre: ``GMLS(2, 2, "QR", "STANDARD")`` with the power weight (1 − r/ε)⁴, neighbours
  from its k-d tree (KNN search times an ε multiplier), targets ScalarPointEvaluation,
  GradientOfScalarPointEvaluation, LaplacianOfScalarPointEvaluation.

Support radii.  On random points a single radius leaves some points with fewer than the six
neighbours a quadratic basis needs, so ours is chosen per node by the library's rule
``mls.knn_support`` (pycompadre's is from its k-d tree too): ρ_I = c · max(d₇(I),
max{|x_I − x_i| : I among the 7 nearest of i}), d₇ the distance to the 7th nearest point (the
point itself counted), so that every point is seen by its 7 nearest nodes in our scatter
convention (node I covers x if |x_I − x| < ρ_I).  c = 1.5 gives about 17 neighbours per point;
pycompadre's ε multiplier is then calibrated (one untimed run) to the same mean neighbour
count.  Both counts are printed.

Timed ("points → operators"): the radius choice / k-d tree and neighbour search and the
stencil weights, for both; then, separately, applying the Laplacian to one field.  Accuracy:
the verification kit's measure (``meshfree_lab.verify.operators.operator_errors``): RMS errors
of Δu and ∇u for the kit's smooth field u at the points of [0.3, 0.7]².

Stable solve vs normal equations.  ``shape_functions`` factorises √W P per point (two
Cholesky–QR passes, see ``meshfree_lab.mls``) instead of inverting M = PᵀWP.  A second table
times, on the same points and radii, the neighbour search alone, our operators, and the same
operators by the normal-equations solve the library used before (moments, one batched
``numpy.linalg.inv`` of M with the Frobenius condition check, one row of M⁻¹ per α; rebuilt
here from the library's internals), with the reproduction error of a quadratic on the
worst-conditioned point of each set.  The performance target is 10⁵ points ≤ 0.3 s on one core.

    python benchmarks/bench_mls.py            # N = 1e4 and 1e5 (about a minute)
    python benchmarks/bench_mls.py --quick    # N = 2000, one repeat (a few seconds)
    python benchmarks/bench_mls.py --sizes 10000 30000 100000 300000
    python benchmarks/bench_mls.py --profile  # the compiled build's stages at each size, then
                                              # the comparison

Profile (``--profile``, where Numba is installed).  The compiled build of ``ours`` split into its
stages, each timed alone on the same inputs (least CPU time of the repeats): the support rule
(``compiled._knn``), the cell list of the search and the per-node window data
(``compiled._build.plan``), the visit that finds the pairs (``_Plan.visit``), the per-point pass
(``compiled._build._build``: sort, window, solve, writes), the same pass without its writes, the
CSR matrices and the Laplacian (``mls.combine``); the solve alone, one point's least-squares problem solved
again and again on the same data (cache-hot, the time per point), and the minor page faults of
one call of ``ours``.
"""

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import gc  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from common import (  # noqa: E402
    add_common_args,
    compiled_loops,
    print_machine,
    print_table,
    time_call,
)

from meshfree_lab import compiled, mls  # noqa: E402
from meshfree_lab.mls import shape_functions  # noqa: E402
from meshfree_lab.neighbors import find_pairs  # noqa: E402
from meshfree_lab.verify.operators import LAPLACIAN, operator_errors, smooth_values  # noqa: E402

ALPHAS = ((0, 0), (1, 0), (0, 1), (2, 0), (0, 2))
ORDER = 2
KNN = 7  # the point itself + 6 (a quadratic basis in 2D has 6 monomials)
#: our two code paths: the compiled loops where Numba is installed, and the NumPy reference
PATHS = (
    [("meshfree_lab fast MLS, compiled", True), ("meshfree_lab fast MLS, NumPy", False)]
    if compiled.enabled()
    else [("meshfree_lab fast MLS, NumPy", False)]
)
C_OURS = 1.5  # radius multiplier: about 17 neighbours per point
WEIGHT_POWER = 4  # both windows are (1 - r/R)^4


def points(n, seed=0):
    """N uniform random points of the unit square, shape (N, 2)."""
    return np.random.default_rng(seed).random((n, 2))


def radii(x, c=C_OURS, k=KNN):
    """Per-node support radii ρ_I, the library's rule ``mls.knn_support``, shape (N,)."""
    return mls.knn_support(x, ORDER, neighbours=k, factor=c)


def ours(x):
    """Points → the five operators (dict α → CSR) and the Laplacian operator."""
    ops = shape_functions(x, x, radii(x), order=ORDER, derivatives=ALPHAS, method="fast")
    ops["lap"] = mls.combine(ops, {(2, 0): 1.0, (0, 2): 1.0})
    return ops


def normal_equations(x, rho):
    """The same five operators by the normal-equations solve (M⁻¹ from ``numpy.linalg.inv``).

    Built from the library's private steps (``_prepare``, the moments, ``pair_dot``) so that
    the only difference from ``ours`` is the solve; it keeps the old κ_F(M) ≤ 1e12 check.
    """
    ctx = mls._prepare(x, x, rho, ORDER, None)
    m = ctx.moments(ctx.phi)
    minv = np.linalg.inv(m)
    cond_f = np.sqrt(np.einsum("nij,nij->n", m, m) * np.einsum("nij,nij->n", minv, minv))
    if not np.all(cond_f <= mls.COND_MAX):
        raise ValueError("ill-conditioned moment matrix")
    q = ctx.basis * ctx.phi
    ops = {}
    for a in ALPHAS:
        c = mls._basis_index(ctx.exps, a)
        fac = mls._alpha_factorial(a) / ctx.scale ** sum(a)
        ops[a] = ctx.matrix(ctx.pair_dot(minv[:, c, :] * fac[:, None], q))
    return ops


def quadratic_error(x, ops, rows):
    """Max reproduction error of u = 1 + x − 2y + 3x² − xy + y² (value, ∇, Δ) at ``rows``."""
    u = 1 + x[:, 0] - 2 * x[:, 1] + 3 * x[:, 0] ** 2 - x[:, 0] * x[:, 1] + x[:, 1] ** 2
    xs, ys = x[rows, 0], x[rows, 1]
    exact = {
        (0, 0): u[rows],
        (1, 0): 1 + 6 * xs - ys,
        (0, 1): -2 - xs + 2 * ys,
        (2, 0): 6.0 + 0 * xs,
        (0, 2): 2.0 + 0 * xs,
    }
    return max(float(np.abs((ops[a] @ u)[rows] - v).max()) for a, v in exact.items())


def cpu_seconds(fn, *args, repeat=3):
    """Least CPU time (``time.process_time``) of ``repeat`` calls: the figure the other load
    of a shared machine disturbs least (wall-clock minima are printed beside it)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        fn(*args)
        best = min(best, time.process_time() - t0)
    return best


def solve_comparison(sizes, repeat):
    """Rows of the solve table and the verdicts on the 0.3 s target.

    Per path: the neighbour search alone, ``shape_functions`` (search included), and the whole
    build from points (``ours``: the support rule too), in CPU time; the target is judged on
    the whole build of the default path (the first of ``PATHS``).
    """
    rows, verdicts = [], []
    for n in sizes:
        x = points(n)
        rho = radii(x)
        kappa = mls.lsq_condition(x, x, rho, ORDER)
        worst = np.argsort(kappa)[-10:]
        cpu = {}
        solves = [(label.replace("meshfree_lab fast MLS", "stable (√W P, CholeskyQR2)"), flag,
                   shape_functions) for label, flag in PATHS]  # fmt: skip
        solves.append(("normal equations (M⁻¹), NumPy", False, normal_equations))
        for label, flag, solve in solves:
            with compiled_loops(flag):
                args = (x, x, rho, ORDER, None, ALPHAS) if solve is shape_functions else (x, rho)
                t_search = time_call(find_pairs, x, x, rho, repeat=repeat)
                t = time_call(solve, *args, repeat=repeat)
                c_search = cpu_seconds(find_pairs, x, x, rho, repeat=repeat)
                c_solve = cpu_seconds(solve, *args, repeat=repeat)
                c_whole = cpu_seconds(ours, x, repeat=repeat) if solve is shape_functions else None
            cpu[label] = c_whole
            rows.append(
                [label, n, t_search.min, t.min, c_search, c_solve, c_solve - c_search, c_whole]
                + [float(kappa[worst].max()), quadratic_error(x, t.result, worst)]
            )
        main_label = solves[0][0]
        whole = cpu[main_label]
        line = (
            f"N = {n}: points → operators ({main_label}, support rule, search and solve) "
            f"{whole:.3f} s CPU"
        )
        if len(PATHS) > 1:
            numpy_whole = cpu[solves[1][0]]
            line += f"; the NumPy path {numpy_whole:.3f} s ({numpy_whole / whole:.2f}× the time)"
        if n == 100_000:
            line += f" -> target ≤ 0.3 s CPU: ratio {whole / 0.3:.2f}, " + (
                "MET" if whole <= 0.3 else "NOT met"
            )
        else:
            line += " (the 0.3 s target is set at N = 1e5)"
        verdicts.append(line)
    return rows, verdicts


def errors(x, lap, grad):
    """RMS errors of Δu and ∇u (max over the two components) at the points of [0.3, 0.7]²,
    u the smooth field of the verification kit (``verify.operators.operator_errors``)."""
    inner = np.all((x >= 0.3) & (x <= 0.7), axis=1)
    e = operator_errors(
        {LAPLACIAN: lap[inner], (1, 0): grad[inner, 0], (0, 1): grad[inner, 1]}, x[inner]
    )
    return e[LAPLACIAN], max(e[(1, 0)], e[(0, 1)])


class Compadre:
    """pycompadre's GMLS through its ParticleHelper (one Kokkos session for the whole run)."""

    def __init__(self):
        import pycompadre

        self.pc = pycompadre
        self.kokkos = pycompadre.KokkosParser()
        T = pycompadre.TargetOperation
        self.targets = (
            T.ScalarPointEvaluation,
            T.GradientOfScalarPointEvaluation,
            T.LaplacianOfScalarPointEvaluation,
        )

    def build(self, x, eps):
        """Points → GMLS stencils (value, gradient, Laplacian); returns (gmls, helper)."""
        pc = self.pc
        gmls = pc.GMLS(ORDER, 2, "QR", "STANDARD")
        gmls.setWeightingType("power")
        gmls.setWeightingParameter(WEIGHT_POWER)
        helper = pc.ParticleHelper(gmls)
        helper.generateKDTree(x)
        helper.generateNeighborListsFromKNNSearchAndSet(x, ORDER, 2, eps)
        for t in self.targets:
            gmls.addTargets(t)
        gmls.generateAlphas(1, False)
        return gmls, helper

    def finalize(self):
        """End the Kokkos session after every GMLS object is gone (freeing one after
        ``Kokkos::finalize`` aborts the interpreter at exit)."""
        gc.collect()
        del self.kokkos
        gc.collect()

    def counts(self, helper, n):
        nl = helper.getNeighborLists()
        return np.array([nl.getNumberOfNeighbors(i) for i in range(n)])

    def apply(self, helper, u):
        T = self.pc.TargetOperation
        lap = np.asarray(helper.applyStencil(u, T.LaplacianOfScalarPointEvaluation)).ravel()
        grad = np.asarray(helper.applyStencil(u, T.GradientOfScalarPointEvaluation)).reshape(
            len(u), 2
        )
        return lap, grad

    def calibrate(self, x, target_mean, eps0=1.6):
        """ε multiplier giving about ``target_mean`` neighbours (count ∝ ε², one correction)."""
        eps = eps0
        for _ in range(2):
            _, helper = self.build(x, eps)
            mean = self.counts(helper, len(x)).mean()
            eps *= np.sqrt(target_mean / mean)
        return float(eps)


def _solve_repeatedly():
    """A compiled loop that solves one point's problem ``reps`` times (cache-hot)."""
    import numba as nb

    from meshfree_lab.compiled._mls import new_work, solve_point

    @nb.njit
    def repeat_solve(dx, phi, s, exps, cols, fac, deg, reps):
        work = new_work(exps, cols.size, phi.size)
        total = 0.0
        for _ in range(reps):
            total += solve_point(dx, phi, s, exps, cols, fac, deg, work)
        return total

    return repeat_solve


def profile_compiled(sizes, repeat):
    """Print the compiled build's stages at each size (see the module docstring)."""
    from meshfree_lab.mls import _alpha_arrays, basis_exponents

    exps = np.ascontiguousarray(basis_exponents(2, ORDER), dtype=np.int64)
    alpha = _alpha_arrays(exps, ALPHAS)
    repeat_solve = _solve_repeatedly()
    rows = []
    for n in sizes:
        rows += _profile_one(n, repeat, exps, alpha, repeat_solve)
    print_table(
        [
            ("N", "d"),
            ("stage of the compiled build", ""),
            ("CPU s", ".4f"),
            ("% of the call", ".1f"),
            ("µs per point", ".2f"),
        ],
        rows,
        title=f"profile of the compiled build (points → operators), least CPU time of {repeat}; "
        f"{len(ALPHAS)} operators, order {ORDER}, k = {len(exps)} monomials",
    )
    print()


def _profile_one(n, repeat, exps, alpha, repeat_solve):
    """The rows of ``profile_compiled`` at N = n."""
    import resource

    import scipy.sparse as sp

    from meshfree_lab.compiled import _build

    cols, fac, deg = alpha
    x = points(n)
    rho = radii(x)
    window = mls._check_window(None, 2)  # shape_functions' default, as ``ours`` uses it

    def plan():
        return _build.plan(x, x, rho, float(window.support), mls._window_spec(window), None)

    todo = plan()
    hits, per_query = todo.visit()
    indptr, counts = _build.row_offsets(todo.q_order, per_query, hits.size)
    indices = np.empty(hits.size, np.int32)
    vals = tuple(np.empty(hits.size) for _ in ALPHAS)
    cond = np.empty(n)
    widest = int(counts.max())
    one_place = np.zeros(n + 1, np.int32)

    def build(indptr=indptr, vals=vals, indices=indices):
        todo.build(hits, per_query, exps, cols, fac, deg, indptr, indices, vals, cond)

    def one_place_build():  # the same pass with every row written to the same place
        build(one_place, tuple(v[:widest] for v in vals), indices[:widest])

    def csr():
        return [sp.csr_matrix((v, indices, indptr), shape=(n, n)) for v in vals]

    ops = ours(x)

    def lap_sum():
        return mls.combine(ops, {(2, 0): 1.0, (0, 2): 1.0})

    # point 0's problem, padded as the pass pads it (its neighbours from one pass)
    build()
    kk = int(counts[0])
    padded = -(-kk // _build.PAD) * _build.PAD
    near = indices[indptr[0] : indptr[1]]
    dx = np.zeros((2, padded))
    dx[:, :kk] = (x[near] - x[0]).T
    phi = np.zeros(padded)
    phi[:kk] = (1.0 - np.hypot(*dx[:, :kk]) / rho[near]) ** 4 / rho[near] ** 2
    s_0 = float(np.mean(rho[near]))
    reps = 20_000
    repeat_solve(dx, phi, s_0, exps, cols, fac, deg, 10)

    total = cpu_seconds(ours, x, repeat=repeat)
    stages = [
        ("support rule (knn_support)", lambda: radii(x)),
        ("cell list and window data (plan)", plan),
        ("visit: the pairs", todo.visit),
        ("per-point pass: sort, window, solve, writes", build),
        ("  the same, every row written to one place", one_place_build),
        ("CSR matrices", csr),
        ("Laplacian D20 + D02 (mls.combine)", lap_sum),
    ]
    rows = []
    for name, fn in stages:
        t = cpu_seconds(fn, repeat=repeat)
        rows.append([n, name, t, 100.0 * t / total, t / n * 1e6])
    per_point = cpu_seconds(repeat_solve, dx, phi, s_0, exps, cols, fac, deg, reps) / reps
    rows.append(
        [n, "  the solve alone, cache-hot, × N", per_point * n, 100.0 * per_point * n / total,
         per_point * 1e6]
    )  # fmt: skip
    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    ours(x)
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
    rows.append([n, f"the whole call ({faults} minor page faults)", total, 100.0, total / n * 1e6])
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_common_args(ap, "N = 2000")
    ap.add_argument(
        "--sizes", type=int, nargs="+", default=[10_000, 100_000], help="numbers of points"
    )
    ap.add_argument(
        "--profile",
        action="store_true",
        help="first print the compiled build's stages at each size (Numba needed)",
    )
    args = ap.parse_args(argv)
    sizes = [2000] if args.quick else args.sizes
    repeat = 1 if args.quick else args.repeat

    print_machine(
        "MLS operators (order 2): meshfree_lab.mls vs pycompadre GMLS", peers=("pycompadre",)
    )
    if compiled.enabled():
        t0 = time.perf_counter()
        with compiled_loops(True):
            ours(points(500, seed=1))  # compiles the loops, or loads them from numba's cache
        print(f"compiled loops ready in {time.perf_counter() - t0:.2f} s (untimed below)\n")
        if args.profile:
            with compiled_loops(True):
                profile_compiled(sizes, repeat)
    elif args.profile:
        print("--profile: the compiled loops are not available (install numba); skipped\n")
    # before pycompadre starts Kokkos, whose threads would be counted in our CPU time
    solve_rows, solve_verdicts = solve_comparison(sizes, repeat)
    try:
        peer = Compadre()
    except Exception as exc:  # ImportError, or a Kokkos start-up failure
        peer = None
        print(
            f"pycompadre is not available ({type(exc).__name__}: {exc}); "
            f"install it with `pip install pycompadre` (or the `bench` extra). Our side only.\n"
        )

    rows, verdicts = [], []
    for n in sizes:
        x = points(n)
        u = smooth_values(x)
        reference = None
        for label, flag in PATHS:
            with compiled_loops(flag):
                t = time_call(ours, x, repeat=repeat)
            ops = t.result
            cnt = np.diff(ops[(0, 0)].indptr)
            t_app = time_call(lambda ops=ops, u=u: ops["lap"] @ u, repeat=max(repeat, 5))
            lap = ops["lap"] @ u
            grad = np.column_stack([ops[(1, 0)] @ u, ops[(0, 1)] @ u])
            errs = errors(x, lap, grad)
            if reference is None:
                t_ours, e_ours, reference = t, errs, ops
            rows.append(
                [label, n, f"c={C_OURS}", cnt.mean(), int(cnt.min()), t.min, t.median, t_app.min]
                + [*errs, None if t is t_ours else t.min / t_ours.min]
            )
        if peer is not None:
            eps = peer.calibrate(x, cnt.mean())
            t_peer = time_call(peer.build, x, eps, repeat=repeat)
            gmls, helper = t_peer.result
            pc_cnt = peer.counts(helper, n)
            t_papp = time_call(
                lambda helper=helper, u=u: peer.apply(helper, u)[0], repeat=max(repeat, 5)
            )
            e_peer = errors(x, *peer.apply(helper, u))
            ratio = t_peer.min / t_ours.min
            rows.append(
                [
                    "pycompadre GMLS",
                    n,
                    f"eps={eps:.3f}",
                    pc_cnt.mean(),
                    int(pc_cnt.min()),
                    t_peer.min,
                    t_peer.median,
                    t_papp.min,
                    *e_peer,
                    ratio,
                ]
            )
            faster = ratio > 1.0
            accurate = e_ours[0] <= e_peer[0] and e_ours[1] <= e_peer[1]
            verdicts.append(
                f"N = {n}: ours {'faster' if faster else 'slower'} "
                f"(pycompadre/ours time = {ratio:.2f}, target > 1), "
                f"RMS error Δu {e_ours[0]:.3g} vs {e_peer[0]:.3g}, ∇u {e_ours[1]:.3g} vs "
                f"{e_peer[1]:.3g} -> target {'MET' if faster and accurate else 'NOT met'}"
            )
            del t_peer, gmls, helper  # pycompadre's objects go before Kokkos is finalised
    if peer is not None:
        peer.finalize()
    cols = [
        ("method", ""),
        ("N", "d"),
        ("radius", ""),
        ("mean nbrs", ".1f"),
        ("min nbrs", "d"),
        ("build min s", ".3f"),
        ("build med s", ".3f"),
        ("apply Δ s", ".2e"),
        ("Δu RMS err", ".3e"),
        ("∇u RMS err", ".2e"),
        ("time ratio row/first", ".2f"),
    ]
    print_table(
        cols,
        rows,
        title=f"points → value/gradient/Laplacian operators, {repeat} repeat(s), "
        "RMS errors of the kit's smooth field at the points of [0.3, 0.7]²",
    )
    if peer is None:
        print(
            "target (faster than pycompadre at equal or better accuracy): "
            "not evaluated, peer missing"
        )
    for v in verdicts:
        print(v)
    print()
    rows, verdicts = solve_rows, solve_verdicts
    print_table(
        [
            ("solve", ""),
            ("N", "d"),
            ("search wall s", ".3f"),
            ("build wall s", ".3f"),
            ("search CPU s", ".3f"),
            ("build CPU s", ".3f"),
            ("build − search CPU s", ".3f"),
            ("points → operators CPU s", ".3f"),
            ("worst κ₂(√W P D)", ".2e"),
            ("quadratic err there", ".2e"),
        ],
        rows,
        title=f"the solve: compiled loops, NumPy, and the normal equations, same points and "
        f"radii, least of {repeat} repeat(s); 'build' is shape_functions (search included), "
        "'points → operators' adds the support rule; reproduction of a quadratic (value, ∇, Δ) on the 10 worst-conditioned points",
    )
    for v in verdicts:
        print(v)
    return 0


if __name__ == "__main__":
    sys.exit(main())
