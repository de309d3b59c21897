"""SPH Sod shock tube: meshfree_lab.sph against PySPH's gas_dynamics.sod_shocktube example.

For each particle count N both codes run Sod's problem on [−0.5, 0.5] to t = 0.2 and the
script prints the CPU time of the time loop, its wall time, the number of steps, the CPU time
per particle-step and the L¹ errors of density, velocity and pressure as the verification kit
defines them (``meshfree_lab.verify.check_sod``: ∫|q − q_exact| dx by the trapezoidal rule
over the particles in [−0.4, 0.4], against the exact Riemann solution; the same definition for
both codes), and the time to solution at equal error: our CPU time at PySPH's L¹(ρ),
interpolated log-log between our runs (ours also runs at half the smallest size, so that every
PySPH error is bracketed).  Every ratio is printed with its target and verdict.

* ours: ``meshfree_lab.sph.shock_tube(n_particles=N, t_end=0.2)`` — cubic spline, h from the
  summation density, Monaghan viscosity (α, β) = (1, 2), leapfrog with Monaghan's (1992) step
  (Courant number 0.4 on h/(c + 0.6(αc + β max μ)), force criterion 0.25 √(h/|a|)), mirror walls;
  the times are the integration's own (``History.cpu_seconds``, ``History.wall_time``).
* PySPH: its example ``pysph.examples.gas_dynamics.sod_shocktube`` run unchanged by its own
  Application (``SodShockTube().run()``, as its ``__main__`` does minus the plotting
  ``post_process``) in a subprocess (default scheme ADKE, fixed Δt = 1e-4, h/Δx = 1.2,
  mirror domain), ``--nl`` left particles (N = 9/8 nl), ``--tf 0.2``, output to a temporary
  folder, read back with ``pysph.solver.utils.load``; its CPU time is that of its solver's time
  loop (``Solver.solve``, timed in the subprocess), its wall time the run time PySPH logs (its
  generated extension is compiled, and cached, by an untimed warm-up run first).

``--profile`` prints the CPU-time profile (cProfile) of our largest run.  Our rows also give
the minor page faults of the run (memory the process had to fault in, zeroed, from the
system); ``--default-allocator`` leaves glibc's allocator at its start-up thresholds (the time
loop's ``_keep_freed_memory`` is skipped), to measure what that call saves.

    python benchmarks/bench_sph.py            # N = 360, 720, 1440, 2880 (about 3 minutes)
    python benchmarks/bench_sph.py --quick    # N = 72, t = 0.05 (a few seconds)
    python benchmarks/bench_sph.py --sizes 720 2880 5760 --repeat 1 --profile
    python benchmarks/bench_sph.py --no-peer --default-allocator
"""

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import importlib.util  # noqa: E402
import io  # noqa: E402
import pstats  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from common import (  # noqa: E402
    add_common_args,
    print_machine,
    print_table,
    run_pysph_example,
    time_at_error,
)

from meshfree_lab.problems.shock_tube_sod import shock_tube  # noqa: E402
from meshfree_lab.sph import time_loop  # noqa: E402
from meshfree_lab.verify import check_sod  # noqa: E402

EXAMPLE = "pysph.examples.gas_dynamics.sod_shocktube"


def l1_errors(x, rho, v, p, t):
    """L¹ errors of ρ, u, p as ``verify.check_sod`` defines them (dict)."""
    report = check_sod((x, rho, v, p), t=t)
    n = len(x)
    return {
        q: report[f"L¹ error of {q}, N = {n}"].value for q in ("density", "velocity", "pressure")
    }


def _minor_faults():
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def run_ours(n, t_end, repeat):
    best = None
    for _ in range(repeat):
        before = _minor_faults()
        res = shock_tube(n_particles=n, t_end=t_end)
        faults = _minor_faults() - before
        if best is None or res.history.cpu_seconds < best.history.cpu_seconds:
            best, best_faults = res, faults
    l1 = l1_errors(best.x, best.rho, best.velocity, best.pressure, best.t)
    return dict(
        n=best.n_particles,
        steps=best.steps,
        cpu=best.history.cpu_seconds,
        faults=best_faults,
        wall=best.wall_time,
        l1=l1["density"],
        errors=l1,
        t=best.t,
    )


