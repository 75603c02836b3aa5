"""A recorded ROS 2 bag replayed through a policy: what it would have commanded, beside what was commanded.

An integrator's check before a policy drives a real robot. ``replay_bag`` reads a bag's
sensor_msgs/LaserScan and nav_msgs/Odometry topics, and the subgoal the robot was steering to
(a geometry_msgs/PointStamped topic in ``base_link`` or ``odom``, or a fixed goal in ``odom``),
and feeds them through the torch-free deploy runner (``warehouse_mj.deploy.PolicyRunner``) once
per control period:

- time is the bag's log time (when each message was recorded), for every topic alike;
- the scans are taken at the policy's control period: a scan is used when at least
  ``SCAN_PICK_FRACTION`` of a period has passed since the last one used (a 10 Hz lidar at a 10 Hz
  policy: every scan; a 40 Hz lidar: every fourth), and resampled onto the policy's beams by
  ``LaserScan`` exactly as on the robot;
- odometry and subgoal are the latest at or before the scan (none yet: the scan waits);
- the recorded command of a step is the first ``/cmd_vel`` (geometry_msgs/Twist) in
  [scan time, scan time + one period): the command that answered that scan.

Latency: what a bag records is what the robot received when, so a replay reproduces the robot's
own latencies; an episode bag of ``warehouse-mj bag`` records the scan the policy received
(sensor latency included) and its command at the same stamp, so replaying it with the same
policy gives the commands it recorded (``tests/bags``). Actuation latency acts after the command
and is not in the bag.

Writes into ``out`` (a new folder, renamed into place when complete): ``commands.csv`` (time_s,
the policy's v and w, the recorded v and w, empty where none), ``commands.png`` (both over time)
and ``bag/``, a ROS 2 bag (MCAP) with ``/cmd_vel`` (recorded) and ``/cmd_vel_policy``.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from warehouse_mj.errors import UserError, one_line

SCAN_PICK_FRACTION = 0.75
BASE_FRAMES = ("base_link", "base_footprint")
WORLD_FRAMES = ("odom", "map")


@dataclass(frozen=True)
class ReplayTopics:
    """Topic names of the bag to replay (ROS 2 conventions by default)."""

    scan: str = "/scan"
    odom: str = "/odom"
    subgoal: str | None = "/subgoal"  # None: a fixed goal instead (``replay_bag(goal_xy_m=...)``)
    cmd_vel: str | None = "/cmd_vel"  # None, or absent from the bag: no recorded commands to compare


@dataclass(frozen=True)
class ReplayResult:
    """What a replay wrote and how the policy's commands compare with the recorded ones."""

    out: Path
    steps: int
    compared: int  # steps with a recorded command
    max_abs_difference: tuple[float, float]  # (v m/s, w rad/s) over the compared steps; nan if none
    time_s: np.ndarray
    policy_commands: np.ndarray  # (steps, 2)
    recorded_commands: np.ndarray  # (steps, 2), nan where none


def _open(bag: Path):
    from rosbags.rosbag2 import Reader

    bag = Path(bag)
    try:
        reader = Reader(bag)
        reader.open()
    except FileNotFoundError:
        raise UserError(f"no ROS 2 bag at {bag} (a rosbag2 folder with metadata.yaml, or its .mcap file)") from None
    except Exception as exc:  # rosbags' ReaderError and the storage plugins' own
        raise UserError(f"{bag} is not a readable ROS 2 bag: {one_line(exc)}") from None
    return reader


def _read_topics(bag: Path, topics: ReplayTopics, need_subgoal: bool) -> dict[str, list[tuple[float, object]]]:
    """{role: [(log time s, message), ...]} in time order for the roles the replay reads."""
    from warehouse_mj.bags.messages import LASER_SCAN, ODOMETRY, POINT_STAMPED, TWIST, TYPESTORE

    wanted = {"scan": (topics.scan, LASER_SCAN), "odom": (topics.odom, ODOMETRY)}
    if need_subgoal:
        wanted["subgoal"] = (topics.subgoal, POINT_STAMPED)
    reader = _open(bag)
    try:
        by_topic = {c.topic: c for c in reader.connections}
        roles: dict[str, str] = {}
        for role, (topic, kind) in wanted.items():
            conn = by_topic.get(topic)
            if conn is None:
                known = ", ".join(sorted(by_topic)) or "none"
                raise UserError(
                    f"{bag} has no topic {topic} for the {role} (topics: {known}); name it with --{role}-topic"
                )
            if conn.msgtype != kind:
                raise UserError(f"{bag}: {topic} carries {conn.msgtype}, the {role} must be {kind}")
            roles[topic] = role
        cmd = by_topic.get(topics.cmd_vel) if topics.cmd_vel else None
        if cmd is not None and cmd.msgtype == TWIST:
            roles[topics.cmd_vel] = "cmd_vel"
        out: dict[str, list[tuple[float, object]]] = {role: [] for role in (*wanted, "cmd_vel")}
        connections = [by_topic[t] for t in roles]
        try:
            for conn, timestamp, raw in reader.messages(connections=connections):
                out[roles[conn.topic]].append((timestamp * 1e-9, TYPESTORE.deserialize_cdr(raw, conn.msgtype)))
        except Exception as exc:
            raise UserError(f"{bag}: a message cannot be read: {one_line(exc)}") from None
    finally:
        reader.close()
    for role in wanted:
        if not out[role]:
            raise UserError(f"{bag}: no messages on {wanted[role][0]} (the {role})")
    for role in out:
        out[role].sort(key=lambda item: item[0])
    return out


