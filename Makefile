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

test: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow" tests

# three processes: the fast tier, then the slow one in two halves (one process for all of it grew past
# what a 2-core, 24 GB machine holds: compiled programs and simulators of every experiment accumulate,
# and the slow tier alone crashed after ~400 tests in one process)
SLOW_FIRST := $(wildcard tests/test_[a-r]*.py)
SLOW_SECOND := $(wildcard tests/test_[s-z]*.py)
test-all: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow" tests
	$(BIN)/python -m pytest -q -m slow $(SLOW_FIRST)
	$(BIN)/python -m pytest -q -m slow $(SLOW_SECOND)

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