def pysph_available():
    return importlib.util.find_spec("pysph") is not None


def run_pysph(nl, t_end, workdir):
    """Run the PySPH example in a subprocess; returns n, steps, CPU and wall times, L¹, t."""
    # the example's own Application, run as its __main__ does, without its post_process()
    # (plots; in pysph 1.0b2 it also calls a Riemann solver that fails under NumPy 2)
    data, solver_time, wall, cpu = run_pysph_example(
        f"from {EXAMPLE} import SodShockTube; SodShockTube().run()",
        ["--nl", str(nl), "--tf", str(t_end)],
        os.path.join(workdir, f"nl{nl}"),
        workdir,
    )
    pa, sd = data["arrays"]["fluid"], data["solver_data"]
    t = float(sd["t"])
    x, rho, u, p = (np.asarray(pa.get(name), dtype=float) for name in ("x", "rho", "u", "p"))
    l1 = l1_errors(x, rho, u, p, t)
    return dict(
        n=len(x),
        steps=int(sd["count"]),
        cpu=cpu if cpu is not None else (solver_time or wall),
        wall=solver_time if solver_time else wall,
        l1=l1["density"],
        errors=l1,
        t=t,
        timed="solver" if cpu is not None else "process",
    )


def profile(n, t_end, top=16):
    """Print the CPU-time profile of one of our runs (where the time goes)."""
    pr = cProfile.Profile(time.process_time)
    pr.enable()
    res = shock_tube(n_particles=n, t_end=t_end)
    pr.disable()
    out = io.StringIO()
    pstats.Stats(pr, stream=out).sort_stats("tottime").print_stats(top)
    body = out.getvalue()
    print(
        f"profile of our run at N = {n} to t = {t_end} ({res.steps} steps, "
        f"{res.history.rebuilds} neighbour-list builds), CPU time, by own time:"
    )
    print(body[body.index("ncalls") - 3 :] if "ncalls" in body else body)


