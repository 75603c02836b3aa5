"""warehouse-mj: warehouse robot navigation in MuJoCo, with near-miss-aware training.

The simulation package imports and simulates without torch: the RL side lives in ``training/``.
"""

from __future__ import annotations

__version__ = "0.1.0"
