"""Domain randomization for sim-to-real: named presets of ranges, and pure functions applying them.

A preset (YAML in warehouse_mj/presets/randomization/, or a user's file) gives each term a fixed
value or a ``[low, high]`` range; every episode draws a value per term uniformly from its range
(``RandomizationPreset.sample``), and the values drawn go into the episode's info. Terms that
are relative (``*_scale``, ``wheel_radius_error``) multiply the model's own nominal values, so
no nominal number is copied here.

Physics terms write the per-environment fields of a ``mujoco.batch.Batch`` (``PhysicsFields``);
sensor terms corrupt the lidar scan in the per-step loop (``corrupt_scan``). Latencies are
rounded to whole physics steps and realised by MuJoCo itself: the lidar's rangefinders are
periodic sensors whose phase and delay put each scan ``lidar_latency`` behind the control
step, and the wheel actuators read their ctrl from a history buffer ``actuation_latency``
old (MuJoCo's ``delay`` attribute).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numba import njit

from warehouse_mj import validation
from warehouse_mj.errors import UserError
from warehouse_mj.presets import RANDOMIZATION, load_preset
from warehouse_mj.rng import BatchRNG, noise_tables


@dataclass(frozen=True)
class Term:
    """One randomization term: its bounds (inclusive unless open), its nominal value and its adverse end.

    ``adverse`` is the end of a range that makes stopping harder ("low" or "high"; "" for terms
    that have none, like a wheel radius error either way): what an ``adverse`` block draws at.
    """

    nominal: float
    low: float
    high: float
    open_low: bool = False
    help: str = ""
    adverse: str = ""


TERMS: dict[str, Term] = {
    "lidar_noise_std_m": Term(0.0, 0.0, 1.0, help="Gaussian range noise of every valid beam", adverse="high"),
    "lidar_dropout_fraction": Term(0.0, 0.0, 0.95, help="share of beams that return nothing", adverse="high"),
    "lidar_latency_ms": Term(0.0, 0.0, 1000.0, help="age of the scan at the control step", adverse="high"),
    "actuation_latency_ms": Term(0.0, 0.0, 1000.0, help="delay before a wheel command acts", adverse="high"),
    "floor_friction_scale": Term(1.0, 0.0, 10.0, open_low=True, help="times the floor's tyre friction", adverse="low"),
    "mass_scale": Term(1.0, 0.0, 10.0, open_low=True, help="times the chassis mass and inertia", adverse="high"),
    "payload_kg": Term(0.0, 0.0, 1000.0, help="load added to the chassis", adverse="high"),
    "motor_strength_scale": Term(1.0, 0.0, 10.0, open_low=True, help="times the wheel torque limit", adverse="low"),
    "wheel_radius_error": Term(0.0, -0.5, 0.5, help="relative error of each wheel's radius, drawn per wheel"),
}


@dataclass(frozen=True)
class AdverseDraws:
    """A share of episodes that draws some terms together at the adverse ends of their ranges.

    Terms drawn independently almost never meet at their worst together (a slippery floor, a
    full load, weak motors and long delays at once: the condition ISO 3691-4 asks a truck to stop
    in). In ``share`` of the episodes, every term of ``terms`` is drawn uniformly from the
    adverse ``end`` (a fraction) of its range instead of the whole range; the other episodes, and
    the other terms, are drawn as without the block. ``share`` 0: no block (the presets before it).
    """

    share: float = 0.0
    end: float = 0.2
    terms: tuple[str, ...] = ()

    @classmethod
    def from_dict(cls, values: object, source: str) -> AdverseDraws:
        """A checked block from the preset's ``adverse`` mapping; one-line UserError otherwise."""
        if not isinstance(values, dict):
            raise UserError(f"{source}: adverse must be a mapping of share, end and terms, got {type(values).__name__}")
        unknown = sorted(set(values) - {"share", "end", "terms"})
        if unknown:
            raise UserError(f"{source}: unknown adverse option {unknown[0]!r}; known: share, end, terms")
        share = validation.bounded(values.get("share", 0.0), "adverse.share", source, low=0.0, high=1.0)
        end = validation.bounded(values.get("end", 0.2), "adverse.end", source, low=0.0, high=1.0, low_open=True)
        terms = values.get("terms", [])
        if not isinstance(terms, list) or not all(isinstance(t, str) for t in terms):
            raise UserError(f"{source}: adverse.terms must be a list of term names, got {terms!r}")
        for name in terms:
            if name not in TERMS:
                raise UserError(f"{source}: adverse.terms names unknown term {name!r}; known: {', '.join(TERMS)}")
            if not TERMS[name].adverse:
                raise UserError(f"{source}: adverse.terms: {name} has no adverse end (it is as bad either way)")
        if len(set(terms)) != len(terms):
            raise UserError(f"{source}: adverse.terms names a term twice")
        if share > 0.0 and not terms:
            raise UserError(f"{source}: adverse.share is {share:g} but adverse.terms is empty")
        return cls(share, end, tuple(terms))

    def bounds(self, term_name: str, low: float, high: float) -> tuple[float, float]:
        """The adverse end of [low, high] for one term."""
        width = self.end * (high - low)
        return (low, low + width) if TERMS[term_name].adverse == "low" else (high - width, high)


