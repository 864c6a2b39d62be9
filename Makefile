# Two commands: `make book` (execute every notebook, build the HTML book) and `make test`.
# Both create the virtual environment in .venv when it is missing (no conda needed).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
NOTEBOOKS := $(sort $(wildcard notebooks/*.ipynb)) book/claims.ipynb book/reproduction-notes.ipynb
# executed notebooks: one kernel at a time, a generous per-cell limit
NBEXEC := $(BIN)/jupyter nbconvert --to notebook --execute --inplace \
          --ExecutePreprocessor.timeout=900 --ExecutePreprocessor.kernel_name=python3 \
          --ExecutePreprocessor.record_timing=False

MATHJAX := $(VENV)/book-static/mathjax/tex-chtml.js
# The browser check's Chromium: CHROMIUM=/path/to/chromium, else `chromium` on PATH.
CHROMIUM ?=

.PHONY: env book execute html test checks unit numbers book-check browser browser-run clean

env: $(STAMP) $(MATHJAX)

# The environment the notebooks were executed with: exactly the versions of requirements.lock
# (pyproject.toml keeps ranges for library users), then ehlib itself; checked after the install.
$(STAMP): pyproject.toml requirements.lock
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -r requirements.lock
	$(BIN)/python -m pip install --quiet --no-deps -e .
	$(BIN)/python scripts/check_lock.py
	touch $(STAMP)

# MathJax served by the book itself (pages typeset offline); skipped with a note without npm
$(MATHJAX): | $(STAMP)
	@if command -v npm >/dev/null 2>&1; then \
	  rm -rf $(VENV)/mathjax-npm && mkdir -p $(VENV)/mathjax-npm && \
	  npm install --silent --no-audit --no-fund --prefix $(VENV)/mathjax-npm mathjax@3 && \
	  mkdir -p $(VENV)/book-static/mathjax/output/chtml/fonts && \
	  cp $(VENV)/mathjax-npm/node_modules/mathjax/es5/tex-chtml.js $(VENV)/book-static/mathjax/ && \
	  cp -r $(VENV)/mathjax-npm/node_modules/mathjax/es5/output/chtml/fonts/woff-v2 \
	        $(VENV)/book-static/mathjax/output/chtml/fonts/; \
	else echo "npm not found: the book will load MathJax from its CDN"; fi

# The main job: re-execute every notebook in place, then build the book from those outputs.
book: execute html

# nbclient keeps per-cell timestamps (metadata.execution) from earlier runs: strip them
execute: env
	$(NBEXEC) $(NOTEBOOKS)
	$(BIN)/python scripts/strip_execution_metadata.py $(NOTEBOOKS)

html: env
	$(BIN)/jupyter-book build . -q

# Every test: unit tests; every notebook re-executed under two floating-point configurations
# (the machine's BLAS kernels and another set, side by side on every core) and its claims compared
# with the committed outputs at the precision the book shows them (tests/book_reproduces.py,
# tolerances in tests/tolerances.csv); a strict book build; and the rendered pages opened in
# headless Chromium (CHROMIUM=/path, else `chromium` on PATH). Without one the browser check is
# skipped with a one-line notice; under CI (CI=true) it never is: Debian's chromium is installed
# with apt-get when missing (needs root), or the check fails.
# The unit tests, the re-executions and the strict build run side by side (they are independent:
# the build renders the committed notebooks); each one's output is printed as it finishes.
test: checks
	@$(MAKE) --no-print-directory browser-run

checks: env
	$(MAKE) --no-print-directory -j2 --output-sync=target unit numbers book-check

# the house in layers first (import-linter's contracts in pyproject.toml), then the unit tests
unit: env
	$(BIN)/lint-imports
	$(BIN)/python -m pytest tests -q

numbers: env
	$(BIN)/python -m pytest -q -p no:cacheprovider tests/book_reproduces.py

# --all: a fresh environment, so that every page is re-read (warnings of unchanged pages are
# reported again) and rewritten (an incremental build keeps, e.g., stale chapter numbers)
book-check: env
	$(BIN)/jupyter-book build . -W -n --keep-going --all -q

browser: book-check browser-run

browser-run: env
	@chromium="$$(CI='$(CI)' CHROMIUM='$(CHROMIUM)' sh scripts/find_chromium.sh)" || exit 1; \
	if [ -n "$$chromium" ]; then \
	  CHROMIUM="$$chromium" $(BIN)/python -m pytest -q -p no:cacheprovider tests/book_in_browser.py; \
	fi

clean:
	rm -rf _build
