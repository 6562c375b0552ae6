# jerkplan: every target creates or reuses .venv and installs what it needs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    := out

.PHONY: install demo test lint typecheck bench bench-quick clean

$(STAMP): pyproject.toml plugins/jerkplan-example-operators/pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,dask]'
	$(BIN)/python -m pip install --quiet -e plugins/jerkplan-example-operators
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	mkdir -p $(OUT)
	$(BIN)/jerkplan solve configs/planar2dof.yaml -o $(OUT)/planar2dof.csv --plots

test: $(STAMP)
	$(BIN)/ruff check jerkplan tests bench
	$(BIN)/mypy jerkplan bench
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)
	$(BIN)/ruff check jerkplan tests bench
	$(BIN)/ruff format --check jerkplan tests bench

typecheck: $(STAMP)
	$(BIN)/mypy jerkplan bench
	$(BIN)/lint-imports

bench: $(STAMP)
	$(BIN)/python -m bench

bench-quick: $(STAMP)
	$(BIN)/python -m bench --quick

clean:
	rm -rf $(VENV) $(OUT) .mypy_cache .ruff_cache .pytest_cache
