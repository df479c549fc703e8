# Two commands for a fresh machine (see README.md):
#   make run    install the package, run the default sweep and report it (runs/default)
#   make test   install the package with its test tools and run the test suite
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: run test test-seeds bundled-seeds lint export clean

# The default sweep (see README.md, "Sweeps"); --resume continues an interrupted one.
run: $(VENV)/.installed-run
	$(BIN)/ladderjax sweep --out runs/default --resume
	$(BIN)/ladderjax report runs/default

test: $(VENV)/.installed-test
	$(BIN)/pytest -q --durations=20

# Regenerate the seed sets the suite reads from tests/data/seeds (after an edit of the seed code;
# tests/conftest.py): the suite runs once writing the entries it uses there. The default sweep's
# seed sets bundled with the package are renewed first.
test-seeds: bundled-seeds $(VENV)/.installed-test
	rm -rf tests/data/seeds
	LADDERJAX_TEST_SEEDS=update $(BIN)/pytest -q

# The default sweep's seed sets, shipped in the package so that `make run` computes none.
bundled-seeds: $(VENV)/.installed-run
	rm -rf ladderjax/data/seeds
	$(BIN)/ladderjax seeds --cache ladderjax/data/seeds

lint: $(VENV)/.installed-test
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/pyright

export: $(VENV)/.installed-run
	$(BIN)/ladderjax export --out models/mjcf

$(VENV)/.created:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	touch $@

# pip byte-compiles what it installs on one core; compileall does it on every core (about 10 s
# less of a 2-core laptop's first run: benchmarks/RESULTS.md, session 22).
PIP_INSTALL := $(BIN)/python -m pip install -q --no-compile
COMPILE_ALL := $(BIN)/python -m compileall -q -j 0 $(VENV)/lib

$(VENV)/.installed-run: pyproject.toml $(VENV)/.created
	$(PIP_INSTALL) -e .
	$(COMPILE_ALL) >/dev/null || echo "compileall: some files were not byte-compiled (they run from source)"
	touch $@

$(VENV)/.installed-test: pyproject.toml $(VENV)/.created
	$(PIP_INSTALL) -e '.[dev,notebook]'
	$(COMPILE_ALL) >/dev/null || echo "compileall: some files were not byte-compiled (they run from source)"
	touch $@ $(VENV)/.installed-run

clean:
	rm -rf $(VENV) runs
