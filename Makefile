# warehouse-mj: `make demo` runs the main job, `make test` the tests. Both bootstrap .venv.
VENV := .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= osmesa
export PYOPENGL_PLATFORM ?= osmesa

.PHONY: venv test lint demo clean

venv:
	@bash tools/bootstrap.sh

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: venv lint
	$(BIN)/python -m pytest -q

demo: venv
	$(BIN)/warehouse-mj layout --seed 7 --preset medium --out demo/layout

clean:
	rm -rf $(VENV) demo .pytest_cache .ruff_cache .hypothesis
