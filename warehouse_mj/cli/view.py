"""``warehouse-mj view``: one evaluation episode in dm_control's interactive viewer, for people with a display.

The episode is the one ``warehouse-mj eval`` runs (and ``render`` records) for the same --seed,
--density and --episode; the simulation is our batch, shown through a display copy (see
warehouse_mj/render/viewer.py). The viewer opens paused: Space runs it, Backspace replays the
episode from its start, F1 lists the keys; closing the window ends the command. It needs an X
display and OpenGL through GLFW (MUJOCO_GL=glfw, which this command sets for itself: where the
command line had already loaded OpenGL for offscreen rendering, the command starts itself again);
without a display it stops with one line and exit code 2 before loading anything.
"""

from __future__ import annotations

import argparse
import os
import sys

from warehouse_mj.cli.episode_args import add_episode_arguments, episode_base_config, episode_policy

NO_DISPLAY = "no display: view needs an X display (set DISPLAY, or use `warehouse-mj render` for a video)"
RESTARTED_MARK = "WAREHOUSE_MJ_VIEW_RESTARTED"  # set in the environment of the command started afresh


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``warehouse-mj view``: the episode, as ``render`` picks it."""
    add_episode_arguments(parser, seed_required=False)


def run(args: argparse.Namespace) -> int:
    """Check the display and every argument, then open the viewer on the episode until its window closes."""
    from warehouse_mj.errors import UserError, one_line
    from warehouse_mj.render.gl import (
        display_available,
        opengl_bound_offscreen,
        prepare_window_gl,
        window_display_error,
    )

    if not display_available():
        raise UserError(NO_DISPLAY)
    if opengl_bound_offscreen():  # mujoco was imported for offscreen rendering before this command ran
        if os.environ.get(RESTARTED_MARK):
            raise UserError("OpenGL is set up for offscreen rendering in this process; run with MUJOCO_GL=glfw")
        _start_afresh(args)
    prepare_window_gl()  # before dm_control is imported
    problem = window_display_error()
    if problem is not None:
        raise UserError(one_line(f"cannot open a window on the display: {problem}"))

    from warehouse_mj.render.recorder import eval_episode, eval_episode_env
    from warehouse_mj.render.viewer import EpisodeViewerEnv, launch_viewer

    episode = eval_episode(args.seed, args.density, args.episode)  # before the heavy work
    base = episode_base_config(args)
    policy, base = episode_policy(args, base)
    name = getattr(policy, "name", args.policy)
    title = f"warehouse-mj view: {name} | seed {args.seed} ep {args.episode} | {args.density}"

    def report_end(summary: dict) -> None:
        near_misses = int(summary["near_misses"])
        print(
            f"  {summary['outcome']} at {float(summary['time_s']):.1f} s, "
            f"{near_misses} near-miss{'es' if near_misses != 1 else ''}; "
            "Backspace replays the episode, closing the window quits",
            flush=True,
        )

    env = eval_episode_env(args.seed, args.density, args.episode, base)
    try:
        viewer_env = EpisodeViewerEnv(env, policy, episode.episode_index, on_episode_end=report_end)
        print(
            f"viewing episode {args.episode} of seed {args.seed} at {args.density} density, policy {name}: "
            "paused; Space runs it, Backspace replays it, ] and [ switch cameras, F1 lists the keys",
            flush=True,
        )
        launch_viewer(viewer_env, title)
    finally:
        env.close()
    return 0


def _start_afresh(args: argparse.Namespace) -> None:
    """Replace this process by the same command with MUJOCO_GL=glfw set from the start (never returns).

    The command line is rebuilt from ``args`` (every option of ``view`` takes one value), so it
    does not matter how this process was started (console script, ``python -m``, ``main(argv)``).
    """
    from warehouse_mj.render.gl import prepare_window_gl

    environ = dict(os.environ)
    prepare_window_gl(environ)
    environ[RESTARTED_MARK] = "1"
    command_line = [sys.executable, "-m", "warehouse_mj.cli", "view"]
    for name, value in vars(args).items():
        if name not in ("command", "_module"):
            command_line += [f"--{name.replace('_', '-')}", str(value)]
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, command_line, environ)
