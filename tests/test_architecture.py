"""The import rules of ARCHITECTURE.md: imports point down the flow of data, references never
import a method they check, and no computing module imports the book's support code."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "meshfree_lab"

FOUNDATIONS = {
    "validation",
    "_checks",
    "kernels",
    "nodes",
    "neighbors",
    "rates",
    "quadrature",
    "geometry",
    "small_linalg",
    "compiled",
    "compiled._search",
    "compiled._knn",
    "compiled._mls",
    "compiled._build",
    "compiled._prefetch",
}
APPROXIMATIONS = {
    "mls",
    "mls_space",
    "sph.approximation",
    "sph.correction",
    "sph.density",
    "sph.errors",
}
METHODS = {
    "galerkin",
    "boundary_conditions",
    "collocation",
    "sph.equations",
    "sph.viscosity",
    "sph.physical_viscosity",
    "sph.state",
    "sph.boundaries",
    "sph._neighbour_list",
    "sph.model",
    "sph.time_loop",
    "sph.integrate",
}
# sph.shock_tube_sod, sph.tensile and sph.riemann are the old import paths of problems.* and
# reference.riemann (aliases), so they sit where a problem may import a reference
PROBLEMS = {"problems", "problems.duct", "sph", "sph.shock_tube_sod", "sph.tensile", "sph.riemann"}
REFERENCES = {"reference", "reference.exact", "reference.fem", "reference.riemann"}
REGISTRY = {"paper", "records"}
SUPPORT = {"plotting", "explorers", "exercises", "edition", "tools"}
KIT = {"verify"}  # the verification kit: runs any code, the workbook's methods included

LAYERS = [FOUNDATIONS, APPROXIMATIONS, METHODS, PROBLEMS]
ALLOWED = {
    **{m: set().union(*LAYERS[: k + 1]) for k, layer in enumerate(LAYERS) for m in layer},
    **{m: set(FOUNDATIONS) for m in REFERENCES},
}
for m in PROBLEMS:  # a problem driver measures its errors against a reference
    ALLOWED[m] |= REFERENCES


def _module_name(path):
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"]
    return ".".join(parts)


def _group(name):
    """The registered unit of a module: itself, or its top package (records.*, exercises.*)."""
    for unit in sorted(set(ALLOWED) | REGISTRY | SUPPORT | KIT, key=len, reverse=True):
        if (
            name == unit
            or name.startswith(unit + ".")
            and unit in REGISTRY | SUPPORT | KIT | {"problems"}
        ):
            return unit
    return None


def _imports(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.ImportFrom)
            and node.module
            and node.module.startswith("meshfree_lab")
        ):
            base = node.module[len("meshfree_lab") :].lstrip(".")
            for alias in node.names:
                full = f"{base}.{alias.name}" if base else alias.name
                out.add(full if _group(full) else base)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("meshfree_lab."):
                    out.add(alias.name[len("meshfree_lab.") :])
    return {m for m in out if m}


MODULES = sorted(p for p in PACKAGE.rglob("*.py") if _module_name(p))


def test_every_module_belongs_to_a_layer():
    unplaced = [_module_name(p) for p in MODULES if _group(_module_name(p)) is None]
    assert not unplaced, f"modules missing from the layers of ARCHITECTURE.md: {unplaced}"


@pytest.mark.parametrize("path", MODULES, ids=_module_name)
def test_imports_follow_the_layers(path):
    me = _group(_module_name(path))
    bad = []
    for target in sorted(_imports(path)):
        unit = _group(target)
        if unit is None or unit == me:
            continue
        if me in SUPPORT or me in KIT and unit not in SUPPORT:
            continue  # book support may use anything; the kit anything that computes
        if unit in SUPPORT:
            bad.append(f"{target} (book support code) is imported by a computing module")
        elif unit in KIT:
            bad.append(f"{target}: the verification kit is imported by no computing module")
        elif me in REGISTRY:
            if unit not in REGISTRY:
                bad.append(f"{target}: the registry names code by dotted path, it imports none")
        elif unit in REGISTRY:
            bad.append(f"{target}: computing modules do not import the registry")
        elif unit not in ALLOWED[me]:
            what = (
                "a reference imports a method it may check"
                if me in REFERENCES
                else "imports point down the flow"
            )
            bad.append(f"{target}: {what}")
    assert not bad, f"meshfree_lab.{_module_name(path)}: " + "; ".join(bad)


def test_the_rule_catches_a_reference_that_imports_a_method(tmp_path, monkeypatch):
    fake = PACKAGE / "reference" / "fem.py"
    planted = tmp_path / "fem.py"
    planted.write_text(
        fake.read_text(encoding="utf-8") + "\nfrom meshfree_lab.collocation import solve_poisson\n"
    )
    assert "collocation.solve_poisson" in _imports(planted) or "collocation" in _imports(planted)
    target = next(t for t in _imports(planted) if t.startswith("collocation"))
    assert _group(target) == "collocation" and "collocation" not in ALLOWED["reference.fem"]


def test_only_the_compiled_kernels_import_numba():
    """Numba is optional: nothing outside ``compiled/_*.py`` may import it."""
    bad = []
    for path in MODULES:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
                if isinstance(node, ast.ImportFrom)
                else []
            )
            if any(n.split(".")[0] == "numba" for n in names):
                bad.append(_module_name(path))
    assert set(bad) <= {
        "compiled._search",
        "compiled._knn",
        "compiled._mls",
        "compiled._build",
        "compiled._prefetch",
    }


def test_the_compiled_loops_import_nothing_outside_compiled():
    """``compiled`` is optional and self-contained (ARCHITECTURE.md): its modules import
    nothing of the package but each other, so the rest can import it without a cycle."""
    outside = {
        _module_name(path): sorted(m for m in _imports(path) if m.split(".")[0] != "compiled")
        for path in MODULES
        if _module_name(path).split(".")[0] == "compiled"
    }
    assert {name: deps for name, deps in outside.items() if deps} == {}
