"""Execution time of each chapter of the book (book/*.ipynb).

Every notebook is executed in a fresh ``python3`` kernel by nbclient (the engine of
nbconvert's ExecutePreprocessor) with the working directory book/, as nbval and a reader
run it; nothing is written back.  The table gives, per chapter, the number of code cells,
the kernel start-up, the execution time of the cells, the slowest cell and the total; the
last line sums the chapters.  The design budget is 60 s per chapter.

    python benchmarks/bench_book.py                 # every chapter (a few minutes)
    python benchmarks/bench_book.py 03 07           # chapters whose file name contains 03 or 07
    python benchmarks/bench_book.py --quick         # the first code cells of the overview only
"""

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import glob  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

from common import print_machine, print_table  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
BOOK = os.path.join(os.path.dirname(HERE), "book")
BUDGET_S = 60.0


def execute(path, max_code_cells=None, timeout=600):
    """Execute one notebook.

    Returns (code cells, kernel start-up s, cells s, slowest cell s, its index, error or None).
    """
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    if max_code_cells is not None:
        kept, n_code = [], 0
        for cell in nb.cells:
            if cell.cell_type == "code":
                if n_code == max_code_cells:
                    break
                n_code += 1
            kept.append(cell)
        nb.cells = kept
    code = [i for i, c in enumerate(nb.cells) if c.cell_type == "code"]
    client = NotebookClient(
        nb, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": BOOK}}
    )
    cell_times = []
    error = None
    t0 = time.perf_counter()
    with client.setup_kernel():
        t_start = time.perf_counter() - t0
        for i in code:
            t = time.perf_counter()
            try:
                client.execute_cell(nb.cells[i], i)
            except Exception as exc:  # CellExecutionError, timeouts
                last = re.sub(r"\x1b\[[0-9;]*m", "", str(exc)).strip().splitlines()[-1]
                error = f"cell {i}: {type(exc).__name__}: {last[:100]}"
                cell_times.append(time.perf_counter() - t)
                break
            cell_times.append(time.perf_counter() - t)
    slow = max(range(len(cell_times)), key=cell_times.__getitem__) if cell_times else None
    return (
        len(code),
        t_start,
        sum(cell_times),
        cell_times[slow] if cell_times else 0.0,
        code[slow] if slow is not None else None,
        error,
    )


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "chapters", nargs="*", help="substrings of the notebook file names (default: all)"
    )
    ap.add_argument(
        "--quick",
        action="store_true",
        help="execute only the first two code cells of the first chapter (the smoke test)",
    )
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per cell")
    args = ap.parse_args(argv)
    files = sorted(glob.glob(os.path.join(BOOK, "*.ipynb")))
    if args.chapters:
        files = [f for f in files if any(s in os.path.basename(f) for s in args.chapters)]
    if args.quick:
        files = files[:1]
    if not files:
        print(f"no notebook matched in {BOOK}", file=sys.stderr)
        return 2

    print_machine(
        "Execution time of the book's chapters (nbclient, cwd book/)",
        peers=("nbclient", "nbconvert", "ipykernel", "matplotlib", "scikit-fem", "sympy"),
    )
    rows, total, failed = [], 0.0, []
    for path in files:
        name = os.path.basename(path)
        n, t_start, t_cells, t_slow, i_slow, err = execute(
            path, max_code_cells=2 if args.quick else None, timeout=args.timeout
        )
        wall = t_start + t_cells
        total += wall
        status = "error: " + err if err else ("over budget" if wall > BUDGET_S else "ok")
        if err:
            failed.append(name)
        rows.append(
            [
                name + (" (2 cells)" if args.quick else ""),
                n,
                t_start,
                t_cells,
                f"{t_slow:.2f} (cell {i_slow})",
                wall,
                status,
            ]
        )
        print(f"  {name}: {wall:.1f} s", flush=True)
    rows.append(
        [
            "total",
            sum(r[1] for r in rows),
            sum(r[2] for r in rows),
            sum(r[3] for r in rows),
            "",
            total,
            f"{len(failed)} failed" if failed else "ok",
        ]
    )
    print()
    print_table(
        [
            ("chapter", ""),
            ("code cells", "d"),
            ("kernel start s", ".2f"),
            ("cells s", ".2f"),
            ("slowest cell s", ""),
            ("total s", ".2f"),
            ("status", ""),
        ],
        rows,
        title=f"chapter execution times (budget {BUDGET_S:.0f} s each)",
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