def _verdict(ok):
    return "MET" if ok else "NOT met"


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_common_args(ap, "N = 72 to t = 0.05")
    ap.add_argument(
        "--sizes",
        type=int,
        nargs="+",
        default=[360, 720, 1440, 2880],
        help="particle counts (multiples of 9: PySPH places N = 9/8 nl)",
    )
    ap.add_argument("--t-end", type=float, default=0.2)
    ap.add_argument("--no-peer", action="store_true", help="run our side only")
    ap.add_argument("--profile", action="store_true", help="profile our largest run")
    ap.add_argument(
        "--default-allocator",
        action="store_true",
        help="skip the time loop's _keep_freed_memory (glibc's allocator at its defaults)",
    )
    args = ap.parse_args(argv)
    sizes = [72] if args.quick else args.sizes
    t_end = 0.05 if args.quick else args.t_end
    repeat = 1 if args.quick else args.repeat

    print_machine(
        "SPH Sod shock tube: meshfree_lab.sph vs PySPH sod_shocktube", peers=("pysph", "cython")
    )
    if args.default_allocator:  # before any run: the thresholds the call raises stay raised
        time_loop._keep_freed_memory = lambda: None
        print("allocator: glibc's defaults (time_loop._keep_freed_memory skipped)\n")
    peer = not args.no_peer and pysph_available()
    if not peer:
        print(
            "PySPH is "
            + (
                "skipped (--no-peer)"
                if args.no_peer
                else "not installed (`pip install pysph`, or the `bench` extra)"
            )
            + ": our side only.\n"
        )

    rows, ours_rows, peer_rows = [], {}, {}

    def row(code, d, ratios=(None, None)):
        e = d["errors"]
        us = d["cpu"] / (d["n"] * d["steps"]) * 1e6
        errors = [e["density"], e["velocity"], e["pressure"]]
        faults = d.get("faults")
        return [code, d["n"], d["steps"], d["cpu"], d["wall"], us, faults, *errors, *ratios]

    with tempfile.TemporaryDirectory(prefix="bench_sph_") as tmp:
        if peer:
            try:  # compile (and cache) PySPH's generated extension outside the timings
                t0 = time.perf_counter()
                run_pysph(64, 0.001, tmp)
                print(
                    f"PySPH warm-up (code generation and compilation when not cached): "
                    f"{time.perf_counter() - t0:.1f} s\n"
                )
            except Exception as exc:
                print(f"PySPH failed to run: {exc}\nOur side only.\n")
                peer = False
        for n in sizes:
            o = ours_rows[n] = run_ours(n, t_end, repeat)
            rows.append(row("meshfree_lab", o))
            if peer:
                nl = int(round(n * 8 / 9))
                p = min((run_pysph(nl, t_end, tmp) for _ in range(repeat)), key=lambda d: d["cpu"])
                peer_rows[n] = p
                per_step = (p["cpu"] / (p["n"] * p["steps"])) / (o["cpu"] / (o["n"] * o["steps"]))
                rows.append(row(f"PySPH ADKE ({p['timed']})", p, (per_step, p["cpu"] / o["cpu"])))
    cols = [
        ("code", ""),
        ("N", "d"),
        ("steps", "d"),
        ("CPU s", ".3f"),
        ("wall s", ".3f"),
        ("CPU µs/particle-step", ".3f"),
        ("page faults", "d"),
        ("L1 density", ".3e"),
        ("L1 velocity", ".3e"),
        ("L1 pressure", ".3e"),
        ("per-step ratio PySPH/ours", ".2f"),
        ("run ratio PySPH/ours", ".2f"),
    ]
    print_table(
        cols,
        rows,
        title=f"Sod shock tube to t = {t_end}, best of {repeat} run(s); L¹ errors as "
        "verify.check_sod defines them (∫ over [−0.4, 0.4])",
    )
    if peer:
        extra = [run_ours(max(36, sizes[0] // 2), t_end, repeat)] if not args.quick else []
        ours_all = [dict(l1=o["l1"], wall=o["cpu"]) for o in [*ours_rows.values(), *extra]]
        for n in sizes:
            o, p = ours_rows[n], peer_rows[n]
            ratio, wall_ratio = p["cpu"] / o["cpu"], p["wall"] / o["wall"]
            ok = ratio >= 2 and o["l1"] <= p["l1"]
            print(
                f"N = {n}: run ratio PySPH ÷ ours {ratio:.2f} in CPU time (wall {wall_ratio:.2f}), "
                f"target >= 2 at no worse L¹(ρ): ours {o['l1']:.3e} vs PySPH {p['l1']:.3e} -> "
                f"{_verdict(ok)}"
            )
        for n in sizes:
            p = peer_rows[n]
            t_eq, how = time_at_error(ours_all, p["l1"])
            if t_eq is None:
                print(
                    f"N = {n}: time to PySPH's L¹(ρ) {p['l1']:.3e}: ours never reaches it -> NOT met"
                )
                continue
            bound = ">=" if how == "<=" else ""
            print(
                f"N = {n}: time to PySPH's L¹(ρ) {p['l1']:.3e}: PySPH {p['cpu']:.3f} s, ours "
                f"{how} {t_eq:.3f} s CPU, ratio {bound}{p['cpu'] / t_eq:.2f} (target >= 2) -> "
                f"{_verdict(p['cpu'] / t_eq >= 2)}"
            )
    else:
        print(
            "targets (run ratio PySPH ÷ ours >= 2 at no worse L¹, time to solution at equal "
            "error): not evaluated, peer missing"
        )
    if args.profile:
        print()
        profile(max(sizes), t_end)
    return 0


if __name__ == "__main__":
    sys.exit(main())
