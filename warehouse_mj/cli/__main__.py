"""Run the command line as `python -m warehouse_mj.cli`."""

from __future__ import annotations

import sys

from warehouse_mj.cli import main

sys.exit(main())
