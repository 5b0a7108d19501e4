# Two entry points: `make run` (set-up + paper reproduction) and `make test` (set-up + tests).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test lint build paper-fmus clean bench coverage validate validate-tests docs docs-check

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,docs]'
	touch $(STAMP)

build: $(STAMP)   # every FMU: Python and C, FMI 2.0 and 3.0, with the BEM solves they need
	$(BIN)/orchestrator build --if-changed
	$(BIN)/orchestrator build --fmi 3 --if-changed
	$(BIN)/orchestrator build --target c --if-changed
	$(BIN)/orchestrator build --target c --fmi 3 --if-changed

paper-fmus: $(STAMP)   # what the paper's reproduction runs: the fixed blocks, the chains and the paper's cylinder
	$(BIN)/orchestrator build --if-changed blocks/chains/*.yaml blocks/bodies/paper_cylinder.yaml

run: paper-fmus
	$(BIN)/orchestrator paper --out results/paper

lint: $(STAMP)   # style (ruff: the whole repository) and types of the library (mypy)
	$(BIN)/ruff check orchestrator blocks tests tools benchmarks docs
	$(BIN)/ruff format --check orchestrator
	$(BIN)/mypy

docs: build   # the documentation site into site/, its tutorials executed (open site/index.html)
	WEC_FMU_DOCS_EXECUTE=true $(BIN)/mkdocs build --strict

docs-check: build   # the site built strictly (broken links, references, docstrings fail it), the tutorials not run
	$(BIN)/mkdocs build --strict --quiet

test: build lint docs-check
	tools/system_packages.sh
	$(BIN)/python -m pytest -q -n auto --durations=15 --nbmake -m "not validate"   # the tests, the API's doctests, the tutorials

# the long checks (minutes; CI runs them after make test): the tests marked validate and the fuzz tests in full
# (validate-tests), then MoorDyn's RM3 against the frequency domain (about 4 minutes on one core); with make
# test's, their figures are the documentation's (docs/validation/figures.json and the pages)
validate: validate-tests
	$(BIN)/python tools/validate_moordyn.py

validate-tests: build
	tools/system_packages.sh
	WEC_FMU_FUZZ_EXAMPLES=all $(BIN)/python -m pytest -q -n auto --durations=15 -m "validate or fuzz"

coverage: build   # the tests under coverage, subprocesses and the FMUs' slave code included (pyproject.toml)
	tools/system_packages.sh
	rm -f .coverage .coverage.*
	$(BIN)/python -m coverage run -m pytest -q
	$(BIN)/python -m coverage combine -q
	$(BIN)/python -m coverage report

bench: build
	$(BIN)/python benchmarks/run_benchmarks.py

clean:
	rm -rf $(VENV) fmus build results site
