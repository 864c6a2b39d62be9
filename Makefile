# Two commands: `make book` (execute every notebook, build the HTML book) and `make test`.
# Both create the virtual environment in .venv when it is missing (no conda needed).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
NOTEBOOKS := $(sort $(wildcard notebooks/*.ipynb))
# executed notebooks: one kernel at a time, a generous per-cell limit
NBEXEC := $(BIN)/jupyter nbconvert --to notebook --execute --inplace \
          --ExecutePreprocessor.timeout=900 --ExecutePreprocessor.kernel_name=python3

.PHONY: env book execute html test unit nbval book-check clean

env: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[book,test]"
	touch $(STAMP)

# The main job: re-execute every notebook in place, then build the book from those outputs.
book: execute html

execute: env
	$(NBEXEC) $(NOTEBOOKS)

html: env
	$(BIN)/jupyter-book build . -q

# Every test: unit tests, nbval over the committed notebooks, and a strict book build.
test: unit nbval book-check

unit: env
	$(BIN)/python -m pytest tests -q

nbval: env
	$(BIN)/python -m pytest --nbval-lax --nbval-current-env -q -p tests.conftest notebooks

book-check: env
	$(BIN)/jupyter-book build . -W -n --keep-going -q

clean:
	rm -rf _build
