"""How often a robot that stands still is hit, per people behaviour: the floor no policy can get under.

A robot commanded to stand still cannot cause a collision, so every contact it suffers is a person
or AGV walking into it. Runs ``--envs`` episodes per behaviour for ``--seconds`` with zero commands
and prints JSON: per behaviour, the episodes hit and what hit them (kind, and for people whether
they were attentive and had noticed the robot).

    .venv/bin/python tools/standing_robot.py [--envs 64] [--seconds 15] [--density high]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from warehouse_mj.densities import PEOPLE_BEHAVIOURS
from warehouse_mj.env import EnvConfig, WarehouseNavBatch


def standing_hits(config: EnvConfig, envs: int, seconds: float) -> dict:
    """Episodes of ``envs`` standing robots hit within ``seconds``, and by what."""
    env = WarehouseNavBatch(config, envs, auto_reset=False)
    env.reset()
    ended = np.zeros(envs, dtype=bool)
    by_kind: dict[str, int] = {}
    for _ in range(round(seconds * config.control_hz)):
        *_, info = env.step(np.zeros((envs, 2)))
        for episode in info.get("episodes", ()):
            if ended[episode["env"]]:
                continue
            ended[episode["env"]] = True
            hit = episode["collision"]
            if hit is not None:
                key = hit["with"]
                if key == "person":
                    key += (
                        " (attentive, noticed)"
                        if hit["other_noticed"]
                        else (" (attentive, not noticed)" if hit["other_attentive"] else " (distracted)")
                    )
                by_kind[key] = by_kind.get(key, 0) + 1
    env.close()
    return {"episodes": envs, "hit": sum(by_kind.values()), "by": dict(sorted(by_kind.items()))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=64)
    parser.add_argument("--seconds", type=float, default=15.0)
    parser.add_argument("--density", default="high")
    parser.add_argument("--layout-seeds", type=int, nargs="+", default=[0, 1, 2, 3], help="training layouts")
    args = parser.parse_args()
    out = {}
    for behaviour in PEOPLE_BEHAVIOURS:
        config = EnvConfig(density=args.density, people_behaviour=behaviour, layout_seeds=tuple(args.layout_seeds))
        out[behaviour] = standing_hits(config, args.envs, args.seconds)
    print(json.dumps({"density": args.density, "seconds": args.seconds, "behaviours": out}))


if __name__ == "__main__":
    main()