@dataclass(frozen=True)
class RandomizationPreset:
    """Ranges of every term; a term missing from the file keeps its nominal value."""

    name: str
    ranges: dict[str, tuple[float, float]]
    adverse: AdverseDraws = AdverseDraws()

    @classmethod
    def from_dict(cls, name: str, values: object, source: str) -> RandomizationPreset:
        """Check a mapping of term -> value or [low, high], and an ``adverse`` block; one-line UserError otherwise."""
        if values is None:
            values = {}
        if not isinstance(values, dict):
            raise UserError(f"{source}: expected a mapping of randomization terms, got {type(values).__name__}")
        values = dict(values)
        adverse = AdverseDraws.from_dict(values.pop("adverse"), source) if "adverse" in values else AdverseDraws()
        unknown = sorted(set(values) - set(TERMS))
        if unknown:
            raise UserError(
                f"{source}: unknown randomization term {unknown[0]!r}; known: {', '.join(TERMS)} (and adverse)"
            )
        ranges = {}
        for term_name, term in TERMS.items():
            raw = values.get(term_name, term.nominal)
            bounds = {"low": term.low, "high": term.high, "low_open": term.open_low}
            if isinstance(raw, list | tuple):
                ranges[term_name] = validation.number_pair(raw, term_name, source, **bounds)
            else:
                value = validation.bounded(raw, term_name, source, **bounds)
                ranges[term_name] = (value, value)
        return cls(name, ranges, adverse)

    def to_dict(self) -> dict:
        """Plain data (ranges, and the adverse block when it has a share): what fingerprints and settings record."""
        out: dict = {term: list(bounds) for term, bounds in self.ranges.items()}
        if self.adverse.share > 0.0:
            out["adverse"] = {"share": self.adverse.share, "end": self.adverse.end, "terms": list(self.adverse.terms)}
        return out

    @classmethod
    def load(cls, name_or_path: str | Path) -> RandomizationPreset:
        """A preset by name (see ``preset_names()``) or a path to a YAML file (rule: ``warehouse_mj.presets``)."""
        preset = load_preset(RANDOMIZATION, name_or_path)
        return cls.from_dict(preset.name, preset.values, preset.source)

    def maximum(self, term_name: str) -> float:
        """The largest value the preset can draw for a term (sizes latency buffers)."""
        return self.ranges[term_name][1]

    def sample(self, rng: np.random.Generator) -> dict[str, float]:
        """One episode's values, drawn in TERMS order (wheel_radius_error once per wheel).

        With an adverse block, one more uniform drawn first decides whether this episode draws
        the block's terms at their adverse ends (a preset without one draws exactly as before).
        """
        out = {}
        adverse = self.adverse
        joint = adverse.share > 0.0 and float(rng.random()) < adverse.share
        for term_name in TERMS:
            low, high = self.ranges[term_name]
            if joint and term_name in adverse.terms:
                low, high = adverse.bounds(term_name, low, high)
            if term_name == "wheel_radius_error":
                out["wheel_radius_error_left"] = float(rng.uniform(low, high)) if high > low else low
                out["wheel_radius_error_right"] = float(rng.uniform(low, high)) if high > low else low
            else:
                out[term_name] = float(rng.uniform(low, high)) if high > low else low
        return out


def preset_names() -> list[str]:
    """Names of the presets shipped with the package."""
    return list(RANDOMIZATION.names())


# ----- physics terms: pure functions on per-environment model fields -------------------------
@dataclass
class PhysicsFields:
    """Live per-environment model fields (``mujoco.batch.Batch.expand``) and the ids the terms touch.

    Every array is (N, ...) with N environments; writes through fancy indexing land in the batch.
    ``nominal`` is the compiled model before randomization, the source of every nominal value.
    """

    nominal: mujoco.MjModel
    geom_friction: np.ndarray
    geom_size: np.ndarray
    geom_rbound: np.ndarray
    geom_aabb: np.ndarray
    body_mass: np.ndarray
    body_inertia: np.ndarray
    actuator_forcerange: np.ndarray
    actuator_delay: np.ndarray
    sensor_interval: np.ndarray
    sensor_delay: np.ndarray
    floor_geom: int
    chassis_body: int
    wheel_geoms: np.ndarray
    wheel_actuators: np.ndarray
    lidar_sensors: np.ndarray


