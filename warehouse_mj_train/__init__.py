"""The RL side of warehouse-mj: rsl-rl integration, models and training presets.

Kept apart from the simulation package so that ``warehouse_mj`` never imports torch.
"""
