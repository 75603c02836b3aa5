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

# The main job, end to end in about a minute: a warehouse, the DWA baseline evaluated on the
# seeded episode set at two densities, and a video of one episode.
demo: venv
	$(BIN)/warehouse-mj layout --seed 7 --layout medium --out demo/layout
	rm -rf demo/eval  # a fresh table each time: --resume would refuse one made by an older version
	$(BIN)/warehouse-mj eval --policy dwa --episodes 10 --density low,high --seed 0 --out demo/eval --no-progress
	$(BIN)/warehouse-mj render --policy dwa --seed 0 --density high --episode 0 --seconds 20 --out demo/video/episode0.mp4
	@echo "demo done: demo/layout (open demo/layout/warehouse.xml in MuJoCo's viewer), demo/eval/table.md, demo/video/episode0.mp4"

clean:
	rm -rf $(VENV) demo .pytest_cache .ruff_cache .hypothesis
