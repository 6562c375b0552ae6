# jerkplan: every target creates or reuses its virtual environment and installs what it needs.
# make test, make demo and .ci/run install requirements/lock.txt with plain pip (hashes
# checked); make lock regenerates the lock files with uv, which it installs for itself.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    := out
LOCK   := requirements/lock.txt
OLDEST := requirements/oldest.txt
PLUGIN := plugins/jerkplan-example-operators
UV_VERSION := 0.13.15
# The lock's target: CPython 3.11 on manylinux x86_64 (the hashes cover every wheel of each
# pinned release, so newer CPythons install it too where the same versions resolve).
LOCK_TARGET := --python-version 3.11 --python-platform x86_64-manylinux_2_28
PYTEST_CORES ?= 2

.PHONY: install demo test test-fast test-oldest test-latest lock docs lint typecheck \
	bench bench-quick clean

# $(1): the environment's folder. Installs jerkplan and the example plugin from the source
# tree into it without dependencies, with the build backend already installed there.
define install_source
	$(1)/bin/python -m pip install --quiet --no-deps --no-build-isolation -e . -e $(PLUGIN)
	$(1)/bin/python -m pip check
endef

$(STAMP): $(LOCK) pyproject.toml $(PLUGIN)/pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps -r $(LOCK)
	$(call install_source,$(VENV))
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	mkdir -p $(OUT)
	$(BIN)/jerkplan solve configs/planar2dof.yaml -o $(OUT)/planar2dof.csv --plots

test: $(STAMP)
	$(BIN)/ruff check jerkplan tests bench requirements
	$(BIN)/mypy jerkplan bench
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -n $(PYTEST_CORES) -q

# Everything not marked slow (plots, sweeps, fronts): the loop to run while editing.
test-fast: $(STAMP)
	$(BIN)/python -m pytest -n $(PYTEST_CORES) -q -m "not slow"

# The lowest versions pyproject.toml allows (requirements/oldest.txt), in their own venv.
test-oldest:
	rm -rf .venv-oldest
	$(PYTHON) -m venv .venv-oldest
	.venv-oldest/bin/python -m pip install --quiet --require-hashes --no-deps -r $(OLDEST)
	$(call install_source,.venv-oldest)
	.venv-oldest/bin/python -m pytest -n $(PYTEST_CORES) -q -p no:cacheprovider

# The newest versions the index has today, unlocked: next month's releases, before users
# meet them. Not in .ci/run, so that a new release cannot break CI.
test-latest:
	rm -rf .venv-latest
	$(PYTHON) -m venv .venv-latest
	.venv-latest/bin/python -m pip install --quiet --upgrade pip
	.venv-latest/bin/python -m pip install --quiet --upgrade -e '.[dev,dask]' -e $(PLUGIN)
	.venv-latest/bin/python -m pip check
	.venv-latest/bin/python -m pytest -n $(PYTEST_CORES) -q -p no:cacheprovider

lock:
	test -x .venv-lock/bin/uv || ($(PYTHON) -m venv .venv-lock && \
		.venv-lock/bin/python -m pip install --quiet uv==$(UV_VERSION))
	.venv-lock/bin/uv pip compile --quiet pyproject.toml requirements/build.in --extra dev \
		--extra dask --upgrade --generate-hashes $(LOCK_TARGET) \
		--custom-compile-command "make lock" -o $(LOCK)
	.venv-lock/bin/python requirements/lowest.py > .venv-lock/lowest.txt
	.venv-lock/bin/uv pip compile --quiet pyproject.toml requirements/build.in --extra dev \
		--extra dask --upgrade --generate-hashes $(LOCK_TARGET) -c .venv-lock/lowest.txt \
		--custom-compile-command "make lock" -o $(OLDEST)

# Re-runs the README's deterministic commands into its quoted blocks, and renders
# docs/benchmarks.md from the stored bench outputs (bench/results/); neither is typed by hand.
docs: $(STAMP)
	$(BIN)/python docs/render.py
	$(BIN)/python -m bench.report

lint: $(STAMP)
	$(BIN)/ruff check jerkplan tests bench requirements
	$(BIN)/ruff format --check jerkplan tests bench requirements

typecheck: $(STAMP)
	$(BIN)/mypy jerkplan bench
	$(BIN)/lint-imports

bench: $(STAMP)
	$(BIN)/python -m bench

bench-quick: $(STAMP)
	$(BIN)/python -m bench --quick

clean:
	rm -rf $(VENV) .venv-oldest .venv-latest .venv-lock $(OUT) .mypy_cache .ruff_cache \
		.pytest_cache