def _check_scan(bag: Path, time_s: float, scan, beams: int | None) -> int:
    """The scan's beam count; UserError if its ranges and angles disagree or the count changed."""
    count = len(scan.ranges)
    if scan.angle_increment == 0.0 or not math.isfinite(scan.angle_increment):
        raise UserError(f"{bag}: the scan at t={time_s:.3f} s has angle_increment {scan.angle_increment}")
    spanned = round((scan.angle_max - scan.angle_min) / scan.angle_increment) + 1
    if count != spanned:
        raise UserError(
            f"{bag}: the scan at t={time_s:.3f} s has {count} ranges but its angles span {spanned} beams "
            f"(angle_min {scan.angle_min:.4f}, angle_max {scan.angle_max:.4f}, increment {scan.angle_increment:.6f})"
        )
    if beams is not None and count != beams:
        raise UserError(f"{bag}: the scan's beam count changed from {beams} to {count} at t={time_s:.3f} s")
    return count


def _yaw(q) -> float:
    """Heading (rad) of a geometry_msgs/Quaternion: its rotation about +z."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _subgoal_in_robot_frame(bag: Path, x: float, y: float, frame: str, odom) -> tuple[float, float]:
    """A subgoal point (x, y) in ``frame`` to the robot frame (a world-frame one through the odometry pose)."""
    if frame in BASE_FRAMES:
        return float(x), float(y)
    if frame not in WORLD_FRAMES:
        raise UserError(f"{bag}: the subgoal's frame {frame!r} is neither a robot frame nor odom/map")
    pose = odom.pose.pose
    yaw = _yaw(pose.orientation)
    dx, dy = x - pose.position.x, y - pose.position.y
    return math.cos(yaw) * dx + math.sin(yaw) * dy, -math.sin(yaw) * dx + math.cos(yaw) * dy


def replay_bag(
    bag: Path,
    policy: Path,
    out: Path,
    topics: ReplayTopics | None = None,
    goal_xy_m: tuple[float, float] | None = None,
    control_period_s: float | None = None,
) -> ReplayResult:
    """Replay ``bag`` through the ONNX ``policy`` into the new folder ``out`` (see the module docstring)."""
    from warehouse_mj.deploy import LaserScan, PolicyRunner
    from warehouse_mj.env.config import EnvConfig

    topics = topics or ReplayTopics()
    out = Path(out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UserError(f"--out {out} exists and is not an empty folder")
    if goal_xy_m is None and topics.subgoal is None:
        raise UserError("the policy steers to a subgoal: give a subgoal topic or a goal")
    period = control_period_s or 1.0 / EnvConfig().control_hz  # the environment's control rate by default
    runner = PolicyRunner.from_file(policy)
    streams = _read_topics(Path(bag), topics, need_subgoal=goal_xy_m is None)
    odoms, subgoals, cmds = streams["odom"], streams.get("subgoal", []), streams["cmd_vel"]
    times, chosen, recorded = [], [], []
    beams = None
    last_used = -math.inf
    i_odom = i_sub = i_cmd = 0
    for time_s, scan in streams["scan"]:
        beams = _check_scan(Path(bag), time_s, scan, beams)
        while i_odom < len(odoms) and odoms[i_odom][0] <= time_s:
            i_odom += 1
        while i_sub < len(subgoals) and subgoals[i_sub][0] <= time_s:
            i_sub += 1
        if i_odom == 0 or (goal_xy_m is None and i_sub == 0) or time_s - last_used < SCAN_PICK_FRACTION * period:
            continue
        last_used = time_s
        odom = odoms[i_odom - 1][1]
        if goal_xy_m is None:
            sub = subgoals[i_sub - 1][1]
            subgoal = _subgoal_in_robot_frame(Path(bag), sub.point.x, sub.point.y, sub.header.frame_id, odom)
        else:
            subgoal = _subgoal_in_robot_frame(Path(bag), goal_xy_m[0], goal_xy_m[1], "odom", odom)
        laser = LaserScan(
            np.asarray(scan.ranges, dtype=np.float32),
            float(scan.angle_min),
            float(scan.angle_increment),
            float(scan.range_min),
            float(scan.range_max),
        )
        twist = odom.twist.twist
        command = runner.act(
            laser,
            speed_mps=float(twist.linear.x),
            yaw_rate_radps=float(twist.angular.z),
            subgoal_xy_m=np.array([subgoal]),
        )[0]
        while i_cmd < len(cmds) and cmds[i_cmd][0] < time_s - 1e-9:
            i_cmd += 1
        if i_cmd < len(cmds) and cmds[i_cmd][0] < time_s + period - 1e-9:
            answer = cmds[i_cmd][1]
            recorded.append((float(answer.linear.x), float(answer.angular.z)))
        else:
            recorded.append((math.nan, math.nan))
        times.append(time_s)
        chosen.append(command)
    if not times:
        raise UserError(f"{bag}: no scan has odometry {'and a subgoal ' if goal_xy_m is None else ''}before it")
    result_times = np.asarray(times)
    policy_commands = np.asarray(chosen, dtype=np.float64)
    recorded_commands = np.asarray(recorded, dtype=np.float64)
    compared = ~np.isnan(recorded_commands[:, 0])
    if compared.any():
        gap = np.abs(policy_commands[compared] - recorded_commands[compared]).max(axis=0)
        max_gap = (float(gap[0]), float(gap[1]))
    else:
        max_gap = (math.nan, math.nan)
    _write_outputs(out, result_times, policy_commands, recorded_commands)
    return ReplayResult(out, len(times), int(compared.sum()), max_gap, result_times, policy_commands, recorded_commands)


def _csv_text(times: np.ndarray, policy: np.ndarray, recorded: np.ndarray) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["time_s", "policy_v_mps", "policy_w_radps", "recorded_v_mps", "recorded_w_radps"])
    for t, (pv, pw), (rv, rw) in zip(times, policy, recorded, strict=True):
        writer.writerow([f"{t:.6f}", f"{pv:.6f}", f"{pw:.6f}", "" if math.isnan(rv) else f"{rv:.6f}",
                         "" if math.isnan(rw) else f"{rw:.6f}"])  # fmt: skip
    return buffer.getvalue()


def _plot(path: Path, times: np.ndarray, policy: np.ndarray, recorded: np.ndarray) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    figure, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    for axis, column, label in ((axes[0], 0, "v (m/s)"), (axes[1], 1, "w (rad/s)")):
        axis.plot(times, recorded[:, column], color="0.4", linewidth=2.0, label="recorded")
        axis.plot(times, policy[:, column], color="tab:orange", linewidth=1.0, label="policy")
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[1].set_xlabel("bag time (s)")
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def _write_outputs(out: Path, times: np.ndarray, policy: np.ndarray, recorded: np.ndarray) -> None:
    """commands.csv, commands.png and bag/ in a staging folder, renamed to ``out`` when complete."""
    from warehouse_mj.fileio import staged_folder

    try:
        with staged_folder(out) as staging:
            _write_into(staging, times, policy, recorded)
    except OSError as exc:
        raise UserError(f"cannot write {out}: {exc.strerror or exc}") from None


def _write_into(staging: Path, times: np.ndarray, policy: np.ndarray, recorded: np.ndarray) -> None:
    """Fill the new folder ``staging``: commands.csv, commands.png and bag/."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from warehouse_mj.bags import messages as msg
    from warehouse_mj.bags.writer import BAG_VERSION

    staging.mkdir()
    (staging / "commands.csv").write_text(_csv_text(times, policy, recorded))
    _plot(staging / "commands.png", times, policy, recorded)
    with Writer(staging / "bag", version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {
            t: writer.add_connection(t, msg.TWIST, typestore=msg.TYPESTORE) for t in ("/cmd_vel", "/cmd_vel_policy")
        }
        for t, command, answer in zip(times, policy, recorded, strict=True):
            stamp_ns = round(t * 1e9)
            writer.write(
                conns["/cmd_vel_policy"], stamp_ns, msg.TYPESTORE.serialize_cdr(msg.twist(*command), msg.TWIST)
            )
            if not math.isnan(answer[0]):
                writer.write(conns["/cmd_vel"], stamp_ns, msg.TYPESTORE.serialize_cdr(msg.twist(*answer), msg.TWIST))
