# doorbench: `make eval` and `make test` are the only two commands a user needs.
# Every target that needs the environment creates .venv and installs into it when missing.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
DATA   := data/default.mcap
REC    ?= $(DATA)
LABELS ?=
PARAMS ?=
NAME   ?= $(if $(filter $(DATA),$(REC)),default,$(basename $(notdir $(REC))))
REPORT ?= reports/$(NAME)
WORKERS ?= 2

SUITE  := data/suite

.PHONY: install eval test test-nojit tune bench bench-data lint clean dataset

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@# compile the numba kernels now, so that a first run is as fast as a second
	$(BIN)/doorbench simulate --frames 4 --out $(VENV)/warm-up.mcap --no-progress >/dev/null
	$(BIN)/doorbench eval $(VENV)/warm-up.mcap --out $(VENV)/warm-up --workers 1 --reduced-sweep --no-progress >/dev/null
	@rm -rf $(VENV)/warm-up.mcap $(VENV)/warm-up $(VENV)/tune
	@touch $(STAMP)

install: $(STAMP)

$(DATA): | $(STAMP)
	$(BIN)/doorbench simulate --default --out $(DATA) --workers $(WORKERS)

dataset: $(DATA)

eval: $(STAMP) $(if $(filter $(DATA),$(REC)),$(DATA))
	$(BIN)/doorbench eval $(REC) $(if $(LABELS),--labels $(LABELS)) $(if $(PARAMS),--params $(PARAMS)) --out $(REPORT) --workers $(WORKERS)

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -n $(WORKERS)

# The detector's and the simulator's tests once more with the numba kernels run as plain
# Python, so the Python reference semantics and the compiled kernels meet the same assertions.
# the detector's kernels run as plain Python, held to the same assertions (the stage tests
# and their references; the tests that render whole simulated frames would take hours)
test-nojit: $(STAMP)
	NUMBA_DISABLE_JIT=1 $(BIN)/python -m pytest -n $(WORKERS) tests/detect/test_detect_edges.py \
	    tests/detect/test_detect_linking.py tests/detect/test_detect_lines.py \
	    tests/detect/test_detect_params.py

tune: $(STAMP) $(DATA)
	$(BIN)/doorbench tune $(DATA) --papers-choices --out reports/tune --workers $(WORKERS)

bench: $(STAMP) $(DATA)
	$(BIN)/doorbench bench $(DATA)

# the held-out suite: office, home and lab worlds, two seeds each, on two rigs (150 frames
# each); `doorbench eval data/suite/suite.yaml` gives the per-domain table
$(SUITE)/suite.yaml: | $(STAMP)
	$(BIN)/doorbench simulate --suite $(SUITE) --workers $(WORKERS)

bench-data: $(SUITE)/suite.yaml

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy
	$(BIN)/lint-imports

clean:
	rm -rf $(VENV) reports/*/ .pytest_cache .mypy_cache .ruff_cache toolkit/*.egg-info
