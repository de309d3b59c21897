"""Optional compiled kernels for the loops that NumPy cannot write without temporaries.

The workbook's reference implementation is NumPy and SciPy; every result is defined by it.
The inner loops below run over short, ragged lists — the neighbours of one point — and NumPy
can only vectorise them across points through pair-sized temporary arrays, so their cost is
memory traffic, not arithmetic:

* the radius neighbour search (``neighbors.find_pairs``; ``_search``), a cell list whose pairs
  come out sorted by (i, j) with their displacements, no k-d tree and no sort of the pairs;
* the k nearest search of the support rule ``mls.knn_support`` (``_knn``), rings of cells
  around each point;
* the MLS least-squares solve per point (``_mls``), the same CholeskyQR2 arithmetic as
  ``mls._fast_blocked``, one point at a time in registers and the L1 cache;
* the whole fast MLS build (``mls.shape_functions``, ``method="fast"``; ``_build``): search,
  window and solve in one pass per point that writes only the operators' indices and values.

They are compiled by Numba when it is installed (``pip install -e ".[fast]"``).  Loading
Numba and the cached loops costs a fraction of a second per process, more than the loops save
on small inputs, so by default they run only on large ones (``MIN_POINTS`` points in a search
or an MLS build, ``MIN_PAIRS`` pairs in an MLS solve); ``set_enabled(True)`` or
``MESHFREE_LAB_COMPILED=1`` uses them at every size, ``set_enabled(False)`` or
``MESHFREE_LAB_COMPILED=0`` never.  The search returns exactly the pairs, displacements and
distances of the NumPy path (the same floating-point operations in the same order); the
support radii agree with it to one rounding, and the MLS values to a few units of round-off,
with the same refusals (``tests/test_compiled.py``).
"""

from __future__ import annotations

import importlib.util
import os

__all__ = ["MIN_PAIRS", "MIN_POINTS", "available", "enabled", "set_enabled", "use_for"]

#: by default a search or an MLS build uses the compiled loops from this many points
#: (evaluation points + nodes)
MIN_POINTS = 50_000
#: and an MLS solve from this many pairs
MIN_PAIRS = 500_000

_override = None


def available():
    """True when Numba can be imported (the compiled kernels can run)."""
    return importlib.util.find_spec("numba") is not None


def _setting():
    """True (always), False (never) or None (by size), from ``set_enabled`` or the environment."""
    if _override is not None:
        return _override
    value = os.environ.get("MESHFREE_LAB_COMPILED", "")
    return {"0": False, "1": True}.get(value.strip())


def enabled():
    """True when the compiled kernels may run: Numba is installed and they are not switched
    off (``set_enabled(False)`` or ``MESHFREE_LAB_COMPILED=0``)."""
    return _setting() is not False and available()


def use_for(points=0, pairs=0):
    """True when a computation of this size runs the compiled loop.

    Parameters
    ----------
    points : int
        Points of a neighbour search (evaluation points + nodes).
    pairs : int
        Pairs of an MLS solve.
    """
    setting = _setting()
    if setting is False or not available():
        return False
    return setting is True or points >= MIN_POINTS or pairs >= MIN_PAIRS


def set_enabled(flag):
    """Switch the compiled kernels on at every size (``True``), off (``False``) or back to
    the default (``None``: on for large inputs when Numba is installed, unless the
    environment variable ``MESHFREE_LAB_COMPILED`` says ``0`` (never) or ``1`` (always)).

    Returns the previous setting, so that ``set_enabled(old)`` restores it.
    """
    global _override
    if flag is not None and not isinstance(flag, bool):
        raise TypeError(f"flag must be True, False or None, got {flag!r}")
    old, _override = _override, flag
    return old
