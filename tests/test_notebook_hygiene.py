"""The committed notebooks carry results, not traces of the machine or the moment they ran on.

* no execution metadata in any cell (``metadata.execution``: nbclient's ``iopub.*`` and
  ``shell.execute_reply`` timestamps; ``make execute`` strips them);
* no wall-clock timing printed in an output ("took 1.2 s", "computation: 0.14 s",
  "Wall time: 3 s", a progress bar's "00:12<00:00"): it changes on every run and every machine;
* no machine path (``/work/``, ``/tmp/``, ``/home/``, ``/root/``, ``C:\\Users``) in sources,
  outputs or metadata (image data is not searched).
"""
import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
from tests.reexecute import NOTEBOOKS  # noqa: E402  (the notebooks and the notes notebook)

_NUM_S = r"\d+(?:\.\d+)?\s*(?:s|sec|secs|seconds|ms|min|minutes)\b"
TIMING = re.compile(
    r"\b(?:took|takes|taking|elapsed|wall(?:[- ]clock)?|cpu times?|run ?time|running time"
    r"|timing|computation|compute time|duration|finished|ran)\b[^\n]{0,40}?" + _NUM_S
    + r"|\bin\s+" + _NUM_S + r"(?!\s+of\s+(?:rig|simulated|signal|data))"
    + r"|\btimes?\s*[:=]\s*" + _NUM_S
    + r"|\d+(?:\.\d+)?\s*(?:s|ms)\s+(?:elapsed|wall)"
    + r"|\d\d:\d\d<\d\d:\d\d",
    re.IGNORECASE)
MACHINE_PATH = re.compile(r"/(?:work|tmp|home|root)/|[A-Za-z]:\\\\?Users\\")
#: A float written with nine or more decimals: a raw binary repr, one machine's rounding
FULL_FLOAT = re.compile(r"(?<![\w.])-?\d+\.\d{9,}(?:e[-+]?\d+)?")


def _load(path):
    return json.loads(path.read_text(encoding="utf-8"))


def _text(value):
    return "".join(value) if isinstance(value, list) else str(value)


def _output_texts(cell):
    """The text a reader sees in a cell's outputs: streams, errors and text/* data."""
    for output in cell.get("outputs", []):
        if "text" in output:
            yield _text(output["text"])
        if "traceback" in output:
            yield "\n".join(output["traceback"])
        for mime, value in output.get("data", {}).items():
            if mime.startswith("text/") or mime == "application/json":
                yield _text(value)


def _without_images(cell):
    """The cell as JSON, image data left out (base64 can spell anything)."""
    cell = json.loads(json.dumps(cell))
    for output in cell.get("outputs", []):
        for mime in list(output.get("data", {})):
            if mime.startswith("image/") or mime == "application/pdf":
                del output["data"][mime]
    return json.dumps(cell, ensure_ascii=False)


def _ids(paths):
    return [p.name for p in paths]


def test_there_are_notebooks():
    assert NOTEBOOKS, "no notebooks under notebooks/"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_no_execution_metadata(path):
    cells = [k for k, cell in enumerate(_load(path)["cells"])
             if "execution" in cell.get("metadata", {})]
    assert not cells, (f"{path.name}: execution metadata (metadata.execution) in cells {cells}; "
                       f"run `python scripts/strip_execution_metadata.py {path.relative_to(ROOT)}`")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_no_wall_clock_timing_in_outputs(path):
    found = []
    for k, cell in enumerate(_load(path)["cells"]):
        for text in _output_texts(cell):
            for line in text.splitlines():
                if TIMING.search(line):
                    found.append(f"cell {k}: {line.strip()[:120]!r}")
    assert not found, f"{path.name}: wall-clock timing printed in outputs: " + "; ".join(found)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_no_machine_paths(path):
    nb = _load(path)
    found = []
    for k, cell in enumerate(nb["cells"]):
        text = _without_images(cell)
        for m in MACHINE_PATH.finditer(text):
            found.append(f"cell {k}: ...{text[max(0, m.start() - 40):m.end() + 40]}...")
    for m in MACHINE_PATH.finditer(json.dumps(nb.get("metadata", {}))):
        found.append(f"notebook metadata: {m.group(0)}")
    assert not found, f"{path.name}: machine paths: " + "; ".join(found)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_no_full_precision_float_in_what_is_compared(path):
    """Glued values and checked outputs hold the numbers a reader sees, not a full binary repr
    (glue keeps six significant digits: ``ehlib.report.tables.GLUE_DIGITS``)."""
    found = []
    for k, cell in enumerate(_load(path)["cells"]):
        checked = "nbval-check-output" in cell.get("metadata", {}).get("tags", [])
        for output in cell.get("outputs", []):
            for mime, value in output.get("data", {}).items():
                if mime.endswith("record/text/plain") or (checked and mime.startswith("text/")):
                    found += [f"cell {k}: {m}" for m in FULL_FLOAT.findall(_text(value))]
    assert not found, f"{path.name}: full-precision floats: " + ", ".join(found[:10])


