"""The HTML edition's build (``python -m meshfree_lab.edition html``), without a browser.

A two-chapter book made here is built for real (its kernels run): contents, titles,
links between chapters, registry anchors, bundled MathJax, figures, the manifest; a
chapter that raises fails the build and is named with its cell.  What a reader sees
in a browser is checked by tests/test_browser.py.
"""

from __future__ import annotations

import json
import os
import re

import nbformat
import pytest

from meshfree_lab import edition, paper

KERNELSPEC = {"name": "python3", "display_name": "Python 3", "language": "python"}


def _mathjax_available():
    try:
        edition.mathjax_source()
    except (ImportError, FileNotFoundError) as exc:
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI=true but {exc}", pytrace=False)
        pytest.skip(str(exc))


def _notebook(path, cells):
    nb = nbformat.v4.new_notebook(metadata={"kernelspec": KERNELSPEC})
    nb.cells = [
        nbformat.v4.new_markdown_cell(src) if kind == "md" else nbformat.v4.new_code_cell(src)
        for kind, src in cells
    ]
    nbformat.write(nb, path)


# --------------------------------------------------------------------------- pure pieces
def test_record_anchor_is_a_unique_html_id_for_every_record():
    assert edition.record_anchor("eq:1") == "record-eq-1"
    assert edition.record_anchor("eq:8'") == "record-eq-8-prime"
    assert edition.record_anchor("claim:variable-h") == "record-claim-variable-h"
    anchors = [edition.record_anchor(r.id) for r in paper.REGISTRY]
    assert len(set(anchors)) == len(anchors)
    assert all(re.fullmatch(r"record-[A-Za-z0-9_-]+", a) for a in anchors)


def test_chapter_title_is_the_first_heading():
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("x = 1"),
        nbformat.v4.new_markdown_cell("Some text\n\n## 2. The **weak** form of `(11)`\n\n# later"),
        nbformat.v4.new_markdown_cell("# not this one"),
    ]
    assert edition.chapter_title(nb) == "2. The weak form of (11)"
    nb.cells = [nbformat.v4.new_markdown_cell("no heading here")]
    assert edition.chapter_title(nb, default="03_x") == "03_x"


def test_links_to_chapters_point_at_pages():
    page = (
        '<a href="01_delta.ipynb">one</a> <a href="01_delta.ipynb#Sec-1">sec</a> '
        '<a href="07_duct.ipynb">seven</a> <a href="https://example.org/a.ipynb">out</a>'
    )
    out = edition.rewrite_links(page, {"01_delta.ipynb"})
    assert '<a href="01_delta.html">one</a>' in out
    assert '<a href="01_delta.html#Sec-1">sec</a>' in out
    assert "07_duct.ipynb is not written yet" in out and 'href="07_duct' not in out
    assert 'href="https://example.org/a.ipynb"' in out


def test_overview_rows_get_record_anchors_and_missing_records_are_appended():
    recs = (
        paper.Record(id="eq:1", section="2", statement="a"),
        paper.Record(id="eq:8'", section="2", statement="b"),
        paper.Record(id="fig:1", section="3", statement="c < d"),
    )
    page = (
        "<main><table><tbody><tr>\n<td><code>eq:1</code></td><td>2</td></tr>"
        "<tr><td><code>eq:8&#x27;</code></td></tr></tbody></table></main>"
    )
    out, missing = edition.anchor_records(page, recs)
    assert '<tr class="edition-record" id="record-eq-1">' in out
    assert '<tr class="edition-record" id="record-eq-8-prime">' in out
    assert missing == ["fig:1"]
    assert 'id="record-fig-1"' in out and "c &lt; d" in out and out.endswith("</main>")


def test_command_line_has_subcommands(capsys):
    with pytest.raises(SystemExit) as exc:
        edition.main(["--help"])
    assert exc.value.code == 0
    assert "html" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        edition.main([])
    assert exc.value.code == 2
    assert edition.main(["html", "--book", "/nonexistent/book"]) == 2
    assert "not a directory" in capsys.readouterr().err


