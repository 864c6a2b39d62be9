"""The built book as a reader meets it: every page opened in headless Chromium.

Run by ``make browser`` (part of ``make test``) after the strict book build; it needs
``_build/html`` and a Chromium (``$CHROMIUM``, else ``chromium`` on PATH). Not collected with the
unit tests (file name).
Checks: no console errors or failed requests, every image loads, equations are typeset, the
paper's Figures 1-9 and Table 1 each appear exactly once, the navigation reaches every chapter;
in the text a reader sees: no NaN, no raw LaTeX (``$``, ``\\mu``, ``\\\\`` outside MathJax and
code), every ``{glue}`` resolved, the paper's equations (1)-(16) each tagged exactly once in the
book, each chapter numbered as its paper section (file prefix) or not at all, no table cell cut
short, no glue printout left visible, and every reference to a figure printed as its number.
At 1280 px: no empty section (a heading running into the next), every display equation fits or
scrolls inside its column, no figure text below 9 pt as displayed (each PNG records its smallest
text, see ``test_figure_text_is_at_least_9_pt_as_displayed``), no table column that is constant;
in the API reference every parameter and attribute entry one name with its type, and every
citation by author and year. Each of these checks has a self-test on a synthetic page that shows
it firing.
A screenshot of the Table 1 page is saved as ``_build/table1.png``.
"""
import collections
import functools
import http.server
import json
import os
import pathlib
import re
import shutil
import threading

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
CHROMIUM = os.environ.get("CHROMIUM") or shutil.which("chromium")
#: The reader's window: the page layout checks (empty sections, equations, figures' text) hold at
#: this width.
VIEWPORT = {"width": 1280, "height": 900}
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
CHAPTERS = sorted(p.stem for p in (ROOT / "notebooks").glob("*.ipynb"))


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def site():
    if not (HTML / "index.html").is_file():
        pytest.fail("_build/html is missing: build the book first (make book-check)")
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(_Quiet, directory=str(HTML)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright
    if not CHROMIUM or not os.access(CHROMIUM, os.X_OK):
        pytest.fail(f"no Chromium ({CHROMIUM or 'chromium not on PATH'}): install Debian's "
                    "chromium or set CHROMIUM=/path (make browser skips the check instead)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        yield b
        b.close()


def pages():
    found = [p.relative_to(HTML).as_posix() for p in HTML.rglob("*.html")]
    return sorted(p for p in found if not p.startswith("_"))


def visit(browser, url):
    """Open a page in a 1280 px wide window; return (page, console errors, failed requests)."""
    page = browser.new_page(viewport=VIEWPORT)
    errors, failed = [], []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("requestfailed", lambda r: failed.append(r.url))
    # a 404 for /favicon.ico is the browser's own guess, not a resource of the page
    page.on("response", lambda r: failed.append(r.url)
            if r.status >= 400 and not r.url.endswith("/favicon.ico") else None)
    page.goto(url, wait_until="networkidle", timeout=60000)
    return page, errors, failed


#: What a page shows about loading, read once per page by :func:`visits`.
_READ_LOADING = """() => ({
  broken: Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0)
                .map(i => i.src),
  untypeset: Array.from(document.querySelectorAll('.math'))
                .filter(m => !m.querySelector('mjx-container')).length,
  labels: Array.from(document.querySelectorAll('main figcaption strong, main p > strong'))
                .map(e => e.innerText.trim())})"""


@pytest.fixture(scope="module")
def visits(site, browser):
    """Every page of the book opened once: {path: {"errors", "failed", "broken", "untypeset",
    "labels", and what _READ_PAGE and _READ_LAYOUT read (the latter under "layout")}}. The
    checks below read from it, so that the pages are loaded (and typeset) once, not per check."""
    out = {}
    for path in pages():
        page, errors, failed = visit(browser, f"{site}/{path}")
        try:
            if page.locator(".math").count():
                page.wait_for_selector("mjx-container", state="attached", timeout=30000)
            seen = page.evaluate(_READ_LOADING)
            seen.update(page.evaluate(_READ_PAGE))
            seen["layout"] = page.evaluate(_READ_LAYOUT)
            seen["errors"] = [e for e in errors
                              if "favicon.ico" not in e and "404 (File not found)" not in e]
            seen["failed"] = list(failed)
            out[path] = seen
        finally:
            page.close()
    return out


@pytest.mark.parametrize("path", pages())
def test_page_loads_cleanly_with_images_and_equations(visits, path):
    seen = visits[path]
    assert seen["errors"] == [], seen["errors"]
    assert seen["failed"] == [], seen["failed"]
    assert seen["broken"] == []
    assert seen["untypeset"] == 0


def test_paper_figures_and_table_appear_once_each(visits):
    """Captions carry the paper's numbering in bold: 'Figure 1.' ... 'Figure 9.', 'Table 1.'."""
    labels = [label for chapter in CHAPTERS
              for label in visits[f"notebooks/{chapter}.html"]["labels"]]
    for label in [f"Figure {k}." for k in range(1, 10)] + ["Table 1."]:
        assert labels.count(label) == 1, (label, labels.count(label))


def test_navigation_reaches_every_chapter(site, browser):
    page, _, _ = visit(browser, f"{site}/index.html")
    links = page.evaluate("Array.from(document.querySelectorAll('nav a')).map(a => a.href)")
    page.close()
    for chapter in CHAPTERS:
        assert any(link.endswith(f"notebooks/{chapter}.html") for link in links), chapter


def test_the_api_reference_documents_every_core_module(site, browser):
    """The reference pages, one a layer, exist, are reached from the sidebar, and show the
    equations' functions with their docstrings (a signature and its Parameters)."""
    page, _, _ = visit(browser, f"{site}/book/api/index.html")
    try:
        links = page.evaluate("Array.from(document.querySelectorAll('nav a')).map(a => a.href)")
    finally:
        page.close()
    for layer, module, name in (("core", "ident", "fit_periodic_arx"),
                                ("core", "repetitive", "RepetitiveController"),
                                ("core", "lifted", "lifted_stability"),
                                ("core", "learning", "NormOptimalILC"),
                                ("files", "logs", "read_log"),
                                ("files", "model_files", "load_model")):
        assert any(link.endswith(f"book/api/{layer}.html") for link in links), layer
        page, _, _ = visit(browser, f"{site}/book/api/{layer}.html")
        try:
            ids = page.evaluate("Array.from(document.querySelectorAll('dt[id]')).map(d => d.id)")
            text = page.inner_text("main")
        finally:
            page.close()
        assert f"ehlib.{layer}.{module}.{name}" in ids, (module, ids[:10])
        assert "Parameters" in text or "Returns" in text, module


def test_table1_page_screenshot(site, browser):
    page, _, _ = visit(browser, f"{site}/notebooks/07-second-iteration.html")
    page.set_viewport_size({"width": 1280, "height": 900})
    heading = page.locator("h2", has_text="Table 1")
    heading.scroll_into_view_if_needed()
    out = ROOT / "_build" / "table1.png"
    page.screenshot(path=str(out))
    page.close()
    assert out.stat().st_size > 10_000


# ---- the text a reader sees -------------------------------------------------------------------

# One visit per page for the checks below: text nodes of the article grouped by their nearest
# block element (prose, and code/pre such as printed outputs, apart; code cells' sources and
# MathJax output left out), MathJax tags and errors, the title's section number.
_READ_PAGE = r"""
async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) await MathJax.startup.promise;
  const root = document.querySelector('article.bd-article') || document.querySelector('main')
               || document.body;
  const BLOCK = 'p, li, td, th, caption, figcaption, dt, dd, h1, h2, h3, h4, h5, h6, pre, '
              + 'blockquote, div, section, article';
  const blocks = new Map();
  const walker = document.createTreeWalker(root, NodeFilter.SHOW_TEXT);
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const el = n.parentElement;
    if (!el || !n.nodeValue.trim()) continue;
    if (el.closest('script, style, noscript, template, mjx-container, .cell_input')) continue;
    const block = el.closest(BLOCK) || root;
    if (!blocks.has(block)) {
      const cell = block.closest('td, th'), row = cell && cell.closest('tr');
      const flat = e => e ? e.innerText.replace(/\s+/g, ' ').trim() : '';
      // a cell's column: the lowest non-empty header cell above it (pandas adds a row of
      // index names under the column names)
      const thead = cell && !cell.closest('thead') && cell.closest('table').tHead;
      const column = thead ? Array.from(thead.rows).reverse()
        .map(r => flat(r.cells[cell.cellIndex])).find(Boolean) || '' : '';
      const section = block.closest('section');
      const heading = section && section.querySelector('h1, h2, h3, h4, h5, h6');
      blocks.set(block, {text: '', code: !!el.closest('pre, code, kbd, samp'),
                         row: flat(row), column,
                         heading: heading ? heading.innerText.replace(/#\s*$/, '').trim() : ''});
    }
    blocks.get(block).text += n.nodeValue;
  }
  // MathJax 3 CHTML: a \tag{n} becomes <mjx-labels> ... <mjx-mtd id="mjx-eqn:n"> "(n)", its
  // characters drawn by CSS (class mjx-c28 = "("), so they are decoded from the class names
  const chars = el => el.textContent.trim() || Array.from(el.querySelectorAll('mjx-c')).map(c => {
    const m = Array.from(c.classList).map(k => /^mjx-c([0-9A-F]+)$/i.exec(k)).find(Boolean);
    return m ? String.fromCodePoint(parseInt(m[1], 16)) : '';
  }).join('');
  const tags = [];
  for (const mc of document.querySelectorAll('mjx-container')) {
    const labels = mc.querySelectorAll('mjx-labels mjx-mtd');
    if (labels.length) labels.forEach(td => tags.push(chars(td)));
    else mc.querySelectorAll('mjx-assistive-mml mlabeledtr > mtd:first-child')
           .forEach(td => tags.push(td.textContent.trim()));
  }
  // what MathJax could not typeset: errors (mjx-merror), and undefined macros, which MathJax
  // shows as their own name in red text (the noundefined package), e.g. "\\undefinedmacro"
  const merrors = Array.from(document.querySelectorAll('mjx-merror'))
    .map(e => e.getAttribute('data-mjx-error') || e.getAttribute('title') || chars(e));
  for (const mc of document.querySelectorAll('mjx-container')) {
    const mml = mc.querySelector('mjx-assistive-mml');
    const texts = mml ? Array.from(mml.querySelectorAll('mtext'), t => t.textContent)
                      : Array.from(mc.querySelectorAll('mjx-mtext'), chars);
    texts.filter(t => /^\\[A-Za-z]/.test(t.trim())).forEach(t => merrors.push(t.trim()));
  }
  // page hygiene: table cells cut short, glue's printed "name = value" lines left visible (a
  // code cell's printed output), and cross-references to a figure that print more than its number
  const cutCells = Array.from(root.querySelectorAll('table td, table th'))
    .map(c => c.innerText.trim()).filter(t => /(\.\.\.|\u2026)$/.test(t));
  const gluePrints = Array.from(root.querySelectorAll('.cell_output pre, .output pre'))
    .flatMap(pre => pre.innerText.split('\n'))
    .filter(line => /^[a-z][a-z0-9_]* = \S/.test(line.trim()));
  const figureRefs = Array.from(root.querySelectorAll('a.reference.internal'))
    .filter(a => {
      const id = (a.getAttribute('href') || '').split('#')[1];
      const target = id && document.getElementById(decodeURIComponent(id));
      return target && (target.tagName === 'FIGURE' || target.closest('figure')
                        || /^fig-/.test(id));
    })
    .map(a => a.innerText.replace(/\s+/g, ' ').trim());
  const h1 = root.querySelector('h1');
  const num = h1 && h1.querySelector('.section-number');
  return {
    cutCells, gluePrints, figureRefs,
    blocks: Array.from(blocks.values()),
    tags, merrors,
    systemMessages: Array.from(root.querySelectorAll('.system-message'))
                         .map(e => e.innerText.trim()),
    title: h1 ? h1.innerText.replace(/#\s*$/, '').trim() : '',
    titleNumber: num ? num.innerText.trim() : '',
    documentTitle: document.title,
    // the text a reader sees on the page (collapsed cells and dropdowns left out)
    visibleChars: root.innerText.replace(/\s+/g, ' ').trim().length,
    nav: Array.from(document.querySelectorAll('.bd-sidebar-primary a, nav.bd-links a'))
              .map(a => ({href: a.href, text: a.innerText.trim()})),
  };
}
"""


@pytest.fixture(scope="module")
def rendered(visits):
    """{page path: what _READ_PAGE read from it, with what _READ_LAYOUT measured under "layout"}
    for every page of the book (from :func:`visits`)."""
    return visits


def _snippet(text, match, width=50):
    start, end = max(0, match.start() - width), min(len(text), match.end() + width)
    return ("..." if start else "") + " ".join(text[start:end].split()) + (
        "..." if end < len(text) else "")


def _where(path, block):
    return path + (f" [{block['heading']}]" if block["heading"] else "") + ": "


def _offences(rendered, pattern, prose_only):
    found = []
    for path, info in rendered.items():
        for block in info["blocks"]:
            if prose_only and block["code"]:
                continue
            for m in pattern.finditer(block["text"]):
                row = f" (table row “{block['row']}”" if block["row"] else ""
                row += f", column “{block['column']}”)" if block["column"] else ")" if row else ""
                found.append(_where(path, block)
                             + f"“{m.group(0)}” in “{_snippet(block['text'], m)}”{row}")
    return found


NAN = re.compile(r"(?<![\w.])(?:nan|<NA>)(?![\w])", re.IGNORECASE)


API = "book/api/"          # the API reference: docstrings, where "NaN" is vocabulary, not a result
#: sections that show a NaN on purpose: chapter 11's bad logs (a log with a NaN, and its error)
NAN_ON_PURPOSE = {("notebooks/11-your-own-periodic-system.html",
                   "A bad log is an error that says what is wrong")}


def test_no_chapter_page_is_longer_than_a_chapter_should_be(rendered):
    """Issue 40: no chapter renders more than about 30k characters of text a reader sees
    (``tests/test_pages_teach.py`` measures the same on the notebooks, without a browser)."""
    from tests.test_pages_teach import LONGEST_PAGE

    long = {path: info["visibleChars"] for path, info in rendered.items()
            if path.startswith("notebooks/") and info["visibleChars"] > 1.1 * LONGEST_PAGE}
    assert not long, long


def test_no_nan_in_rendered_text(rendered):
    """NaN in prose, tables or printed outputs is a hole in a result a reader is shown (the API
    reference shows no results: its docstrings say when a function returns NaN)."""
    shown = {p: dict(v, blocks=[b for b in v["blocks"]
                                if (p, b["heading"]) not in NAN_ON_PURPOSE])
             for p, v in rendered.items() if not p.startswith(API)}
    found = _offences(shown, NAN, prose_only=False)
    assert not found, f"{len(found)} NaN shown in the book:\n" + "\n".join(found)


RAW_DOLLAR = re.compile(r"\$")
RAW_COMMAND = re.compile(r"\\(?:[A-Za-z]+|\\|[\[\]()])")


def test_no_raw_latex_in_rendered_text(rendered):
    r"""Math is typeset by MathJax; a `$` or a `\mu`, `\approx`, `\tag`, `\\` left in the text
    (outside MathJax output and code) is LaTeX that was never typeset."""
    found = [f"{line} (raw $)" for line in _offences(rendered, RAW_DOLLAR, prose_only=True)]
    found += [f"{line} (raw LaTeX command)"
              for line in _offences(rendered, RAW_COMMAND, prose_only=True)]
    found += [f"{path}: MathJax could not typeset “{err}”"
              for path, info in rendered.items() for err in info["merrors"]]
    assert not found, f"{len(found)} pieces of untypeset LaTeX:\n" + "\n".join(found)


# myst-nb 1.4 under Sphinx: a glue role or directive whose key is missing logs a warning
# ("No key 'x' found in glue data for this document.", or for `doc::key` "Glue reference 'x'
# not found in doc ...") and renders NOTHING (the system message is dropped, keep_warnings is
# off); a glue role in a place MyST does not parse (e.g. a Markdown output) stays as raw text.
# So the rendered text is searched for raw roles and warnings, and each glue reference in a
# page's source is checked against the glue data (outputs with metadata.scrapbook) it names.
GLUE_ROLE = re.compile(r"\{glue(?::(\w+))?\}`([^`]+)`")
GLUE_DIRECTIVE = re.compile(r"^\s*(?:`{3,}|:{3,})\{glue(?::(\w+))?\}\s+(\S+)[ \t]*"
                            r"(?:\n[ \t]*:doc:[ \t]*(\S+))?", re.MULTILINE)
GLUE_LEFTOVER = re.compile(r"\{glue(?::\w+)?\}|found in glue data|[Gg]lue reference .{0,60}"
                           r"not found|System Message")


def _source_of(path):
    """The source file of a built page (notebook or Markdown), or None."""
    stem = ROOT / path[:-len(".html")]
    for suffix in (".ipynb", ".md"):
        if stem.with_suffix(suffix).is_file():
            return stem.with_suffix(suffix)
    return None


def _markdown_of(source):
    if source.suffix == ".md":
        return source.read_text(encoding="utf-8")
    cells = json.loads(source.read_text(encoding="utf-8"))["cells"]
    return "\n\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")


def _glue_keys(notebook):
    if notebook.suffix != ".ipynb" or not notebook.is_file():
        return set()
    keys = set()
    for cell in json.loads(notebook.read_text(encoding="utf-8"))["cells"]:
        for output in cell.get("outputs", []):
            scrap = output.get("metadata", {}).get("scrapbook")
            if scrap and "name" in scrap:
                keys.add(scrap["name"])
    return keys


def _glue_references(source):
    """(shown as, notebook holding the key, key) for each glue role/directive of a source."""
    text = _markdown_of(source)
    refs = [(m.group(0), m.group(1) or "any", m.group(2)) for m in GLUE_ROLE.finditer(text)]
    refs += [(m.group(0).strip(), m.group(1) or "any",   # the directive's :doc: option too
              f"{m.group(3)}::{m.group(2)}" if m.group(3) else m.group(2))
             for m in GLUE_DIRECTIVE.finditer(text)]
    for shown, kind, key in refs:
        target = source
        if "::" in key:                            # {glue}`path/to/other.ipynb::key`
            doc, key = key.split("::", 1)
            target = ROOT / doc.lstrip("/") if doc.startswith("/") else source.parent / doc
        if kind == "text" and ":" in key:
            key = key.rsplit(":", 1)[0]            # {glue:text}`key:.2f`
        yield shown, target, key


def test_every_glue_resolved(rendered):
    found = [_where(path, block) + f"“{m.group(0)}” in “{_snippet(block['text'], m)}”"
             for path, info in rendered.items() for block in info["blocks"]
             for m in GLUE_LEFTOVER.finditer(block["text"])]
    found += [f"{path}: system message “{msg[:120]}”"
              for path, info in rendered.items() for msg in info["systemMessages"]]
    for path in rendered:
        source = _source_of(path)
        if source is None:
            continue
        for shown, target, key in _glue_references(source):
            where = target.relative_to(ROOT) if target.is_relative_to(ROOT) else target
            if not target.is_file():
                found.append(f"{path}: {shown} names a document that does not exist ({where}; "
                             "the path needs its suffix) and renders as nothing")
            elif key not in _glue_keys(target):
                found.append(f"{path}: {shown} has no glued value {key!r} in {where} "
                             "(myst-nb renders it as nothing)")
    assert not found, f"{len(found)} unresolved glue:\n" + "\n".join(found)


PAPER_EQUATIONS = range(1, 17)


def test_paper_equations_tagged_once_each(rendered):
    r"""Displayed equations carry the paper's numbers as \tag{n}; MathJax shows them as (n).
    Each of (1)-(16) must appear exactly once in the whole book."""
    where = collections.defaultdict(list)
    for path, info in rendered.items():
        for tag in info["tags"]:
            where[tag.strip().strip("()").strip()].append(path)
    missing = [n for n in PAPER_EQUATIONS if not where.get(str(n))]
    doubled = {n: where[str(n)] for n in PAPER_EQUATIONS if len(where.get(str(n), [])) > 1}
    others = {t: p for t, p in where.items() if t not in {str(n) for n in PAPER_EQUATIONS}}
    assert not missing and not doubled, (
        f"equations of the paper: missing tags {missing}; tagged more than once "
        f"{doubled or 'none'}; found {sorted(where, key=lambda t: (len(t), t))} "
        f"(other tags: {others or 'none'})")


SECTION_NUMBER = re.compile(r"^\s*(\d+(?:\.\d+)*)\.?\s")
SECTION_IN_TITLE = re.compile(r"\bSection\s+(\d+)\b")


def test_chapter_numbers_are_paper_sections(rendered):
    """notebooks/NN-....ipynb is the paper's Section NN: where Sphinx numbers the chapter (title,
    browser title, sidebar) the number must be NN, and a "(Section k)" in the title must say NN."""
    nav = {}
    for info in rendered.values():
        for link in info["nav"]:
            nav.setdefault(link["href"].split("#")[0].rsplit("/notebooks/", 1)[-1], link["text"])
    found = []
    for chapter in CHAPTERS:
        expected = str(int(chapter.split("-", 1)[0]))
        path = f"notebooks/{chapter}.html"
        info = rendered.get(path)
        if info is None:
            found.append(f"{path}: not built")
            continue
        shown = {"title": info["titleNumber"].rstrip(". ") or None}
        for name, text in (("browser title", info["documentTitle"]),
                           ("sidebar", nav.get(f"{chapter}.html", ""))):
            m = SECTION_NUMBER.match(text)
            shown[name] = m.group(1) if m else None
        for name, number in shown.items():
            if number is not None and number != expected:
                found.append(f"{path}: {name} numbered {number}, expected {expected} or no "
                             f"number ({info['title']!r})")
        for m in SECTION_IN_TITLE.finditer(info["title"]):
            if m.group(1) != expected:
                found.append(f"{path}: title says {m.group(0)!r}, file prefix says {expected}")
    assert not found, "chapter numbers differ from the paper's sections:\n" + "\n".join(found)


FIGURE_NUMBER = re.compile(r"(Figure|Fig\.)\s*[A-Z]?\d+[a-z]?")


def test_pages_are_clean_no_cut_cells_no_glue_printouts_figure_references_by_number(rendered):
    """What clutters a page: a table cell cut short with "...", the ``name = value`` lines glue
    prints (glue cells are removed from the page, not only collapsed), and a reference to a figure
    that prints its caption mid-sentence instead of its number ("Figure 4", "Fig. 3")."""
    found = [f"{path}: table cell cut short: {text[-60:]!r}"
             for path, info in rendered.items() for text in info["cutCells"]]
    found += [f"{path}: glue printout visible: {line.strip()[:60]!r}"
              for path, info in rendered.items() for line in info["gluePrints"]]
    found += [f"{path}: figure reference longer than its number: {text[:60]!r}"
              for path, info in rendered.items() for text in info["figureRefs"]
              if not FIGURE_NUMBER.fullmatch(text)]
    assert not found, f"{len(found)} untidy places:\n" + "\n".join(found)


_UNTIDY_PAGE = """<html><body><article class="bd-article"><section><h1>Probe</h1>
<p>See <a class="reference internal" href="#fig-a">Figure 4</a> and
<a class="reference internal" href="#fig-b">Results for the first iteration in µm: top, ...</a>.</p>
<figure id="fig-a"><figcaption>a</figcaption></figure>
<figure id="fig-b"><figcaption>b</figcaption></figure>
<table><thead><tr><th>name</th></tr></thead><tbody><tr><td>fixed-step RK4 substeps per sa...</td></tr>
<tr><td>complete</td></tr></tbody></table>
<div class="cell_output"><pre>pe18_periodic = 0.49
verdict: accepted</pre></div>
</section></article></body></html>"""


def test_the_hygiene_check_finds_each_kind_of_untidiness(browser):
    """The check above, on a page made with one of each: it must find all three."""
    page = browser.new_page()
    try:
        page.set_content(_UNTIDY_PAGE)
        info = page.evaluate(_READ_PAGE)
    finally:
        page.close()
    assert info["cutCells"] == ["fixed-step RK4 substeps per sa..."]
    assert info["gluePrints"] == ["pe18_periodic = 0.49"]
    assert [t for t in info["figureRefs"] if not FIGURE_NUMBER.fullmatch(t)] == [
        "Results for the first iteration in µm: top, ..."]


# ---- the page as laid out at 1280 px: sections, equations, figures' text, tables ----------------

# One more reading of each page, in the same visit as _READ_PAGE (rendered()["layout"]):
# * headings with nothing a reader sees between them and the next heading (an empty section);
# * each display equation's glyphs (MathJax CHTML: mjx-c characters, mjx-line rules) against what
#   shows them: every ancestor up to the equation's column that clips (overflow not visible) shows
#   the glyphs it holds, directly or by scrolling (the scroll range is probed by setting
#   scrollLeft far left and far right), and the box that shows the equation lies in its column
#   (the content box of the equation block's parent);
# * the figures (images of cell outputs and figures): their address, natural and displayed width;
# * the columns of tables (not Sphinx's index tables) whose body cells are all one text, with
#   rowspan and colspan unfolded, for tables of two body rows or more.
_READ_LAYOUT = r"""
async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) await MathJax.startup.promise;
  const root = document.querySelector('article.bd-article') || document.querySelector('main')
               || document.body;
  const flat = e => e ? e.innerText.replace(/\s+/g, ' ').replace(/\s*#$/, '').trim() : '';
  const shown = el => !!el && el.getClientRects().length > 0
                      && getComputedStyle(el).visibility !== 'hidden';
  const sectionOf = el => {
    const s = el.closest('section'), h = s && s.querySelector('h1, h2, h3, h4, h5, h6');
    return flat(h);
  };

  const headings = Array.from(root.querySelectorAll('h1, h2, h3, h4, h5, h6')).filter(shown);
  const MEDIA = 'img, svg, canvas, video, iframe, table, mjx-container, pre';
  const emptySections = [];
  for (let i = 0; i + 1 < headings.length; i++) {
    const [h, next] = [headings[i], headings[i + 1]];
    const walker = document.createTreeWalker(root, NodeFilter.SHOW_ELEMENT | NodeFilter.SHOW_TEXT);
    walker.currentNode = h;
    let content = false;
    for (let n = walker.nextNode(); n && n !== next && !content; n = walker.nextNode()) {
      if (h.contains(n)) continue;
      content = n.nodeType === Node.TEXT_NODE ? !!n.nodeValue.trim() && shown(n.parentElement)
                                              : n.matches(MEDIA) && shown(n);
    }
    if (!content) emptySections.push({heading: flat(h), next: flat(next)});
  }

  const contentBox = el => {
    const r = el.getBoundingClientRect(), s = getComputedStyle(el);
    return [r.left + parseFloat(s.borderLeftWidth) + parseFloat(s.paddingLeft),
            r.right - parseFloat(s.borderRightWidth) - parseFloat(s.paddingRight)];
  };
  const reachable = el => {            // what el shows of its content, scrolling included
    const r = el.getBoundingClientRect();
    const seen = [r.left + el.clientLeft, r.left + el.clientLeft + el.clientWidth];
    if (!['auto', 'scroll'].includes(getComputedStyle(el).overflowX)) return [seen, seen];
    const now = el.scrollLeft;
    el.scrollLeft = -1e7; const first = el.scrollLeft;
    el.scrollLeft = 1e7; const last = el.scrollLeft;
    el.scrollLeft = now;
    return [seen, [seen[0] + first - now, seen[1] + last - now]];
  };
  const chars = el => Array.from(el.querySelectorAll('mjx-c')).map(c => {
    const m = Array.from(c.classList).map(k => /^mjx-c([0-9A-F]+)$/i.exec(k)).find(Boolean);
    return m ? String.fromCodePoint(parseInt(m[1], 16)) : '';
  }).join('');
  const equations = [];
  for (const mc of root.querySelectorAll('mjx-container[display="true"]')) {
    const glyphs = Array.from(mc.querySelectorAll('mjx-c, mjx-line'))
      .map(g => g.getBoundingClientRect()).filter(r => r.width > 0);
    if (!glyphs.length) continue;
    let lo = Math.min(...glyphs.map(r => r.left)), hi = Math.max(...glyphs.map(r => r.right));
    const block = mc.closest('div.math') || mc, column = block.parentElement;
    let cutLeft = 0, cutRight = 0, scrolls = false;
    for (let a = mc; a && a !== column; a = a.parentElement) {
      if (getComputedStyle(a).overflowX === 'visible') continue;
      const [seen, reach] = reachable(a);
      cutLeft = Math.max(cutLeft, reach[0] - lo);
      cutRight = Math.max(cutRight, hi - reach[1]);
      scrolls = scrolls || lo < seen[0] - 0.5 || hi > seen[1] + 0.5;
      lo = Math.max(lo, seen[0]);
      hi = Math.min(hi, seen[1]);
    }
    const [left, right] = contentBox(column);
    cutLeft = Math.max(cutLeft, left - lo);
    cutRight = Math.max(cutRight, hi - right);
    const tag = mc.querySelector('mjx-labels');
    equations.push({id: block.id || '', tag: tag ? chars(tag) : '', section: sectionOf(block),
                    start: chars(mc).slice(0, 40), cutLeft: Math.round(cutLeft),
                    cutRight: Math.round(cutRight), scrolls, column: Math.round(right - left)});
  }

  const figures = Array.from(root.querySelectorAll('img'))
    .filter(img => img.closest('.cell_output, .output, figure'))
    .map(img => ({src: img.currentSrc || img.src, naturalWidth: img.naturalWidth,
                  width: img.getBoundingClientRect().width, section: sectionOf(img),
                  caption: flat(img.closest('figure') &&
                                img.closest('figure').querySelector('figcaption')).slice(0, 60)}));

  // cells are read as their text, not as laid out: a table folded away (a hidden output a
  // reader opens, in a closed <details>) has no innerText, which would make every cell empty
  const cellText = e => e ? e.textContent.replace(/\s+/g, ' ').replace(/\s*#$/, '').trim() : '';
  const constantColumns = [];
  for (const table of root.querySelectorAll('table:not(.indextable)')) {
    const rows = Array.from(table.tBodies).flatMap(b => Array.from(b.rows));
    if (rows.length < 2) continue;
    const grid = rows.map(() => []);
    rows.forEach((row, i) => {
      let j = 0;
      for (const cell of row.cells) {
        while (grid[i][j] !== undefined) j++;
        for (let di = 0; di < cell.rowSpan && i + di < rows.length; di++)
          for (let dj = 0; dj < cell.colSpan; dj++) grid[i + di][j + dj] = cellText(cell);
        j += cell.colSpan;
      }
    });
    const header = j => (table.tHead ? Array.from(table.tHead.rows) : []).map(r => {
      let k = 0;
      for (const c of r.cells) { if (j < k + c.colSpan) return cellText(c); k += c.colSpan; }
      return '';
    }).reverse().find(Boolean) || `column ${j + 1}`;
    for (let j = 0; j < Math.max(...grid.map(r => r.length)); j++) {
      const cells = grid.map(r => r[j]);
      if (cells.some(c => c === undefined) || new Set(cells).size > 1) continue;
      constantColumns.push({column: header(j), value: cells[0], rows: rows.length,
                            caption: table.caption ? flat(table.caption).slice(0, 60) : '',
                            section: sectionOf(table)});
    }
  }
  // the API reference's parameter and attribute entries ("name (type) – description"), and the
  // citations (sphinxcontrib-bibtex's span.bibtex-citation)
  const fieldEntries = Array.from(root.querySelectorAll('dl.field-list > dt'))
    .filter(dt => /^(Parameters|Other Parameters|Variables|Attributes)\b/.test(flat(dt)))
    .flatMap(dt => {
      const dd = dt.nextElementSibling, items = dd.querySelectorAll(':scope > ul > li');
      const owner = dt.closest('dl.py') && dt.closest('dl.py').querySelector(':scope > dt[id]');
      return Array.from(items.length ? items : dd.querySelectorAll(':scope > p'))
        .map(li => ({field: flat(dt).replace(/:$/, ''), text: flat(li).slice(0, 120),
                     owner: owner ? owner.id : ''}));
    });
  const citations = Array.from(root.querySelectorAll('.bibtex-citation')).map(flat);
  return {emptySections, equations, figures, constantColumns, fieldEntries, citations};
}
"""


def _layout_offences(rendered, key, describe):
    return [f"{path}: {describe(item)}" for path, info in rendered.items()
            for item in info["layout"][key] if describe(item)]


def _empty_section(item):
    return (f"the section “{item['heading']}” is empty: its heading runs into the next heading "
            f"“{item['next']}”")


def test_no_empty_sections(rendered):
    """A heading followed directly by another heading, nothing a reader sees between them (text,
    an image, a table, an equation, code): a section that promises and says nothing."""
    found = _layout_offences(rendered, "emptySections", _empty_section)
    assert not found, f"{len(found)} empty sections:\n" + "\n".join(found)


def _cut_equation(eq):
    if eq["cutLeft"] <= 0 and eq["cutRight"] <= 0:
        return None
    sides = " and ".join(f"{px} px at the {side}" for side, px in
                         (("left", eq["cutLeft"]), ("right", eq["cutRight"])) if px > 0)
    name = f"eq. {eq['tag']}" if eq["tag"] else f"equation “{eq['start']}…”"
    return (f"[{eq['section']}] {name} (#{eq['id'] or '?'}) is cut by {sides} in its "
            f"{eq['column']} px column at {VIEWPORT['width']} px: it neither fits nor scrolls")


def test_display_equations_fit_or_scroll_inside_their_column(rendered):
    """At 1280 px every display equation fits its column or scrolls inside it: no glyph lies where
    the page cannot show it (outside a box that clips it and cannot be scrolled to it, or outside
    the equation's column)."""
    found = _layout_offences(rendered, "equations", _cut_equation)
    assert not found, f"{len(found)} display equations cut:\n" + "\n".join(found)


def _constant_column(col):
    table = f"table “{col['caption']}”" if col["caption"] else "a table"
    return (f"[{col['section']}] {table}: column “{col['column']}” is “{col['value']}” in "
            f"all {col['rows']} rows")


def test_no_table_column_is_constant(rendered):
    """A column whose every body cell is the same says one thing as many times as the table has
    rows (a table of all zeros, a flag that never changes): say it once in the prose instead."""
    found = _layout_offences(rendered, "constantColumns", _constant_column)
    assert not found, f"{len(found)} constant table columns:\n" + "\n".join(found)


_LAYOUT_PAGE = """<html><head><style>
  body { margin: 0; font: 16px sans-serif; }
  .col { width: 300px; margin-left: 100px; }
  mjx-container { display: block; }
  mjx-c { display: inline-block; width: 10px; height: 10px; }
  .reverse { display: flex; flex-direction: row-reverse; overflow: hidden; }
  .scroll { overflow-x: auto; }
</style></head><body><article class="bd-article">
<section><h1>Probe</h1><p>Text.</p>
<section><h2>An empty section</h2>
<section><h3>Its first subsection</h3><p>Text.</p><div class="col">
<div class="math" id="eq-fits"><mjx-container display="true"><mjx-c></mjx-c><mjx-c></mjx-c>
</mjx-container></div>
<div class="math reverse" id="eq-left"><mjx-container display="true" style="min-width: 400px">
<mjx-c class="mjx-c31"></mjx-c><mjx-c style="margin-left: 340px"></mjx-c><mjx-labels><mjx-c
class="mjx-c28"></mjx-c><mjx-c class="mjx-c31"></mjx-c><mjx-c class="mjx-c29"></mjx-c></mjx-labels>
</mjx-container></div>
<div class="math scroll" id="eq-scrolls"><mjx-container display="true" style="min-width: 500px">
<mjx-c></mjx-c><mjx-c style="margin-left: 470px"></mjx-c></mjx-container></div>
<div class="math" id="eq-spills"><mjx-container display="true" style="display: block;
 width: 450px"><mjx-c class="mjx-c78"></mjx-c><mjx-c style="margin-left: 420px"></mjx-c>
</mjx-container></div>
</div></section></section>
<section><h2>Tables</h2>
<table><thead><tr><th></th><th>seed</th><th>share</th><th>verdict</th></tr></thead><tbody>
<tr><th rowspan="2">paper</th><td>0</td><td>0.0</td><td>accepted</td></tr>
<tr><td>1</td><td>0.0</td><td>not accepted</td></tr></tbody></table>
<table><tbody><tr><td>one row</td></tr></tbody></table>
<table class="indextable"><tbody><tr><td></td></tr><tr><td></td></tr></tbody></table>
</section></section></article></body></html>"""


def test_the_layout_checks_find_an_empty_section_cut_equations_and_a_constant_column(browser):
    """The checks above, on a page with one of each: an empty section; four display equations
    that fit, are cut at the left (a row-reverse box that clips), scroll, and spill out of their
    column; a table with a constant column (a rowspan, the pandas index, unfolded) beside one that
    changes, a one-row table and an index table (both ignored)."""
    page = browser.new_page(viewport=VIEWPORT)
    try:
        page.set_content(_LAYOUT_PAGE)
        info = page.evaluate(_READ_LAYOUT)
    finally:
        page.close()
    assert [_empty_section(s) for s in info["emptySections"]] == [
        "the section “An empty section” is empty: its heading runs into the next heading "
        "“Its first subsection”"]
    cut = {eq["id"]: (eq["cutLeft"], eq["cutRight"], eq["scrolls"]) for eq in info["equations"]}
    assert cut["eq-fits"] == (0, 0, False)
    assert cut["eq-left"][0] == 100 and cut["eq-left"][1] <= 0     # 400 px in 300: 100 px cut
    assert cut["eq-scrolls"][:2] <= (0, 0) and cut["eq-scrolls"][2]
    assert cut["eq-spills"][0] <= 0 and cut["eq-spills"][1] == 140  # glyphs to 440 px, unclipped
    assert [_cut_equation(eq) is not None for eq in info["equations"]] == [False, True, False, True]
    assert _cut_equation(info["equations"][1]) == (
        "[Its first subsection] eq. (1) (#eq-left) is cut by 100 px at the left in its 300 px "
        "column at 1280 px: it neither fits nor scrolls")
    assert [_constant_column(c) for c in info["constantColumns"]] == [
        "[Tables] a table: column “column 1” is “paper” in all 2 rows",
        "[Tables] a table: column “share” is “0.0” in all 2 rows"]


#: The smallest figure text a reader is shown: 9 pt, i.e. 12 CSS px (a CSS px is 0.75 pt).
FIGURE_TEXT_PT = 9.0


def _figure_text(fig):
    """``fig`` (a figure of _READ_LAYOUT) -> a complaint, or None if its text shows at 9 pt."""
    import urllib.request

    from ehlib.report import plots

    name = fig["src"].rsplit("/", 1)[-1] if not fig["src"].startswith("data:") else "inline PNG"
    name = name if len(name) < 24 else f"{name[:12]}….png"       # myst-nb names them by hash
    where = f"[{fig['section']}] figure {name}" + (f" (“{fig['caption']}”)" if fig["caption"]
                                                  else "")
    if fig["width"] == 0:
        return None                              # not shown (e.g. a collapsed output)
    with urllib.request.urlopen(fig["src"]) as response:
        data = response.read()
    try:
        facts = plots.png_facts(data)
    except ValueError:
        return f"{where}: not a PNG, its text size cannot be read"
    smallest, dpi = facts["smallest_text_pt"], facts["dpi"]
    if smallest == "none":
        return None
    if smallest is None or dpi is None:
        missing = "its smallest text size" if smallest is None else "its dpi (pHYs)"
        return (f"{where}: the PNG does not record {missing}: draw it after ehlib.report.plots.style() "
                f"(re-execute the notebook)")
    shown = smallest * dpi / 72 * fig["width"] / fig["naturalWidth"] * 0.75
    if shown >= FIGURE_TEXT_PT - 0.05:
        return None
    return (f"{where}: its smallest text ({smallest:g} pt at {dpi:g} dpi, {fig['naturalWidth']} px "
            f"wide) is shown at {shown:.1f} pt (the figure at {fig['width']:.0f} px), below "
            f"{FIGURE_TEXT_PT:g} pt")


def test_figure_text_is_at_least_9_pt_as_displayed(rendered):
    """No figure shows text below 9 pt (12 CSS px) at 1280 px.

    A PNG carries no font sizes, so each figure records its own: ``ehlib.report.plots.style()`` has
    every figure a notebook shows or glues drawn by ``ehlib.report.plots.png_bytes``, which draws it once
    with a renderer that notes the size of every string it is given (tick labels, labels, legends,
    annotations) and writes the smallest, in points at the figure's dpi, in the PNG's text chunk
    ``ehlib:smallest-text-pt``. Text of s pt in a PNG of d dpi is s * d / 72 px tall in the PNG;
    an image N px wide (its natural width) shown W CSS px wide scales it by W / N, and a CSS px is
    0.75 pt: shown at s * d / 72 * W / N * 0.75 pt, which must be 9 pt or more. The dpi is the
    PNG's own (its pHYs chunk), W the image's laid-out width in the page. A figure PNG without the
    record (not drawn through ``ehlib.report.plots.style()``, or not re-executed since) fails: its text
    cannot be measured. Mathtext counts at its nominal size (sub- and superscripts are smaller, as
    in the prose's own equations)."""
    found = _layout_offences(rendered, "figures", _figure_text)
    assert not found, f"{len(found)} figures with text below {FIGURE_TEXT_PT:g} pt:\n" + "\n".join(
        found)


def _figure_page(figures):
    """A page of figures: (PNG bytes, displayed width in px) each, as data: URLs."""
    import base64

    images = "".join(f'<img style="width: {width}px" src="data:image/png;base64,'
                     f'{base64.b64encode(data).decode()}">' for data, width in figures)
    return (f'<html><body><article class="bd-article"><section><h1>Figures</h1>'
            f'<div class="cell_output">{images}</div></section></article></body></html>')


def test_the_figure_text_check_finds_small_and_unmeasured_text(browser):
    """The check above, on four figures drawn here at 150 dpi and shown at their size in inches
    (96 CSS px an inch, N x 96/150 px wide): 10 pt text (shown at 10 pt: passes), the same figure
    at half that width (5 pt: fails), 7 pt text (7 pt: fails), and a PNG drawn without the record
    (fails: it cannot be measured)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ehlib.report import plots

    drawn = []
    for size in (10, 7):
        fig, ax = plt.subplots(figsize=(4, 2), dpi=150)
        ax.plot([0, 1])
        ax.tick_params(labelsize=size)
        ax.set_xlabel("point of the period", fontsize=size)
        drawn.append(plots.png_bytes(fig))
        if size == 10:
            plain = io.BytesIO()
            fig.savefig(plain, format="png", dpi=150)
            natural = plots.png_facts(drawn[0])["width"]
        plt.close(fig)
    small = plots.png_facts(drawn[1])["width"]
    page = browser.new_page(viewport=VIEWPORT)
    try:
        inches = 96 / 150
        page.set_content(_figure_page([(drawn[0], natural * inches),
                                       (drawn[0], natural * inches / 2), (drawn[1], small * inches),
                                       (plain.getvalue(), natural * inches)]))
        info = page.evaluate(_READ_LAYOUT)
    finally:
        page.close()
    found = [_figure_text(fig) for fig in info["figures"]]
    assert found[0] is None
    assert "(10 pt at 150 dpi" in found[1] and "shown at 5.0 pt" in found[1]
    assert "(7 pt at 150 dpi" in found[2] and "shown at 7.0 pt" in found[2]
    assert "does not record its smallest text size" in found[3]


#: An entry of a Parameters or Variables field list: its name, then its type in parentheses.
FIELD_ENTRY = re.compile(r"^(?P<name>[^\s(]+)(?: \((?P<type>.*?)\))?(?: – |$)")


def _garbled_entry(entry):
    m = FIELD_ENTRY.match(entry["text"])
    if m and "," not in m.group("name") and not (m.group("type") or "").endswith(","):
        return None
    return (f"{entry['owner'] or 'the page'}: {entry['field']} entry “{entry['text'][:70]}” does "
            "not read as one name and its type (names documented together, split badly?)")


def test_api_entries_are_one_name_each_with_its_type(rendered):
    """Each Parameters / Variables entry of the API reference is one name and its type: napoleon
    once rendered numpydoc's "mu, rho, step : float" as "step (mu, rho,)"."""
    found = _layout_offences(rendered, "fieldEntries", _garbled_entry)
    assert not found, f"{len(found)} garbled entries:\n" + "\n".join(found)


#: One cited work as author-year references show it: its authors (or title), then a year.
CITED_WORK = re.compile(r"\S.*?, (?:\d{4}[a-z]?|n\.d\.)")


def _label_citation(text):
    works = text.strip().removeprefix("[").removesuffix("]")
    if re.fullmatch(f"{CITED_WORK.pattern}(?:, {CITED_WORK.pattern})*", works):
        return None
    return f"citation “{text}” is not by author and year"


def test_citations_are_by_author_and_year(rendered):
    """Every citation names authors and year (sphinxcontrib-bibtex's author_year style), not a
    label such as "[pap]" or "[HT00]"; each page's citations are read as "[A, 2000, B, 1996]"."""
    found = _layout_offences(rendered, "citations", _label_citation)
    assert not found, f"{len(found)} citations by label:\n" + "\n".join(found)


_REFERENCE_PAGE = """<html><body><article class="bd-article"><section><h1>API</h1>
<p>See <span class="bibtex-citation">[Hanson and Tsao, 2000]</span>,
<span class="bibtex-citation">[Amann et al., 1996, Owens, 2016]</span>,
<span class="bibtex-citation">[pap]</span> and <span class="bibtex-citation">[HT00]</span>.</p>
<dl class="py class"><dt id="ehlib.core.learning.Law">Law</dt><dd>
<dl class="field-list"><dt>Parameters<span class="colon">:</span></dt><dd><ul>
<li><p><strong>G</strong> (<em>array_like</em>) – The operator.</p></li>
<li><p><strong>mu</strong> (<em>float, optional</em>) – A penalty.</p></li></ul></dd>
<dt>Variables<span class="colon">:</span></dt><dd><ul>
<li><p><strong>step</strong> (<em>mu</em>, <em>rho</em>,) – The parameters given.</p></li>
<li><p><strong>norm</strong> (<em>float</em>) – The norm.</p></li></ul></dd>
<dt>Raises<span class="colon">:</span></dt><dd><p><strong>ValueError</strong> – Bad G.</p></dd>
</dl></dd></dl></section></article></body></html>"""


def test_the_reference_checks_find_a_garbled_entry_and_citations_by_label(browser):
    """The two checks above, on a page with good and bad ones of each."""
    page = browser.new_page(viewport=VIEWPORT)
    try:
        page.set_content(_REFERENCE_PAGE)
        info = page.evaluate(_READ_LAYOUT)
    finally:
        page.close()
    assert [e["text"][:4] for e in info["fieldEntries"]] == ["G (a", "mu (", "step", "norm"]
    assert [_garbled_entry(e) is not None for e in info["fieldEntries"]] == [
        False, False, True, False]
    assert _garbled_entry(info["fieldEntries"][2]).startswith(
        "ehlib.core.learning.Law: Variables entry “step (mu, rho,) – The parameters given.”")
    assert [_label_citation(c) for c in info["citations"]] == [
        None, None, "citation “[pap]” is not by author and year",
        "citation “[HT00]” is not by author and year"]