@pytest.mark.parametrize("line, timing", [
    ("lifted eigenvalue computation: 0.14 s for N = 200, order 18", True),
    ("identification took 2.3 s", True),
    ("Wall time: 1.52 s", True),
    ("CPU times: user 1.2 s, sys: 10 ms, total: 1.21 s", True),
    ("done in 12 s", True),
    ("elapsed 0.8 s", True),
    ("100%|##########| 200/200 [00:12<00:00, 16.1it/s]", True),
    ("sample_time                 0.5e-3           s   ", False),
    ("coil_time_constant          0.2e-3           s   ", False),
    ("10 s of rig time, 20000 samples", False),
    ("the error settles within 0.2 s of the cam's lift", False),
    ("max error 125 um, rms 22 um", False),
])
def test_timing_pattern(line, timing):
    assert bool(TIMING.search(line)) == timing, line


@pytest.mark.parametrize("text, machine", [
    ("/work/main/data/cam.csv", True), ("saved to /tmp/x.png", True),
    ("/home/alice/ehlib", True), ("/root/.cache", True), (r"C:\\Users\\bob", True),
    ("data/cam.csv", False), ("../book/notation.md", False), ("m/s", False),
])
def test_machine_path_pattern(text, machine):
    assert bool(MACHINE_PATH.search(text)) == machine, text


# --------------------------------------------------------------------------------------------
# What is shown teaches: short visible cells, no empty section, no sentence said twice

#: A code cell a reader sees holds at most this many lines, none wider than the page.
CELL_LINES, CELL_WIDTH = 15, 100
#: The one cell tagged ``procedure`` (chapter 6: one iteration of ``run_iteration`` in library
#: calls, which issue 40 asks to see whole, in one cell) may hold this many.
PROCEDURE_TAG, PROCEDURE_LINES = "procedure", 30


def _visible_code(nb, with_tags=False):
    for k, cell in enumerate(nb["cells"]):
        tags = cell.get("metadata", {}).get("tags", [])
        if cell["cell_type"] == "code" and not {"remove-cell", "remove-input"} & set(tags):
            yield (k, _text(cell["source"]), tags) if with_tags else (k, _text(cell["source"]))


