"""Smoke tests of the benchmark scripts: each runs at its tiny size and prints its tables.

The full benchmark runs are not part of the suite (minutes each); these keep the scripts
working.  A peer that is not installed makes a script say so and run our side only, which
is what a machine without the ``bench`` extra checks.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks"

# script, arguments, lines that must be printed (the machine table and the results table's header)
CASES = {
    "bench_mls": (
        ["--quick", "--profile"],
        [
            "# MLS operators",
            "mean nbrs",
            "Δu RMS err",
            "meshfree_lab fast MLS",
            "target",
            "profile of the compiled build",
            "the solve alone, cache-hot",
        ],
    ),
    "bench_sph": (
        ["--quick", "--no-peer", "--profile"],
        [
            "# SPH Sod shock tube",
            "CPU µs/particle-step",
            "L1 density",
            "L1 pressure",
            "meshfree_lab",
            "targets (run ratio PySPH ÷ ours >= 2",
            "profile of our run",
            "_fused_rates",
        ],
    ),
    "bench_sph2d": (
        ["--quick", "--no-peer"],
        [
            "# SPH in 2D",
            "CPU µs/particle-step",
            "L1 velocity",
            "target (no slower per particle-step",
            "neighbour search s",
            "time per step s",
        ],
    ),
    "bench_scaling": (
        ["--quick"],
        [
            "# Scaling",
            "CPU µs per node",
            "first call CPU s",
            "its page faults",
            "peak +MB",
            "time exponent",
            "first call, N>=1e4",
            "sparse_distance_matrix",
        ],
    ),
    "bench_duct": (
        ["--quick", "--profile"],
        [
            "# Duct flow",
            "curved P2: the reference's settings",
            "max |ψ−ψ_ref| probes",
            "RMS ψ−ψ_ref",
            "graded m=3, ρ=3Δx",
            "graded m=4, ρ=4Δx, fine to r=1",
            "P2/collocation time (target ≥ 1)",
            "target (probe error, NumPy loops;",
            "target (RMS error, NumPy loops;",
            "compiled loops:",
            "SuperLU, rows in node order",
            "GMRES + ILU",
            "Hager–Higham from a random start",
            "where the time goes",
            "profile of one run",
        ],
    ),
    "bench_book": (["--quick"], ["# Execution time of the book", "kernel start s", "total"]),
}


def _run(name, args):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.setdefault(
        "OMP_PROC_BIND", "false"
    )  # quiets Kokkos' start-up advice when pycompadre is present
    return subprocess.run(
        [sys.executable, str(BENCH / f"{name}.py"), *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=120,
    )


@pytest.mark.parametrize("name", sorted(CASES))
def test_benchmark_script_runs(name):
    args, expected = CASES[name]
    proc = _run(name, args)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout
    for text in ("date", "cpu", "numpy", "scipy", "python"):
        assert f"  {text}" in out, f"machine table lacks {text!r}:\n{out[:1500]}"
    for text in expected:
        assert text in out, f"{name} did not print {text!r}:\n{out[-3000:]}"
    assert not re.search(r"\bnan\b", out, flags=re.IGNORECASE), (
        f"{name} printed a NaN:\n{out[-3000:]}"
    )


def test_common_helpers():
    sys.path.insert(0, str(BENCH))
    try:
        import common
    finally:
        sys.path.remove(str(BENCH))
    t = common.time_call(sum, [1, 2, 3], repeat=3)
    assert t.result == 6 and len(t.times) == 3 and t.min <= t.median
    assert common.fit_exponent([1e3, 1e4, 1e5], [1.0, 10.0, 100.0]) == pytest.approx(1.0)
    assert common.fit_exponent([1e3, 1e4], [2.0, 200.0]) == pytest.approx(2.0)
    with pytest.raises(ValueError, match="repeat"):
        common.time_call(sum, [], repeat=0)
    assert common.version_of("numpy") and common.version_of("surely-not-a-distribution-x") is None
