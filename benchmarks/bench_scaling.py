"""Scaling with the number of nodes N: neighbour search, MLS assembly, collocation solve.

Each (stage, N) runs in a fresh subprocess, so that its peak memory is its own: the
script reports the growth of the peak resident set (``resource.getrusage`` maxrss) from
the moment the inputs exist to the end of the stage, the wall time (min and median
of the repeats; the peak is that of the first repeat) and the least CPU time of the
repeats (``time.process_time``: on a shared machine the figure other load disturbs
least).  The fitted exponent p of CPU time ≈ C Nᵖ (least squares in log–log) is printed
for each stage, over all sizes and over N ≥ 10⁴ (where fixed Python overheads no longer
matter).

First call and later calls.  The first call of a stage in a process writes memory the
process has never used: the kernel maps and zeroes every page of it (minor page faults,
counted as system time), and on a virtual machine the host may have to back the page as
well.  On the machines this was written on that costs more than the stage's arithmetic at
10⁶ nodes (``print_machine`` measures the rate of a first touch).  Later calls in the same
process fault in fewer pages and spend far less system time (measured: at 10⁶ nodes about
a fifth of the faults and a fiftieth of the system time).  Every size therefore runs max(2, ``--repeat``) times (the solve
at N ≥ 2.5·10⁵ twice): the least CPU time, and the exponent the targets are judged on, is
that of a later call at every size, and the first call's CPU time, its system part and its
page faults are printed beside it with their own exponent.  (Mixing the two, a first call
at the large sizes and a later one at the small, bends the fitted exponent upwards.)

Targets (printed with their verdicts): MLS assembly ≤ 0.3 s CPU at N = 10⁵ and exponent
≤ 1.05 over 10⁴ … 10⁶; neighbour search at 10⁶ within 1.5× of the CPU time of
``cKDTree.sparse_distance_matrix`` (same radius, same pairs), timed in the same subprocess.

Where Numba is installed (``meshfree_lab.compiled``), the search and assembly stages run
twice: with the compiled loops at every size (the library's default uses them from 5·10⁴
points, the sizes of the targets), and on the NumPy reference path (``search-numpy``,
``assembly-numpy``); the targets are judged on the compiled stages.  The loops
are compiled (or loaded from Numba's cache) on a small input before the timing starts.

Stages
* ``search``: ``meshfree_lab.neighbors.find_pairs(x, x, R)`` on N uniform random points of
  the unit square, R = √(20/(πN)) (about 20 neighbours per point), and the k-d tree's
  ``sparse_distance_matrix`` (tree building included) at the same R.
* ``assembly``: ``meshfree_lab.mls.shape_functions(x, x, rho, order=2,
  derivatives=((0,0),(1,0),(0,1),(2,0),(0,2)), method="fast")`` on the same points, the radii
  from ``meshfree_lab.mls.knn_support(x, 2)`` (about 17 neighbours), the rule included in the
  time.
* ``solve``: ``meshfree_lab.collocation.solve_poisson`` of −Δu = 2π² sin(πx) sin(πy),
  u = 0 on the boundary, on ``meshfree_lab.nodes.box`` lattice nodes (m = 2, default
  ρ = 3Δx, sparse LU), split into assembly and LU solve; the max nodal error is printed.

    python benchmarks/bench_scaling.py            # search/assembly to 1e6, solve to 2.5e5
    python benchmarks/bench_scaling.py --quick    # N = 500 and 2000 (a few seconds)
    python benchmarks/bench_scaling.py --max-n 1e5 --max-solve-n 4e4
"""

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import resource  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from common import add_common_args, fit_exponent, print_machine, print_table  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SIZES = (1_000, 4_000, 10_000, 40_000, 100_000, 250_000, 1_000_000)
#: suffix of a stage run on the NumPy reference path (the compiled loops switched off)
NUMPY = "-numpy"


def _maxrss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kB


