"""Episodes as ROS 2 bags (MCAP) for Foxglove and rviz, and bags replayed through a policy.

- ``episode_log``: ``EpisodeLog``, one evaluation episode step by step (what the policy read,
  what it commanded, where everything was), recorded through the ``NavBatch`` interface.
- ``writer``: ``write_episode_bag``, an ``EpisodeLog`` as a ROS 2 bag with the standard message
  types (``/scan``, ``/odom``, ``/cmd_vel``, ``/tf``, markers, the route) and a small event topic.
- ``replay``: ``replay_bag``, a recorded bag's LaserScan and Odometry through the torch-free deploy
  runner, the policy's commands beside the recorded ones (bag, CSV and plot).

The bags are written and read by ``rosbags`` (pure Python, no ROS installation), imported only
when a bag is written or read; the message definitions are ROS 2 Humble's (``TYPESTORE``).
"""

from __future__ import annotations

__all__ = ["EpisodeLog", "log_episode", "replay_bag", "write_episode_bag"]


def __getattr__(name: str):
    if name in ("EpisodeLog", "log_episode"):
        from warehouse_mj.bags import episode_log

        return getattr(episode_log, name)
    if name == "write_episode_bag":
        from warehouse_mj.bags.writer import write_episode_bag

        return write_episode_bag
    if name == "replay_bag":
        from warehouse_mj.bags.replay import replay_bag

        return replay_bag
    raise AttributeError(name)
