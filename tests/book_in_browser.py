"""The built book as a reader meets it: every page opened in headless Chromium.

Run by ``make browser`` (part of ``make test``) after the strict book build; it needs
``_build/html`` and Debian's ``chromium``. Not collected with the unit tests (file name).
Checks: no console errors or failed requests, every image loads, equations are typeset, the
paper's Figures 1-9 and Table 1 each appear exactly once, the navigation reaches every chapter.
A screenshot of the Table 1 page is saved as ``_build/table1.png``.
"""
import functools
import http.server
import pathlib
import shutil
import threading

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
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
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        yield b
        b.close()


def pages():
    found = [p.relative_to(HTML).as_posix() for p in HTML.rglob("*.html")]
    return sorted(p for p in found if not p.startswith("_"))


def visit(browser, url):
    """Open a page; return (page, console errors, failed requests)."""
    page = browser.new_page()
    errors, failed = [], []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("requestfailed", lambda r: failed.append(r.url))
    # a 404 for /favicon.ico is the browser's own guess, not a resource of the page
    page.on("response", lambda r: failed.append(r.url)
            if r.status >= 400 and not r.url.endswith("/favicon.ico") else None)
    page.goto(url, wait_until="networkidle", timeout=60000)
    return page, errors, failed


@pytest.mark.parametrize("path", pages())
def test_page_loads_cleanly_with_images_and_equations(site, browser, path):
    page, errors, failed = visit(browser, f"{site}/{path}")
    try:
        errors = [e for e in errors if "favicon.ico" not in e and "404 (File not found)" not in e]
        assert errors == [], errors
        assert failed == [], failed
        broken = page.evaluate("Array.from(document.images).filter(i => !i.complete || "
                               "i.naturalWidth === 0).map(i => i.src)")
        assert broken == []
        if page.locator(".math").count():
            page.wait_for_selector("mjx-container", state="attached", timeout=30000)
            untypeset = page.evaluate("Array.from(document.querySelectorAll('.math'))"
                                      ".filter(m => !m.querySelector('mjx-container')).length")
            assert untypeset == 0
    finally:
        page.close()


def test_paper_figures_and_table_appear_once_each(site, browser):
    """Captions carry the paper's numbering in bold: 'Figure 1.' ... 'Figure 9.', 'Table 1.'."""
    labels = []
    for chapter in CHAPTERS:
        page, _, _ = visit(browser, f"{site}/notebooks/{chapter}.html")
        labels += page.evaluate("Array.from(document.querySelectorAll('main figcaption strong, "
                                "main p > strong')).map(e => e.innerText.trim())")
        page.close()
    for label in [f"Figure {k}." for k in range(1, 10)] + ["Table 1."]:
        assert labels.count(label) == 1, (label, labels.count(label))


def test_navigation_reaches_every_chapter(site, browser):
    page, _, _ = visit(browser, f"{site}/index.html")
    links = page.evaluate("Array.from(document.querySelectorAll('nav a')).map(a => a.href)")
    page.close()
    for chapter in CHAPTERS:
        assert any(link.endswith(f"notebooks/{chapter}.html") for link in links), chapter


def test_table1_page_screenshot(site, browser):
    page, _, _ = visit(browser, f"{site}/notebooks/07-second-iteration.html")
    page.set_viewport_size({"width": 1280, "height": 900})
    heading = page.locator("h2", has_text="Table 1")
    heading.scroll_into_view_if_needed()
    out = ROOT / "_build" / "table1.png"
    page.screenshot(path=str(out))
    page.close()
    assert out.stat().st_size > 10_000