def worker(stage, n, repeat):
    """Run one stage at one size in this process; returns a dict (printed as JSON)."""
    import bench_mls

    from meshfree_lab import compiled
    from meshfree_lab.neighbors import find_pairs

    out = {"stage": stage, "n": n}
    # the compiled loops at every size (the library's default uses them from 5e4 points), or
    # the NumPy reference for the "-numpy" stages
    compiled.set_enabled(not stage.endswith(NUMPY) and compiled.available())
    stage = stage.removesuffix(NUMPY)
    if compiled.enabled():  # compile the loops (or load them from the cache) untimed
        # Numba compiles one version per number of derivatives: the timed calls' own
        small = bench_mls.points(300, seed=1)
        find_pairs(small, small, 0.1)
        bench_mls.shape_functions(
            small, small, bench_mls.radii(small), 2, derivatives=bench_mls.ALPHAS, method="fast"
        )
        if stage == "solve":
            from meshfree_lab.collocation import solve_poisson
            from meshfree_lab.nodes import box

            solve_poisson(
                box((0.0, 0.0), (1.0, 1.0), 0.1), lambda p: 0 * p[:, 0], dirichlet=0.0, order=2
            )
    if stage in ("search", "assembly"):
        x = bench_mls.points(n)
        if stage == "search":
            from scipy.spatial import cKDTree

            radius = np.sqrt(20.0 / (np.pi * n))

            def fn():
                return find_pairs(x, x, radius)

            def tree_search():
                tree = cKDTree(x)
                return tree.sparse_distance_matrix(tree, radius, output_type="coo_matrix")

            out["reference_cpu"] = min(_cpu(tree_search) for _ in range(repeat))
        else:
            from meshfree_lab.mls import knn_support, shape_functions

            def fn():
                return shape_functions(
                    x, x, knn_support(x, 2), order=2, derivatives=bench_mls.ALPHAS, method="fast"
                )
    elif stage == "solve":
        from meshfree_lab.collocation import solve_poisson
        from meshfree_lab.nodes import box

        nodes = box((0.0, 0.0), (1.0, 1.0), 1.0 / (np.sqrt(n) - 1.0))
        out["n"] = len(nodes.points)

        def f(p):
            return 2.0 * np.pi**2 * np.sin(np.pi * p[:, 0]) * np.sin(np.pi * p[:, 1])

        def fn():
            return solve_poisson(nodes, f, dirichlet=0.0, order=2)
    else:
        raise ValueError(f"unknown stage {stage!r}")
    base = _maxrss_mb()
    times, cpu, res = [], [], None
    for k in range(repeat):
        res = None  # free the previous result before the next repeat
        before = resource.getrusage(resource.RUSAGE_SELF)
        t0, c0 = time.perf_counter(), time.process_time()
        res = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        if k == 0:
            after = resource.getrusage(resource.RUSAGE_SELF)
            out["peak_mb"] = _maxrss_mb() - base
            out["first_cpu"] = cpu[0]
            out["first_sys"] = after.ru_stime - before.ru_stime
            out["first_faults"] = after.ru_minflt - before.ru_minflt
    out["times"] = times
    out["cpu"] = min(cpu[1:]) if repeat > 1 else cpu[0]  # a later call where there is one
    if stage == "search":
        out["pairs"] = len(res)
    elif stage == "assembly":
        out["pairs"] = int(res[(0, 0)].nnz)
    else:
        p = nodes.points
        u_ex = np.sin(np.pi * p[:, 0]) * np.sin(np.pi * p[:, 1])
        out["error"] = float(np.max(np.abs(res.u(p) - u_ex)))
        out["assembly"] = res.timings["shape_functions+assembly"]
        out["lu"] = res.timings["solve"]
        out["pairs"] = int(res.system.matrix.nnz)
    return out


def _cpu(fn):
    c0 = time.process_time()
    fn()
    return time.process_time() - c0


