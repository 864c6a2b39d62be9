"""The code a reader sees teaches how a result is made: every name a visible cell uses is defined
where the reader can see it (in a visible cell, or by an import), and no visible line is cut at
the page's right edge.

A cell is *removed* when its tags include ``remove-cell`` or ``remove-input`` (the book shows
neither its code nor, for ``remove-cell``, its output); ``hide-input`` cells are visible (one
click opens them). Python builtins and IPython's display names need no definition.
"""
import ast
import builtins
import json
import pathlib

import pytest

from tests.reexecute import NOTEBOOKS

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: The widest visible code line, in characters (the book's code column shows 88 at 1280 px).
WIDEST = 88
REMOVED = {"remove-cell", "remove-input"}
KNOWN = set(dir(builtins)) | {"display", "get_ipython", "In", "Out"}


def _cells(path):
    nb = json.loads((ROOT / path).read_text(encoding="utf-8"))
    for k, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            source = "".join(cell["source"])
            removed = bool(REMOVED & set(cell.get("metadata", {}).get("tags", [])))
            yield k, source, removed


def _defined(tree):
    """Names a cell binds: assignments, imports, functions, classes, loop and with targets."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
            out.add(node.id)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            out |= {(a.asname or a.name).split(".")[0] for a in node.names}
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(node.name)
        elif isinstance(node, ast.arg):
            out.add(node.arg)
        elif isinstance(node, ast.ExceptHandler) and node.name:
            out.add(node.name)
    return out


def _used(tree):
    return {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}


def _parse(source):
    # IPython magics and shell escapes are not Python
    lines = [line for line in source.splitlines() if not line.lstrip().startswith(("%", "!"))]
    return ast.parse("\n".join(lines))


def hidden_names(path):
    """``(cell, name)`` for each name a visible cell uses that only a removed cell defines."""
    seen_visible, seen_removed, out = set(), set(), []
    for k, source, removed in _cells(path):
        tree = _parse(source)
        if removed:
            seen_removed |= _defined(tree)
            continue
        mine = _defined(tree)
        for name in sorted(_used(tree) - mine - seen_visible - KNOWN):
            if name in seen_removed:
                out.append((k, name))
        seen_visible |= mine
    return out


def long_lines(path):
    """``(cell, line)`` for each visible code line wider than :data:`WIDEST`."""
    return [(k, line) for k, source, removed in _cells(path) if not removed
            for line in source.splitlines() if len(line) > WIDEST]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_no_visible_cell_uses_a_name_defined_only_in_a_removed_cell(path):
    assert not hidden_names(path), hidden_names(path)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_no_visible_code_line_is_wider_than_the_page(path):
    assert not long_lines(path), long_lines(path)


def test_the_checks_catch_what_they_say(tmp_path):
    nb = {"cells": [
        {"cell_type": "code", "source": "import numpy as np\nx = np.ones(3)",
         "metadata": {"tags": ["remove-cell"]}},
        {"cell_type": "code", "source": "y = 2\nprint(x + y, len('a'))\n" + "z = 1" + " " * 90,
         "metadata": {}}]}
    path = tmp_path / "nb.ipynb"
    path.write_text(json.dumps(nb))
    assert hidden_names(path) == [(1, "x")]
    assert len(long_lines(path)) == 1


def _glued_texts(path):
    from tests import claims

    glue, _ = claims.claims(json.loads((ROOT / path).read_text(encoding="utf-8")))
    return glue


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_no_glued_text_carries_raw_markdown(path):
    """Glued text is shown as it is: a Markdown mark inside it (``*holds*``) reaches the page
    as raw asterisks."""
    raw = {name: text for name, text in _glued_texts(path).items()
           if isinstance(text, str) and ("*" in text or "`" in text)}
    assert not raw, raw


_GLUE_AT_START = __import__("re").compile(r"^\{glue:text\}`(?:[^`:]+?::)?(\w+)(?::[^`]*)?`")


def empty_openings(path):
    """``(cell, name)`` for each Markdown paragraph of a notebook that opens with glued text
    whose value is empty (the page shows the paragraph with nothing before its next words)."""
    import ast as _ast

    nb = json.loads((ROOT / path).read_text(encoding="utf-8"))
    glue = _glued_texts(path)
    out = []
    for k, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "markdown":
            continue
        for paragraph in "".join(cell["source"]).split("\n\n"):
            m = _GLUE_AT_START.match(paragraph.strip())
            if not m or m.group(1) not in glue:
                continue
            try:
                value = _ast.literal_eval(glue[m.group(1)])
            except (ValueError, SyntaxError):
                value = glue[m.group(1)]
            if isinstance(value, str) and not value.strip():
                out.append((k, m.group(1)))
    return out


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_no_paragraph_opens_with_empty_glued_text(path):
    """A sentence glued in only when it has something to say (``rows_shared``) must not open a
    paragraph: when it is empty the paragraph opens with a gap (issue 40)."""
    assert not empty_openings(path), empty_openings(path)


#: The longest chapter page, in characters of the text a reader sees (issue 40: chapters of 55-60k
#: characters were split). The browser check measures the same on the rendered pages.
LONGEST_PAGE = 30_000
_GLUE = __import__("re").compile(r"\{glue:text\}`(?:[^`:]+?::)?(\w+)(?::[^`]*)?`")
_TAG = __import__("re").compile(r"<[^>]+>")
HIDDEN_INPUT = {"remove-cell", "remove-input", "hide-input"}
HIDDEN_OUTPUT = {"remove-cell", "remove-output", "hide-output"}


def page_text(path):
    """The text of a notebook's page as a reader sees it, approximately: its Markdown with every
    glued value in place, the code of its visible cells and their shown text outputs (streams,
    tables as text, plain values; not figures, not the glue's own outputs)."""
    import ast as _ast

    nb = json.loads((ROOT / path).read_text(encoding="utf-8"))
    glue = _glued_texts(path)

    def value(m):
        v = glue.get(m.group(1), "")
        try:
            v = _ast.literal_eval(v) if isinstance(v, str) else v
        except (ValueError, SyntaxError):
            pass
        return str(v)

    parts = []
    for cell in nb["cells"]:
        source = "".join(cell["source"])
        if cell["cell_type"] == "markdown":
            parts.append(_GLUE.sub(value, source))
            continue
        tags = set(cell.get("metadata", {}).get("tags", []))
        if not tags & HIDDEN_INPUT:
            parts.append(source)
        if tags & HIDDEN_OUTPUT:
            continue
        for out in cell.get("outputs", []):
            if "scrapbook" in out.get("metadata", {}):
                continue
            if out.get("output_type") == "stream":
                parts.append("".join(out["text"]))
                continue
            data = out.get("data", {})
            if "text/html" in data:
                parts.append(_TAG.sub(" ", "".join(data["text/html"])))
            elif "text/plain" in data and not any(k.startswith("image/") for k in data):
                parts.append("".join(data["text/plain"]))
    return " ".join(" ".join(parts).split())


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_no_page_is_longer_than_a_chapter_should_be(path):
    """No chapter's page shows more than :data:`LONGEST_PAGE` characters of text (issue 40)."""
    n = len(page_text(path))
    assert n <= LONGEST_PAGE, f"{path.name}: {n} characters of text on its page"
