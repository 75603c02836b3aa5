"""The RL side of warehouse-mj: rsl-rl models, checkpoints and ONNX export (torch), and the DDPG baseline.

The DDPG baseline (``ddpg``, ``sb3_vecenv``, ``sb3_models``) is Stable-Baselines3's; only those
modules import it, and only the commands that run a DDPG preset import them.

Kept apart from the simulation package so that ``warehouse_mj`` never imports torch, and named
so that it cannot collide with another package (the folder ``training/`` holds what a person runs
and edits: presets, the entry script, shipped policies). ``warehouse_mj`` never imports this
package: it opens ``.pt`` checkpoints through the ``warehouse_mj.policy_loaders`` entry point.
"""
