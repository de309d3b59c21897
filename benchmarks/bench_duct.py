"""Duct flow (17): collocation (m = 2 and m = 3) against scikit-fem P1/P2 — error and wall time.

Prints one table: for each method and resolution the number of unknowns, the
maximum error of ψ at the five probe points against a fine P2 reference, and
the wall time from nodes (or mesh) to solution.

    python benchmarks/bench_duct.py            # default size, < 2 min on 2 cores
    python benchmarks/bench_duct.py --quick    # a few seconds
    python benchmarks/bench_duct.py --size 2   # one more refinement level
"""

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from meshfree_lab.problems import PROBES, duct_flow  # noqa: E402
from meshfree_lab.rates import fit_rate  # noqa: E402
from meshfree_lab.reference import fem  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=2, help="refinement levels beyond the base (default 2)")
    ap.add_argument("--quick", action="store_true", help="coarse levels only (a few seconds)")
    args = ap.parse_args(argv)
    levels = 2 if args.quick else 4 + args.size

    t = time.perf_counter()
    ref_n = 64 if args.quick else 128
    ref = fem.duct_flow(ref_n, element="P2")
    psi_ref = ref.psi(PROBES)
    print(f"reference: scikit-fem P2 (curved), n = {ref_n}, {ref.n_dofs} dofs, "
          f"{time.perf_counter() - t:.2f} s")
    print(f"{'method':<18}{'resolution':>12}{'unknowns':>10}{'max |ψ−ψ_ref| probes':>24}"
          f"{'u(0, 0.5)':>11}{'wall s':>9}")
    rows = {}

    def report(name, res, unknowns, psi, u_top, wall):
        err = float(np.max(np.abs(psi - psi_ref)))
        rows.setdefault(name, []).append((res, err))
        print(f"{name:<18}{res:>12.4g}{unknowns:>10d}{err:>24.3e}{u_top:>11.4f}{wall:>9.3f}")

    top = np.array([(0.0, 0.5)])
    for order in (2, 3):
        for k in range(levels):
            h = 0.1 / 2 ** (k * 0.5) if not args.quick else 0.1 / 2**k
            t = time.perf_counter()
            flow = duct_flow(h, order=order)
            psi = flow.psi(PROBES)
            wall = time.perf_counter() - t
            report(f"collocation m={order}", h, len(flow.nodes), psi, flow.velocity(top)[0, 0], wall)
    for element in ("P1", "P2"):
        for k in range(levels):
            n = int(round(8 * 2 ** (k * 0.5))) if not args.quick else 8 * 2**k
            t = time.perf_counter()
            sol = fem.duct_flow(n, element=element)
            psi = sol.psi(PROBES)
            wall = time.perf_counter() - t
            report(f"scikit-fem {element}", 2.0 / n, sol.n_dofs, psi, sol.velocity(top)[0, 0], wall)
    if levels >= 3:
        print("fitted rates of the probe error against the resolution (Δx or h = 2/n):")
        for name, data in rows.items():
            h, e = np.array(data).T
            print(f"  {name:<18} {fit_rate(h, e):.2f}")


if __name__ == "__main__":
    main()
