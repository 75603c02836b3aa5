"""The RL side of warehouse-mj: rsl-rl models, checkpoints and ONNX export (torch).

Kept apart from the simulation package so that ``warehouse_mj`` never imports torch, and named
so that it cannot collide with another package (the folder ``training/`` holds what a person runs
and edits: presets, the entry script, shipped policies). ``warehouse_mj`` never imports this
package: it opens ``.pt`` checkpoints through the ``warehouse_mj.policy_loaders`` entry point.
"""
