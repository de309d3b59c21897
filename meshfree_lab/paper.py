"""The paper registry: one record per numbered equation, kernel, figure and claim.

Each record says what the paper states, which library function implements it,
which test verifies it, which chapter teaches it, and the verdict:

``"holds"``
    the statement is right as printed;
``"holds-with-convention"``
    right once a convention the paper leaves unstated is fixed (``paper_says``,
    ``correct`` and ``evidence`` say which);
``"erratum"``
    wrong as printed: ``paper_says`` quotes it, ``correct`` gives the right form and
    ``evidence`` the check (a symbolic derivation or a numerical experiment);
``"todo"``
    not yet verified.

The records live in ``meshfree_lab/records/``, one module per chapter, so that each
chapter owns its records; this module gathers them into ``REGISTRY``.
The paper is J. H. Lee, "무요소 계산법의 발전과 전개" (Development of meshfree
particle methods), Sookmyung Women's University, 2005 (see ``CITATION`` below).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

__all__ = [
    "Record", "REGISTRY", "VERDICTS", "record", "records", "counts", "resolve", "as_markdown", "CITATION",
]

VERDICTS = ("todo", "holds", "holds-with-convention", "erratum")

CITATION = (
    "Jin Ho Lee, \"무요소 계산법의 발전과 전개\" (Development of meshfree particle methods), "
    "Division of Mathematics and Statistics, Sookmyung Women's University; "
    "received 16 September 2005, accepted November 2005."
)


@dataclass(frozen=True)
class Record:
    """One verified statement of the paper.

    Attributes
    ----------
    id : str
        ``"eq:6"``, ``"eq:8'"``, ``"kernel:cubic"``, ``"fig:1"``, ``"claim:..."``, ``"ref:..."``.
    section : str
        Section of the paper, e.g. ``"2"`` or ``"3.1"``.
    statement : str
        One line in English: what the paper states.
    implementation : str
        Dotted path of the library object, e.g. ``"meshfree_lab.kernels.CubicSpline"``.
    test : str
        pytest node id, e.g. ``"tests/test_kernels.py::test_normalisation"``.
    notebook : str
        Chapter file name in ``book/``, e.g. ``"01_delta_and_kernels.ipynb"``.
    verdict : str
        One of ``VERDICTS``.
    paper_says, correct, evidence : str
        Required for conventions and errata: the printed form, the right form, the check.
    impact : str
        For errata: why it matters to someone implementing the formula.
    """

    id: str
    section: str
    statement: str
    implementation: str = ""
    test: str = ""
    notebook: str = ""
    verdict: str = "todo"
    paper_says: str = ""
    correct: str = ""
    evidence: str = ""
    impact: str = ""

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"record {self.id}: verdict must be one of {VERDICTS}")


def _gather():
    from meshfree_lab.records import MODULES

    out = []
    for name in MODULES:
        mod = importlib.import_module(f"meshfree_lab.records.{name}")
        out.extend(mod.RECORDS)
    ids = [r.id for r in out]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"duplicate registry ids: {dup}")
    return tuple(out)


REGISTRY: tuple[Record, ...] = _gather()
_BY_ID = {r.id: r for r in REGISTRY}


def record(id):
    """The record with this id (``KeyError`` lists close ids if there is none)."""
    try:
        return _BY_ID[id]
    except KeyError:
        close = [k for k in _BY_ID if k.split(":")[0] == str(id).split(":")[0]]
        raise KeyError(f"no registry record {id!r}; records of that kind: {close}") from None


def records(verdict=None, notebook=None, prefix=None):
    """Records filtered by verdict, notebook and/or id prefix (e.g. ``"eq:"``)."""
    out = REGISTRY
    if verdict is not None:
        out = tuple(r for r in out if r.verdict == verdict)
    if notebook is not None:
        out = tuple(r for r in out if r.notebook == notebook)
    if prefix is not None:
        out = tuple(r for r in out if r.id.startswith(prefix))
    return out


def counts():
    """Number of records per verdict, as a dict (every verdict present)."""
    c = {v: 0 for v in VERDICTS}
    for r in REGISTRY:
        c[r.verdict] += 1
    return c


def resolve(dotted):
    """Import and return the object at a dotted path such as ``meshfree_lab.kernels.Gaussian``."""
    parts = dotted.split(".")
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ModuleNotFoundError:
            continue
        for attr in parts[k:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(f"cannot import {dotted!r}")


_MARKDOWN_SPECIAL = str.maketrans({c: "\\" + c for c in "\\`*_[]|<>$#"})


def as_markdown(text):
    """Escape a record's plain text for a Markdown cell or table (|x|, Ψ_I, [13], $ stay literal)."""
    return str(text).translate(_MARKDOWN_SPECIAL)
