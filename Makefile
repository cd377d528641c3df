# The two commands of the README: `make demo` and `make test` (the fast tier); `make test-all` is everything
# (what .ci/run calls); `make docs` builds the documentation site into docs/_build/html (warnings are errors).
# Each creates .venv in the repository root when it is missing and installs the project into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs
export JAX_COMPILATION_CACHE_DIR ?= $(CURDIR)/.jax_cache

.PHONY: demo test test-all lint docs bench parity clean-cache

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m mjxgait.cli demo

# both run on WORKERS processes (pytest-xdist), one test file per worker at a time (a file's compiled
# fixtures stay in one process); WORKERS=0 runs in this process
WORKERS ?= 2
XDIST = $(if $(filter 0,$(WORKERS)),,-n $(WORKERS) --dist loadfile)

test: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow" $(XDIST) tests

# every test, fast and slow, in one session (tests/conftest.py drops the compiled programs a module leaves
# behind once a process holds many, so they do not accumulate past what a 2-core, 24 GB machine holds)
test-all: $(STAMP)
	$(BIN)/python -m pytest -q $(XDIST) tests

lint: $(STAMP)
	$(BIN)/ruff check .

# the docs extra on top of the test install (sphinx, myst-parser, myst-nb, furo)
$(DOCS_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[docs]"
	touch $(DOCS_STAMP)

# the notebooks are rendered from their stored outputs (never executed); the CLI and API reference are generated
docs: $(DOCS_STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html

bench: $(STAMP)
	$(BIN)/python scripts/bench.py --quick

parity: $(STAMP)
	$(BIN)/python scripts/parity_spso2006.py

clean-cache:
	rm -rf $(JAX_COMPILATION_CACHE_DIR)