# --------------------------------------------------------------------------- real builds
@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A two-chapter book, built."""
    _mathjax_available()
    root = tmp_path_factory.mktemp("tiny")
    book = root / "book"
    book.mkdir()
    (book / "data.txt").write_text("3\n")
    _notebook(
        book / "00_intro.ipynb",
        [
            (
                "md",
                "# Intro to *tiny*\n\nSee [the plot](01_plot.ipynb#A-plot) and $x^2$ and\n\n"
                "$$\\int_0^1 x\\,dx = \\tfrac12 \\tag{1}$$",
            ),
            (
                "code",
                "from pathlib import Path\n"
                "n = int(Path('data.txt').read_text())  # cwd is book/\nn",
            ),
        ],
    )
    _notebook(
        book / "01_plot.ipynb",
        [
            ("md", "# A plot\n\nBack to the [intro](00_intro.ipynb)."),
            (
                "code",
                "import matplotlib.pyplot as plt\nfig, ax = plt.subplots()\n"
                "ax.plot([0, 1], [0, 1])\n"
                "ax.set_xlabel('x (dimensionless)')\nplt.show()",
            ),
        ],
    )
    out = root / "html"
    lines = []
    manifest = edition.build_html(book, out, jobs=2, timeout=60, log=lines.append)
    return {"out": out, "manifest": manifest, "log": lines}


def test_tiny_build_has_contents_pages_and_manifest(tiny):
    out, manifest = tiny["out"], tiny["manifest"]
    assert sorted(p.name for p in out.glob("*.html")) == [
        "00_intro.html",
        "01_plot.html",
        "index.html",
    ]
    index = (out / "index.html").read_text(encoding="utf-8")
    assert re.search(
        r'<a href="00_intro.html">Intro to tiny</a>.*<a href="01_plot.html">A plot</a>', index, re.S
    )
    assert json.loads((out / edition.MANIFEST).read_text()) == manifest
    assert [c["title"] for c in manifest["chapters"]] == ["Intro to tiny", "A plot"]
    assert [c["figures"] for c in manifest["chapters"]] == [0, 1]
    assert any(re.match(r"built 2 chapters into .* in \d+\.\d s", line) for line in tiny["log"])


def test_tiny_pages_hold_outputs_links_and_local_mathjax(tiny):
    out = tiny["out"]
    intro = (out / "00_intro.html").read_text(encoding="utf-8")
    plot = (out / "01_plot.html").read_text(encoding="utf-8")
    # executed in book/: the relative path worked, and the result is on the page
    assert re.search(r"In(&nbsp;|\xa0)\[1\]:", intro) and "<pre>3</pre>" in intro
    assert re.search(r'<img [^>]*src="data:image/png;base64,', plot)
    # links between chapters, previous / next
    assert 'href="01_plot.html#A-plot"' in intro and 'href="00_intro.html"' in plot
    assert 'rel="next"' in intro and 'href="01_plot.html"' in intro
    assert 'rel="prev"' in plot and 'rel="next"' not in plot
    # MathJax from the edition itself, and nothing else loaded from outside it
    assert (out / "mathjax" / "MathJax.js").is_file()
    for page in (intro, plot, (out / "index.html").read_text(encoding="utf-8")):
        assert 'src="mathjax/MathJax.js?config=' in page
        external = re.findall(
            r'<(?:script|link|img)\b[^>]*\b(?:src|href)="(?:https?:)?//[^"]*"', page
        )
        assert not external, external
        assert "require.min.js" not in page and "mermaid" not in page.lower()


def test_records_are_anchored_on_the_overview_page(tiny):
    # this book has no 00_overview.ipynb: its first chapter carries the registry anchors
    intro = (tiny["out"] / "00_intro.html").read_text(encoding="utf-8")
    for r in paper.REGISTRY:
        assert f'id="{edition.record_anchor(r.id)}"' in intro, r.id


def test_a_chapter_that_raises_fails_the_build_naming_chapter_and_cell(tmp_path, capsys):
    _mathjax_available()
    book = tmp_path / "book"
    book.mkdir()
    _notebook(book / "00_fine.ipynb", [("md", "# Fine"), ("code", "1 + 1")])
    _notebook(
        book / "01_broken.ipynb",
        [("md", "# Broken"), ("code", "x = 1"), ("code", "y = 2\nassert x == y, 'x is not y'")],
    )
    out = tmp_path / "html"
    assert edition.main(["html", "--book", str(book), "--out", str(out), "--timeout", "60"]) == 1
    err = capsys.readouterr().err
    assert "01_broken.ipynb: cell 2 (In [2]) raised AssertionError: x is not y" in err
    assert "failing line: assert x == y, 'x is not y'" in err
    assert "00_fine" not in err
    assert not out.exists()


def test_build_refuses_to_replace_a_folder_it_did_not_make(tmp_path):
    _mathjax_available()
    (tmp_path / "book").mkdir()
    _notebook(tmp_path / "book" / "00_a.ipynb", [("md", "# A"), ("code", "1")])
    keep = tmp_path / "mine"
    keep.mkdir()
    (keep / "notes.txt").write_text("do not delete")
    with pytest.raises(ValueError, match="not an edition built here"):
        edition.build_html(tmp_path / "book", keep, log=lambda *a: None)
    assert (keep / "notes.txt").read_text() == "do not delete"