def randomize_friction(fields: PhysicsFields, ids: np.ndarray, scale: np.ndarray) -> None:
    """Scale the floor's sliding friction, which sets the tyre-floor coefficient (the floor has priority)."""
    fields.geom_friction[ids, fields.floor_geom, 0] = fields.nominal.geom_friction[fields.floor_geom, 0] * scale


def randomize_mass(fields: PhysicsFields, ids: np.ndarray, mass_scale: np.ndarray, payload_kg: np.ndarray) -> None:
    """Scale the chassis mass and add a payload; inertia grows with mass (a load spread like the chassis).

    Changes mass-dependent constants: call Batch.set_const(ids) afterwards.
    """
    body = fields.chassis_body
    nominal_mass = fields.nominal.body_mass[body]
    mass = nominal_mass * mass_scale + payload_kg
    fields.body_mass[ids, body] = mass
    fields.body_inertia[ids, body] = fields.nominal.body_inertia[body][None, :] * (mass / nominal_mass)[:, None]


def randomize_motor_strength(fields: PhysicsFields, ids: np.ndarray, scale: np.ndarray) -> None:
    """Scale the wheel torque limit: weaker motors brake and accelerate more slowly."""
    wheels = fields.wheel_actuators
    nominal = fields.nominal.actuator_forcerange[wheels]
    fields.actuator_forcerange[ids[:, None], wheels[None, :]] = nominal[None] * scale[:, None, None]


def randomize_wheel_radius(fields: PhysicsFields, ids: np.ndarray, error: np.ndarray) -> None:
    """Give each tyre a radius error ((n, 2) relative, [left, right]); the controller keeps the nominal radius.

    A wheel 2% too large drives 2% faster than commanded, and unequal wheels curve the path.
    Bounding volumes grow with the tyre so that collision detection still sees it.
    """
    scale_geom_extent(fields, ids, fields.wheel_geoms, 1.0 + error)


def scale_geom_extent(fields: PhysicsFields, ids: np.ndarray, geoms: np.ndarray, factor: np.ndarray) -> None:
    """Scale geoms' sizes (n, len(geoms)) times their nominal ones, with their bounding volumes."""
    nominal = fields.nominal
    rows, cols = ids[:, None], geoms[None, :]
    fields.geom_size[rows, cols] = nominal.geom_size[geoms][None] * factor[:, :, None]
    fields.geom_rbound[rows, cols] = nominal.geom_rbound[geoms][None] * factor
    aabb = np.broadcast_to(nominal.geom_aabb[geoms], (len(ids), len(geoms), 6)).copy()
    aabb[:, :, 3:] *= factor[:, :, None]
    fields.geom_aabb[rows, cols] = aabb


def set_lidar_latency(
    fields: PhysicsFields, ids: np.ndarray, latency_steps: np.ndarray, period_s: float, timestep_s: float
) -> np.ndarray:
    """Make each scan ``latency_steps`` physics steps old when the control step reads it.

    The rangefinders are periodic (``period_s``). Their phase places each scan latency mod period
    before a control step; whole periods of latency come from the sensor delay (a history buffer).
    Both are offset by half a physics step so that float round-off never moves a scan by a step.
    Takes effect at the next reset of these environments; returns the whole periods of delay.
    """
    steps_per_period = round(period_s / timestep_s)
    whole = latency_steps // steps_per_period
    rest_s = (latency_steps - whole * steps_per_period) * timestep_s
    rows, cols = ids[:, None], fields.lidar_sensors[None, :]
    fields.sensor_interval[rows, cols, 0] = period_s
    fields.sensor_interval[rows, cols, 1] = (-rest_s - 0.5 * timestep_s)[:, None]
    fields.sensor_delay[rows, cols] = np.where(whole > 0, whole * period_s - 0.5 * timestep_s, 0.0)[:, None]
    return whole


def set_actuation_latency(fields: PhysicsFields, ids: np.ndarray, latency_steps: np.ndarray, timestep_s: float) -> None:
    """Delay the wheel commands by ``latency_steps`` physics steps (MuJoCo actuator delay)."""
    fields.actuator_delay[ids[:, None], fields.wheel_actuators[None, :]] = (latency_steps * timestep_s)[:, None]


