"""Offscreen video of episodes: MuJoCo frames with near-miss overlays, H.264 MP4 and a contact sheet.

Kept light on purpose: ``warehouse_mj/__init__.py`` imports ``warehouse_mj.render.gl`` before
anything imports mujoco (MuJoCo reads MUJOCO_GL at import), so this package's ``__init__``
imports nothing. The pieces, each importable on its own:

- ``gl``: which OpenGL backend (MUJOCO_GL) to use: EGL with an NVIDIA GPU, OSMesa otherwise.
- ``frames``: ``FrameRenderer``, a ``mujoco.Renderer`` set up for speed (no MSAA, no shadows or
  reflections unless asked, a framebuffer the size of the frame).
- ``overlays``: lidar rays coloured by range, the MSD envelope, the near-miss highlight, the
  global route, the subgoal and the goal, as scene geoms added after ``update_scene``.
- ``hud``: time, speed, clearance, MSD, near-miss count and outcome drawn on the frame.
- ``video``: an atomic H.264 (libx264, yuv420p) MP4 writer over imageio-ffmpeg.
- ``sheet``: the contact sheet, a grid of frames spread over the episode, kept in bounded memory.
- ``recorder``: the evaluation's episode in an environment, and ``record_episode`` that renders it.
- ``viewer``: the evaluation's episode in dm_control's interactive viewer (``warehouse-mj view``).
"""
