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

.PHONY: install eval test test-nojit coverage tune bench bench-data lint clean dataset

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

# The detector's and the simulator's stage tests (and the matcher's) once more with the numba
# kernels run as plain Python (NUMBA_DISABLE_JIT=1), so the Python reference semantics and the
# compiled kernels meet the same assertions. Left out: the tests that render or detect on whole
# simulated frames (hours as Python); every kernel has a small case among those kept.
NOJIT_TESTS := tests/detect/test_detect_edges.py tests/detect/test_detect_linking.py \
    tests/detect/test_detect_lines.py tests/detect/test_detect_params.py \
    tests/detect/test_detect_patterns.py tests/detect/test_detect_pattern_readings.py \
    tests/detect/test_detect_pipeline.py tests/detect/test_detect_geometry.py \
    tests/detect/test_detect_rig.py tests/detect/test_detect_registry.py \
    tests/detect/test_detect_command.py tests/evaluate/test_matching.py \
    tests/sim/test_sim_cast_columns.py tests/sim/test_sim_world.py tests/sim/test_sim_geometry.py \
    tests/sim/test_sim_render.py::test_lamp_light_equals_the_sum_over_the_lamps \
    tests/sim/test_sim_minimal_labels.py::test_unknown_double_ness_gives_the_single_line_pattern \
    --deselect tests/detect/test_detect_registry.py::test_a_registered_extractor_is_run_and_scored_by_eval \
    --deselect tests/detect/test_detect_command.py::test_stages_figure_draws_the_door_where_the_geometry_puts_it \
    --deselect tests/sim/test_sim_geometry.py::test_leaving_room_faces_out_of_the_occlusion_tests_changes_no_label

test-nojit: $(STAMP)
	NUMBA_DISABLE_JIT=1 $(BIN)/python -m pytest -n $(WORKERS) $(NOJIT_TESTS)

# Coverage with the kernels run as Python (the README's table): the whole suite with the
# kernels compiled (numba's compiled lines are not traced), then the nojit tests appended to
# the same data (--cov-append), then the table per package. In-process code only: the CLI
# subprocesses and worker processes some tests start are not measured.
coverage: $(STAMP)
	rm -f .coverage .coverage.*
	$(BIN)/python -m pytest -n $(WORKERS) --cov=doorbench --cov-report=
	NUMBA_DISABLE_JIT=1 $(BIN)/python -m pytest -n $(WORKERS) $(NOJIT_TESTS) --cov=doorbench \
	    --cov-append --cov-report=
	$(BIN)/coverage json -q -o reports/coverage.json
	$(BIN)/python .ci/coverage_table.py reports/coverage.json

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
