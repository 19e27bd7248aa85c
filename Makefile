# Quick start: `make demo` runs the main job, `make test` runs the tests.
# Each target creates the local virtual environment .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench docs clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/topofind explore --example british-museum -o out/british-museum

test: $(STAMP)  # one BLAS thread: the untangling's small solves only lose to thread contention
	$(BIN)/ruff check .
	OPENBLAS_NUM_THREADS=1 HYPOTHESIS_PROFILE=ci $(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python bench/run_all.py

# the documentation site (mkdocs + mkdocstrings, the `docs` extra) in site/
docs: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[docs]'
	rm -rf build/docs-src && mkdir -p build/docs-src/topofind
	for f in topofind/*; do ln -s ../../../$$f build/docs-src/topofind/; done
	for d in engine grammar rules; do ln -s ../../../$$d build/docs-src/topofind/$$d; done
	$(BIN)/python -m mkdocs build --clean

clean:
	rm -rf $(VENV) build site *.egg-info