def run_one(stage, n, repeat, timeout):
    cmd = [
        sys.executable,
        os.path.abspath(__file__),
        "--worker",
        stage,
        str(n),
        "--repeat",
        str(repeat),
    ]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=HERE)
    except subprocess.TimeoutExpired:
        return {"stage": stage, "n": n, "failed": f"timed out after {timeout:.0f} s"}
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["?"])[-1]
        return {"stage": stage, "n": n, "failed": last[:120]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_common_args(ap, "N = 500 and 2000")
    ap.add_argument(
        "--max-n", type=float, default=1e6, help="largest N of search and assembly (default 1e6)"
    )
    ap.add_argument(
        "--max-solve-n", type=float, default=2.5e5, help="largest N of the solve (default 2.5e5)"
    )
    ap.add_argument(
        "--timeout", type=float, default=600.0, help="seconds per (stage, N) subprocess"
    )
    ap.add_argument("--worker", nargs=2, metavar=("STAGE", "N"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.worker[0], int(args.worker[1]), args.repeat)))
        return 0

    if args.quick:
        plan = {s: [500, 2_000] for s in ("search", "assembly", "solve")}
        repeat = 1
    else:
        repeat = args.repeat
        plan = {
            "search": [n for n in SIZES if n <= args.max_n],
            "assembly": [n for n in SIZES if n <= args.max_n],
            "solve": [n for n in SIZES if n <= args.max_solve_n],
        }
    from meshfree_lab import compiled

    if compiled.enabled():  # the NumPy reference beside the compiled loops
        plan = {
            **{k: plan[k] for k in ("search", "assembly")},
            "search" + NUMPY: plan["search"],
            "assembly" + NUMPY: plan["assembly"],
            "solve": plan["solve"],
        }
    print_machine("Scaling of neighbour search, MLS assembly and collocation solve")
    rows, fits, verdicts = [], [], []
    for stage, sizes in plan.items():
        done = []
        for n in sizes:
            # at least two calls at every size (the least CPU time is a later call's); the LU of
            # the largest solves runs twice, not three times (a minute each)
            large_solve = stage == "solve" and n >= 250_000
            runs = repeat if args.quick else (2 if large_solve else max(2, repeat))
            r = run_one(stage, n, runs, args.timeout)
            if "failed" in r:
                rows.append([stage, r["n"], *[None] * 10, r["failed"]])
                print(f"  {stage} N = {n}: {r['failed']}; larger sizes skipped", flush=True)
                break
            t = np.array(r["times"])
            extra = ""
            if stage == "solve":
                extra = (
                    f"last run: assembly {r['assembly']:.2f} s + LU {r['lu']:.2f} s; "
                    f"max err {r['error']:.2e}"
                )
            elif stage.startswith("search"):
                extra = (
                    f"k-d tree sparse_distance_matrix {r['reference_cpu']:.3f} s CPU; "
                    f"ratio {r['cpu'] / r['reference_cpu']:.2f}"
                )
            rows.append(
                [
                    stage,
                    r["n"],
                    r["pairs"],
                    float(t.min()),
                    float(np.median(t)),
                    r["cpu"],
                    r["cpu"] / r["n"] * 1e6,
                    r["first_cpu"],
                    r["first_sys"],
                    r["first_faults"],
                    r["peak_mb"],
                    r["peak_mb"] * 1e6 / r["n"] / 1024,
                    extra,
                ]
            )
            done.append(r)
            print(
                f"  {stage} N = {r['n']}: {t.min():.3f} s, peak +{r['peak_mb']:.0f} MB", flush=True
            )
        if len(done) >= 2:
            n = [d["n"] for d in done]
            tm = [d["cpu"] for d in done]
            first = [d["first_cpu"] for d in done]
            mem = [max(d["peak_mb"], 1e-3) for d in done]
            big = [i for i, v in enumerate(n) if v >= 10_000]
            fit_big = (
                fit_exponent([n[i] for i in big], [tm[i] for i in big]) if len(big) >= 2 else None
            )
            first_big = (
                fit_exponent([n[i] for i in big], [first[i] for i in big])
                if len(big) >= 2
                else None
            )
            fits.append(
                [
                    stage,
                    f"{n[0]:.0e}–{n[-1]:.0e}",
                    fit_exponent(n, tm),
                    fit_big,
                    first_big,
                    fit_exponent(n, mem),
                ]
            )
            if stage == "solve":
                fits.append(
                    [
                        "  solve: assembly part",
                        "",
                        fit_exponent(n, [d["assembly"] for d in done]),
                        None,
                        None,
                        None,
                    ]
                )
                fits.append(
                    [
                        "  solve: LU part",
                        "",
                        fit_exponent(n, [d["lu"] for d in done]),
                        None,
                        None,
                        None,
                    ]
                )
            verdicts.extend(_verdicts(stage, done, fit_big, first_big))
    print()
    cols = [
        ("stage", ""),
        ("N", "d"),
        ("pairs / nnz", "d"),
        ("min s", ".3f"),
        ("median s", ".3f"),
        ("CPU s", ".3f"),
        ("CPU µs per node", ".2f"),
        ("first call CPU s", ".3f"),
        ("its system s", ".3f"),
        ("its page faults", "d"),
        ("peak +MB", ".1f"),
        ("kB per node", ".2f"),
        ("notes", ""),
    ]
    print_table(
        cols,
        rows,
        title=f"wall time (min/median of {max(2, repeat)} runs; 2 of the solve at N >= 2.5e5), "
        "least CPU time of "
        "the later calls, the first call (its system time and minor page faults) and peak RSS "
        "growth",
    )
    print_table(
        [
            ("stage", ""),
            ("N range", ""),
            ("time exponent", ".2f"),
            ("exp. N>=1e4", ".2f"),
            ("first call, N>=1e4", ".2f"),
            ("memory exponent", ".2f"),
        ],
        fits,
        title="fitted exponents p of CPU time ≈ C N^p",
    )
    for v in verdicts:
        print(v)
    return 0


