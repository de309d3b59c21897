"""The paper registry: complete, consistent, and pointing at code, tests and chapters that exist."""

import ast
from pathlib import Path

import pytest

from meshfree_lab import paper

ROOT = Path(__file__).resolve().parents[1]

REQUIRED_IDS = (
    [f"eq:{k}" for k in range(1, 18)]
    + ["eq:8'", "eq:10'", "kernel:gaussian", "kernel:cubic", "kernel:quartic", "kernel:kimkim",
       "fig:1", "fig:2", "claim:truncation-random", "claim:truncation-quasi-random",
       "claim:moment-matrix-invertible"]
)


def _test_functions(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.ClassDef):
            for sub in node.body:
                if isinstance(sub, ast.FunctionDef):
                    names.add(f"{node.name}::{sub.name}")
    return names


def test_every_numbered_equation_figure_and_kernel_has_a_record():
    ids = {r.id for r in paper.REGISTRY}
    missing = [i for i in REQUIRED_IDS if i not in ids]
    assert not missing, f"registry lacks records {missing}"


def test_record_lookup():
    assert paper.record("eq:6").section == "2"
    with pytest.raises(KeyError, match="eq:"):
        paper.record("eq:99")


@pytest.mark.parametrize("rec", [r for r in paper.REGISTRY if r.verdict != "todo"], ids=lambda r: r.id)
def test_verified_records_point_at_existing_code_tests_and_notebooks(rec):
    assert rec.statement, "a record needs a one-line statement"
    assert rec.implementation, f"{rec.id}: no implementation"
    paper.resolve(rec.implementation)  # raises if it does not exist
    assert "::" in rec.test, f"{rec.id}: test must be a pytest node id file::function"
    file, func = rec.test.split("::", 1)
    path = ROOT / file
    assert path.is_file(), f"{rec.id}: test file {file} does not exist"
    assert func.split("[")[0] in _test_functions(path), f"{rec.id}: {rec.test} does not exist"
    assert (ROOT / "book" / rec.notebook).is_file(), f"{rec.id}: notebook {rec.notebook} missing"
    if rec.verdict in ("erratum", "holds-with-convention"):
        assert rec.paper_says and rec.correct and rec.evidence, (
            f"{rec.id}: {rec.verdict} needs paper_says, correct and evidence")


def test_counts_add_up():
    c = paper.counts()
    assert sum(c.values()) == len(paper.REGISTRY)
    assert set(c) == set(paper.VERDICTS)


def test_reference_list_transcription():
    """The transcribed list has entries 1-29 and every citation in the text points at one of them."""
    from meshfree_lab.records import references as refs

    assert sorted(refs.REFERENCE_LIST) == list(range(1, 30))
    for section, numbers, topic in refs.CITATIONS:
        assert numbers and all(n in refs.REFERENCE_LIST for n in numbers), (section, topic)
    # the citation errata name entries whose own titles contradict the claim they support
    assert "hierarchical partition of unity" in refs.REFERENCE_LIST[14][1].lower()
    assert "reproducing kernel particle methods" == refs.REFERENCE_LIST[17][1].lower()
    assert refs.REFERENCE_LIST[4][2] == 1997 and refs.REFERENCE_LIST[3][2] == 1994
    assert refs.REFERENCE_LIST[10][2] == 1977  # six years before Monaghan & Gingold (1983)
    assert 24 in refs.REFERENCE_LIST and refs.REFERENCE_LIST[24][2] is None  # the merged entry
    for r in paper.records(prefix="ref:"):
        assert r.verdict != "todo" and r.evidence, r.id


def test_every_erratum_says_why_it_matters():
    missing = [r.id for r in paper.records(verdict="erratum") if not r.impact]
    assert not missing, f"errata without an impact statement: {missing}"


def test_no_record_is_left_unverified():
    """100 % coverage: every record has a verdict other than todo, a test and a chapter."""
    open_records = [r.id for r in paper.REGISTRY if r.verdict == "todo" or not r.test or not r.notebook]
    assert not open_records, f"records without a verdict, a test or a chapter: {open_records}"
