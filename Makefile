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

# The main job at small scale, in under 5 minutes on 2 cores: a warehouse; a one-minute training
# run and its learning curve; the shipped near-miss policy (the teacher-student one, the best learned
# policy shipped) against DWA on 20 seeded high-density episodes, in one table; a video of the shipped
# policy on an episode where DWA collided.
SHIPPED := training/policies/near_miss_student/policy.onnx
# About a minute of near_miss training on 2 quiet cores (64 envs x 24 steps an iteration, ~1,500 env-steps/s).
DEMO_ITERATIONS := 60
DEMO_EVAL := --episodes 20 --density high --seed 0 --no-progress

demo: venv
	$(BIN)/warehouse-mj layout --seed 7 --layout medium --out demo/layout
	rm -rf demo/train demo/eval demo/video  # fresh each time: train refuses a used folder, eval --resume an older version's
	$(BIN)/warehouse-mj train --preset near_miss --iterations $(DEMO_ITERATIONS) --out demo/train --no-progress
	$(BIN)/python tools/learning_curve.py demo/train --every 0.25
	$(BIN)/warehouse-mj eval --policy $(SHIPPED) $(DEMO_EVAL) --out demo/eval/near_miss_student
	$(BIN)/warehouse-mj eval --policy dwa $(DEMO_EVAL) --out demo/eval/dwa
	$(BIN)/warehouse-mj eval --compare demo/eval/near_miss_student demo/eval/dwa --out demo/eval/compare
	episode=$$($(BIN)/python tools/pick_episode.py demo/eval/dwa --outcome collision --density high --seed 0 --fallback 0) \
	  && echo "rendering the shipped policy on episode $$episode, the first DWA collided in (unless noted above)" \
	  && $(BIN)/warehouse-mj render --policy $(SHIPPED) --seed 0 --density high --episode $$episode --seconds 30 \
	    --out demo/video/near_miss_student.mp4
	@echo "demo done: demo/layout (open demo/layout/warehouse.xml in MuJoCo's viewer), demo/train (a one-minute run),"
	@echo "  demo/eval/compare/table.md (the shipped near_miss_student policy against dwa), demo/video/near_miss_student.mp4"

clean:
	rm -rf $(VENV) demo .pytest_cache .ruff_cache .hypothesis