def test_one_cell_of_the_book_is_the_procedure():
    """The longer limit is for one cell, not a way around the short ones."""
    tagged = [(p.name, k) for p in NOTEBOOKS for k, cell in enumerate(_load(p)["cells"])
              if PROCEDURE_TAG in cell.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1 and tagged[0][0] == "06-first-iteration.ipynb", tagged


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_visible_code_cells_are_short_and_fit_the_page(path):
    found = []
    for k, source, tags in _visible_code(_load(path), with_tags=True):
        lines = [line for line in source.splitlines() if line.strip()]
        wide = [line for line in lines if len(line) > CELL_WIDTH]
        most = PROCEDURE_LINES if PROCEDURE_TAG in tags else CELL_LINES
        if len(lines) > most or wide:
            found.append(f"cell {k}: {len(lines)} lines, {len(wide)} wider than {CELL_WIDTH}")
    assert not found, (f"{path.name}: visible code cells to move into ehlib or shorten "
                       f"(at most {CELL_LINES} lines of {CELL_WIDTH} characters): {found}")


def _markdown_lines(nb):
    """Every markdown line of the notebook, in order, with its cell index (outside fences)."""
    for k, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "markdown":
            yield k, None                    # a code cell between two markdown cells
            continue
        fence = False
        for line in _text(cell["source"]).splitlines():
            if line.lstrip().startswith(("```", ":::")):
                fence = not fence
            if not fence:
                yield k, line


def empty_sections(nb):
    """Headings followed by another heading with nothing but blank lines between (a section
    with no content); a code cell in between is content."""
    found, last = [], None
    for k, line in _markdown_lines(nb):
        if line is None:
            last = None
            continue
        if re.match(r"#{1,6} ", line):
            if last is not None:
                found.append(f"cell {k}: {last!r} is followed directly by {line.strip()!r}")
            last = line.strip()
        elif line.strip() and not re.match(r"\(.+\)=$", line.strip()):
            last = None
    return found


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_no_section_is_empty(path):
    found = empty_sections(_load(path))
    assert not found, f"{path.name}: empty sections: {found}"


def test_the_empty_section_check_fires():
    nb = {"cells": [{"cell_type": "markdown", "source": "## The second iteration of each design\n\n"},
                    {"cell_type": "markdown", "source": "(fig-8)=\n## Figure 8\ntext"}]}
    assert len(empty_sections(nb)) == 1
    nb["cells"].insert(1, {"cell_type": "code", "source": "x = 1", "outputs": []})
    assert not empty_sections(nb)


def _sentences(text):
    text = re.sub(r"\{[a-z:]+\}`[^`]*`", "X", text)          # roles: glue, doc, ref
    text = re.sub(r"\$[^$]*\$", "X", text)
    return [s.strip() for s in re.split(r"(?<=[.;:])\s+", " ".join(text.split()))]


def repeated_sentences(texts, words=9):
    """Sentences of at least ``words`` words that occur more than once over ``texts`` (name ->
    prose), with where."""
    seen, found = {}, []
    for name, text in texts.items():
        for sentence in _sentences(text):
            if len(sentence.split()) < words or not sentence.endswith("."):
                continue                     # a lead-in ("For the design:") is not a sentence
            key = sentence.lower().rstrip(".;:")
            if key in seen:
                found.append(f"{sentence[:90]!r} in {seen[key]} and {name}")
            seen.setdefault(key, name)
    return found


def _prose(path):
    nb = _load(path)
    return "\n".join(_text(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")


def test_no_sentence_is_said_twice_in_the_book():
    texts = {p.name: _prose(p) for p in NOTEBOOKS}
    texts.update({p.name: p.read_text() for p in (ROOT / "book").glob("*.md")})
    found = repeated_sentences(texts)
    assert not found, "sentences said more than once (say it once, refer to it): " + "; ".join(found)


def test_the_repeated_sentence_check_fires():
    line = "What fails is the model, not the control law, on this rig of ours."
    assert len(repeated_sentences({"a": line, "b": "Other words. " + line})) == 1
    assert not repeated_sentences({"a": line, "b": "What fails is the model."})


def test_consecutive_stream_outputs_are_joined_into_one():
    """scripts/strip_execution_metadata.py joins the kernel's chunks of one stream (they differ
    from run to run), so that a re-executed notebook is the same file."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "strip", ROOT / "scripts" / "strip_execution_metadata.py")
    strip = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(strip)
    outs = [{"output_type": "stream", "name": "stdout", "text": "a = 1"},
            {"output_type": "stream", "name": "stdout", "text": ["\n", "b = 2\n"]},
            {"output_type": "stream", "name": "stderr", "text": "warning\n"},
            {"output_type": "display_data", "data": {}},
            {"output_type": "stream", "name": "stdout", "text": "c\n"}]
    joined = strip.join_streams(outs)
    assert [o.get("name") for o in joined] == ["stdout", "stderr", None, "stdout"]
    assert joined[0]["text"] == "a = 1\nb = 2\n"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_a_named_figure_is_its_cell_only_output(path):
    """A cell whose figure has a name (``mystnb.figure.name``) shows only that figure: every
    further result (an expression's value, such as the axes a plot returns) would carry the same
    name, which the strict book build refuses as a duplicate target."""
    found = []
    for k, cell in enumerate(_load(path)["cells"]):
        name = cell.get("metadata", {}).get("mystnb", {}).get("figure", {}).get("name")
        shown = [o for o in cell.get("outputs", [])
                 if o.get("output_type") in ("display_data", "execute_result")]
        if name and len(shown) != 1:
            found.append(f"cell {k} ({name}): {len(shown)} results; end its last line with ';'")
    assert not found, f"{path.name}: " + "; ".join(found)
