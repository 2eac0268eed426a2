# Crack-exploration suite. `make help` lists the targets.
# Everything runs inside .venv, built from environment.lock (hashed, --no-deps).

# a CPython 3.11 for the venv; empty: tools/find-python311.sh finds (or installs) one
PYTHON ?=
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
PROFILE ?= paper
PYTEST_ARGS ?=
# pytest-xdist workers of `make test` (auto: one per core; 0: in this process). The tests
# that read the one quick-suite run share an xdist group, so it runs once.
TEST_JOBS ?= auto
BATCH_ARGS ?=
# the DeepCrack / CRACK500 training crops (not in the repository; see README)
REAL_CRACKS_TRAIN ?= ../shared/real_cracks_train
SEGMENTER ?= cracklib/vision/weights/segmenter.pt

.DEFAULT_GOAL := help
.PHONY: help venv test test-fast report report-quick sensitivity segmenter segmenter-lodo segmenter-folds lab lint bench lock clean clean-venv

help: ## List the targets
	@grep -E '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | \
		awk 'BEGIN {FS = ":.*## "}; {printf "  \033[36m%-14s\033[0m %s\n", $$1, $$2}'

$(STAMP): environment.lock pyproject.toml
	@test -x $(BIN)/python || { \
		py="$(PYTHON)"; [ -n "$$py" ] || py=$$(sh tools/find-python311.sh) || exit 1; \
		"$$py" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || \
		{ echo "$$py is not CPython 3.11 (pybullet 3.2.7 has wheels only up to 3.11); set PYTHON=/path/to/python3.11"; exit 1; }; \
		echo "$$py -m venv $(VENV)"; "$$py" -m venv $(VENV); }
	$(BIN)/python -m pip install --quiet --no-compile --require-hashes --no-deps -r environment.lock
	@# pip byte-compiles on one core (~2.5 of its ~4.5 minutes here): compileall uses every core.
	@# -qq: a few template files of the packages are not Python 3.11 (pip skips them too).
	$(BIN)/python -m compileall -qq -j 0 $(VENV)/lib || true
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python -m pip check || true
	touch $@

venv: $(STAMP) ## Create .venv from environment.lock (only if missing or out of date)

test: $(STAMP) ## Set up, then run the whole test suite (unit, doctests, notebook smoke run) on every core
	$(BIN)/python -m pytest -n $(TEST_JOBS) --dist loadgroup $(PYTEST_ARGS)

test-fast: $(STAMP) ## Tests without the notebook suite run
	$(BIN)/python -m pytest -n $(TEST_JOBS) --dist loadgroup -m "not slow" $(PYTEST_ARGS)

report: $(STAMP) ## Set up, then run every notebook (paper profile) into reports/<run>/
	$(BIN)/python -m cracklib suite --profile $(PROFILE)

report-quick: $(STAMP) ## The notebook suite in the quick profile (~3 minutes with empty caches on 2 AVX-512 cores, 1.2 warm)
	$(BIN)/python -m cracklib suite --profile quick

sensitivity: $(STAMP) ## Notebook 50's RF verdicts over the emulator's plausible physics (reports/batch-sensitivity/)
	$(BIN)/python -m cracklib batch notebooks/grids/sensitivity.yaml $(BATCH_ARGS)

segmenter: $(STAMP) ## Train vision's learned segmenter into $(SEGMENTER) (skipped when up to date)
	$(BIN)/python -m cracklib train-segmenter --out $(SEGMENTER) \
		--data CrackForest=data/samples/real_cracks \
		--data DeepCrack=$(REAL_CRACKS_TRAIN)/DeepCrack \
		--data Crack500=$(REAL_CRACKS_TRAIN)/Crack500

LODO_DIR ?= cracklib/vision/weights/lodo
segmenter-lodo: $(STAMP) ## Train the leave-one-data-set-out segmenters into $(LODO_DIR) (each without one source)
	$(BIN)/python -m cracklib train-segmenter --out $(LODO_DIR)/without-CrackForest.pt \
		--data DeepCrack=$(REAL_CRACKS_TRAIN)/DeepCrack --data Crack500=$(REAL_CRACKS_TRAIN)/Crack500
	$(BIN)/python -m cracklib train-segmenter --out $(LODO_DIR)/without-DeepCrack.pt \
		--data CrackForest=data/samples/real_cracks --data Crack500=$(REAL_CRACKS_TRAIN)/Crack500
	$(BIN)/python -m cracklib train-segmenter --out $(LODO_DIR)/without-Crack500.pt \
		--data CrackForest=data/samples/real_cracks --data DeepCrack=$(REAL_CRACKS_TRAIN)/DeepCrack

FOLDS_DIR ?= data/processed/segmenter-folds
segmenter-folds: $(STAMP) ## Train the segmenter's cross-validation folds 1-3 into $(FOLDS_DIR) (fold 0: $(SEGMENTER))
	for k in 1 2 3; do \
		$(BIN)/python -m cracklib train-segmenter --fold $$k --out $(FOLDS_DIR)/fold-$$k.pt \
			--data CrackForest=data/samples/real_cracks \
			--data DeepCrack=$(REAL_CRACKS_TRAIN)/DeepCrack \
			--data Crack500=$(REAL_CRACKS_TRAIN)/Crack500 || exit 1; \
	done

lab: $(STAMP) ## JupyterLab on the notebooks (adds --allow-root when run as root, e.g. in a container)
	$(BIN)/jupyter lab --notebook-dir=notebooks $$( [ "$$(id -u)" = 0 ] && echo --allow-root ) $(LAB_ARGS)

lint: $(STAMP) ## ruff: style, imports, numpydoc docstrings (library, tests, notebooks)
	$(BIN)/ruff check cracklib emulator tests benchmarks notebooks
	$(BIN)/ruff format --check cracklib emulator tests benchmarks

bench: $(STAMP) ## Print the speed and quality figures of benchmarks/
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

lock: ## Regenerate environment.lock (needs uv; see README)
	uv pip compile requirements/requirements.in \
		--override requirements/overrides.txt --constraint requirements/constraints.txt \
		--generate-hashes --python-version 3.11 --python-platform x86_64-manylinux_2_28 \
		-o environment.lock

clean: ## Remove caches and regenerable data (data/raw, data/processed), keep reports
	rm -rf .pytest_cache .ruff_cache .hypothesis
	find data/raw data/processed -mindepth 1 ! -name .gitkeep -exec rm -rf {} +

clean-venv: ## Remove the virtual environment
	rm -rf $(VENV)