def latency_steps(latency_ms: np.ndarray, timestep_s: float) -> np.ndarray:
    """Milliseconds rounded to whole physics steps."""
    return np.rint(np.asarray(latency_ms) / 1000.0 / timestep_s).astype(np.int64)


def apply_physics_draws(
    fields: PhysicsFields,
    ids: np.ndarray,
    values: dict[str, np.ndarray],
    lidar_period_s: float,
    timestep_s: float,
    min_lidar_steps: int,
) -> np.ndarray:
    """Write one episode's physics draws (``sample`` output, one array per key) into environments ``ids``.

    The one place a physics term meets the model: a new term is a ``TERMS`` entry, its draw in
    ``sample`` and its line here. The sensor terms (lidar noise and dropout) act in the per-step
    loop instead (``corrupt_scan``). The lidar's latency is floored at ``min_lidar_steps`` (the
    sensor pipeline's own age). Call ``Batch.set_const(ids)`` afterwards (mass changes constants)
    and reset those environments; returns the whole control periods of lidar delay, which the
    reset must fill before the first scan is read.
    """
    randomize_friction(fields, ids, values["floor_friction_scale"])
    randomize_mass(fields, ids, values["mass_scale"], values["payload_kg"])
    randomize_motor_strength(fields, ids, values["motor_strength_scale"])
    wheel_error = np.stack([values["wheel_radius_error_left"], values["wheel_radius_error_right"]], axis=1)
    randomize_wheel_radius(fields, ids, wheel_error)
    lidar_steps = np.maximum(latency_steps(values["lidar_latency_ms"], timestep_s), min_lidar_steps)
    whole_periods = set_lidar_latency(fields, ids, lidar_steps, lidar_period_s, timestep_s)
    set_actuation_latency(fields, ids, latency_steps(values["actuation_latency_ms"], timestep_s), timestep_s)
    return whole_periods


# ----- sensor terms: in the per-step loop ---------------------------------------------------
@njit(cache=True)
def _corrupt(
    ranges_m: np.ndarray,
    noise_std_m: np.ndarray,
    noise_at: np.ndarray,
    normals: np.ndarray,
    dropout_fraction: np.ndarray,
    dropout_at: np.ndarray,
    uniforms: np.ndarray,
    no_return_m: float,
) -> None:
    """corrupt_scan's loop, compiled (a dozen array passes as numpy); an empty offset array skips a term.

    Row i's noise is the window of the normals table at noise_at[i] scaled by its std (rounded to
    float32, like the table), added to the beams that saw something and kept >= 0; a beam whose
    uniform at dropout_at[i] is below its fraction then reads as no return.
    """
    num_envs, num_beams = ranges_m.shape
    for i in range(num_envs):
        if len(noise_at):
            std = noise_std_m[i]
            start = noise_at[i]
            for b in range(num_beams):
                if ranges_m[i, b] > 0.0:
                    ranges_m[i, b] = max(ranges_m[i, b] + np.float32(normals[start + b] * std), 0.0)
        if len(dropout_at):
            fraction = dropout_fraction[i]
            start = dropout_at[i]
            for b in range(num_beams):
                if uniforms[start + b] < fraction:
                    ranges_m[i, b] = no_return_m


def corrupt_scan(
    ranges_m: np.ndarray,
    noise_std_m: np.ndarray,
    dropout_fraction: np.ndarray,
    noise_rng: BatchRNG | None,
    dropout_rng: BatchRNG | None,
    no_return_m: float,
    ids: np.ndarray | None = None,
) -> np.ndarray:
    """Add Gaussian noise to valid beams and drop beams at random (in place; returns ranges_m).

    ranges_m is (N, B); noise_std_m and dropout_fraction are (N,). A dropped beam reads as no
    return. Pass a stream as None when the preset can never draw that term: whether a stream is
    drawn from must not depend on other environments of the batch, or env i's numbers would.
    With ``ids``, ranges_m holds only those environments' rows and only their streams advance.
    """
    normals, uniforms = noise_tables()
    width = ranges_m.shape[1]
    none = np.zeros(0, dtype=np.int64)
    _corrupt(
        ranges_m,
        noise_std_m,
        none if noise_rng is None else noise_rng.window_offsets(width, ids=ids),
        normals,
        dropout_fraction,
        none if dropout_rng is None else dropout_rng.window_offsets(width, ids=ids),
        uniforms,
        no_return_m,
    )
    return ranges_m