def _verdicts(stage, done, exponent, first_exponent=None):
    """The targets of the stage that the measured sizes decide, one line each (judged on the
    later calls; the first call's figures beside them)."""
    by_n = {d["n"]: d for d in done}
    out = []
    path = "NumPy path, for comparison: " if stage.endswith(NUMPY) else ""
    stage = stage.removesuffix(NUMPY)
    if stage == "assembly":
        if 100_000 in by_n:
            t = by_n[100_000]["cpu"]
            out.append(
                f"{path}MLS assembly at N = 1e5: {t:.3f} s CPU, target ≤ 0.3 s: "
                f"ratio {t / 0.3:.2f} -> {'MET' if t <= 0.3 else 'NOT met'}"
            )
        if exponent is not None and max(by_n) >= 1_000_000:
            out.append(
                f"{path}MLS assembly exponent over 1e4 … 1e6 (later calls): {exponent:.3f}, "
                f"target ≤ 1.05 -> {'MET' if exponent <= 1.05 else 'NOT met'}"
            )
            big = by_n[max(by_n)]
            out.append(
                f"{path}  first call: exponent {first_exponent:.3f}; at N = {max(by_n):.0e} "
                f"{big['first_cpu']:.2f} s CPU of which {big['first_sys']:.2f} s system time "
                f"({big['first_faults']} minor page faults), against {big['cpu']:.2f} s later"
            )
    if stage == "search" and 1_000_000 in by_n:
        d = by_n[1_000_000]
        ratio = d["cpu"] / d["reference_cpu"]
        out.append(
            f"{path}find_pairs at N = 1e6: {d['cpu']:.2f} s CPU vs k-d tree "
            f"{d['reference_cpu']:.2f} s, ratio {ratio:.2f}, target ≤ 1.5 -> "
            f"{'MET' if ratio <= 1.5 else 'NOT met'}"
        )
    return out


if __name__ == "__main__":
    sys.exit(main())
