"""Scenarios: TOML files validated with pydantic (unknown keys rejected), and presets.

A scenario holds only user-facing quantities in SI and degrees; :mod:`smigc.sim` turns it
into the compiled loop's arrays. Every validation error becomes a ``ValueError`` whose
one-line message names the offending field (``chaser.speed_mps: ...``).
"""

from __future__ import annotations

import difflib
import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_serializer, model_validator

from smigc.air.config import GustConfig, TurbulenceConfig, WindConfig, check_against_run
from smigc.config_base import (
    MAX_ALTITUDE_M,
    MAX_DISTANCE_M,
    Angle,
    Position,
    Positive,
    StrictModel,
    between,
    error_text,
    merge_union_errors,
    unknown_key_text,
)
from smigc.engine.sensors import MIN_SAMPLE_RATE_HZ
from smigc.laws.interface import Law, LawError
from smigc.laws.range_keeper import RangeKeeper
from smigc.laws.registry import canonical_name, known_laws, law_class, resolve_law_spec

PRESETS = ("paper", "paper-dispersed")
MAX_STEPS = 2_000_000
"""Most steps in one run: the history (about 300 bytes a step) then stays under 1 GB."""
MAX_DURATION_S = 100_000.0
"""The longest run, s: MAX_STEPS of the longest step, 0.05 s (times in a scenario are bounded by it)."""

MAX_CHASER_SPEED_MPS = 340.0
"""Mach 1 at sea level, where the F-16's thrust tables end."""
MAX_TARGET_SPEED_MPS = 1000.0
"""The point-mass target's speed bound, about Mach 3."""
MAX_TURN_RATE_DPS = 90.0
"""The target's turn rate bound (24 g at 154 m/s)."""
MAX_GAIN_PER_S = 100.0
"""The range keeper's gains, 1/s (the plant's rate is 100 Hz)."""
MAX_DECEL_MPS2 = 100.0
"""The range keeper's braking deceleration bound, about 10 g."""
MAX_DELTA_SPEED_MPS = 500.0
"""Largest magnitude of the range keeper's speed band about the target's speed (m/s)."""
MIN_MODEL_SCALE, MAX_MODEL_SCALE = 0.1, 10.0
"""Model-error scales: a tenth to ten times the model the controller assumes."""


class ChaserConfig(StrictModel):
    """The chaser (F-16) starts trimmed in wings-level flight at this point and speed."""

    north_m: Position = -2000.0
    east_m: Position = -2000.0
    altitude_m: between(ge=0.0, le=MAX_ALTITUDE_M) = 524.0
    speed_mps: between(gt=0.0, le=MAX_CHASER_SPEED_MPS) = 154.0
    """Up to Mach 1 at sea level, where the thrust tables end (higher up the trim refuses Mach > 1)."""
    heading_deg: Angle = 0.0


class ManeuverConfig(StrictModel):
    """Target manoeuvre: straight, constant turn, or sinusoidal weave (turn rate, deg/s)."""

    kind: Literal["straight", "turn", "weave"] = "straight"
    turn_rate_dps: between(ge=-MAX_TURN_RATE_DPS, le=MAX_TURN_RATE_DPS) = 0.0
    start_s: between(ge=0.0, le=MAX_DURATION_S) = 0.0
    period_s: between(ge=1.0, le=MAX_DURATION_S) = 20.0


class TargetConfig(StrictModel):
    """The target: a point mass at constant speed."""

    north_m: Position = 200.0
    east_m: Position = 0.0
    altitude_m: between(ge=0.0, le=MAX_ALTITUDE_M) = 1524.0
    speed_mps: between(gt=0.0, le=MAX_TARGET_SPEED_MPS) = 154.0
    heading_deg: Angle = 0.0
    flight_path_deg: between(gt=-90.0, lt=90.0) = 0.0
    maneuver: ManeuverConfig = ManeuverConfig()


class ControllerConfig(StrictModel):
    """Which law flies the chaser (``kind``), and a ``[controller.<law>]`` table of parameters
    for any law: ``kind`` is a built-in name (``smigc``, ``ppg-di``, ``smigc-sta``), an
    installed entry point's name, ``module:Class`` or ``path/to/file.py:Class``. The tables
    are validated by each law's own parameter model (:meth:`Scenario.law`)."""

    model_config = ConfigDict(extra="allow", frozen=True)

    kind: str = "smigc"

    @model_validator(mode="before")
    @classmethod
    def _canonical_tables(cls, data):
        if isinstance(data, dict):
            out = {}
            for key, value in data.items():
                name = key if key == "kind" else canonical_name(key)
                if name != "kind" and not isinstance(value, dict):
                    raise ValueError(f"controller.{key} must be a table of the law's parameters, got {value!r}")
                if name in out:
                    first = next(k for k in data if k != key and canonical_name(k) == name)
                    raise ValueError(
                        f"[controller.{first}] and [controller.{key}] both hold the parameters of law {name}: "
                        "give one table"
                    )
                out[name] = value
            return out
        return data

    def tables(self) -> dict[str, dict]:
        """The ``[controller.<law>]`` tables by law name."""
        return dict(self.model_extra or {})


class RangeKeeperConfig(StrictModel):
    """Range keeper (throttle): desired range, the braking profile's constants and the band of
    the speed command's offset from the target's speed along the LOS (method.md)."""

    desired_range_m: between(gt=0.0, le=MAX_DISTANCE_M) = 200.0
    range_gain_per_s: between(gt=0.0, le=MAX_GAIN_PER_S) = 0.1
    speed_gain_per_s: between(gt=0.0, le=MAX_GAIN_PER_S) = 0.5
    braking_decel_mps2: between(gt=0.0, le=MAX_DECEL_MPS2) = 0.8
    min_delta_speed_mps: between(ge=-MAX_DELTA_SPEED_MPS, le=0.0) = -40.0
    max_delta_speed_mps: between(ge=0.0, le=MAX_DELTA_SPEED_MPS) = 60.0

    @model_serializer(mode="wrap")
    def _band_when_set(self, handler):
        """The speed band (added in 0.7.2) is written only when it is not the default, so that a
        scenario's dump, and with it a campaign's or a study's fingerprint, is 0.7.1's."""
        data = handler(self)
        for name in ("min_delta_speed_mps", "max_delta_speed_mps"):
            if getattr(self, name) == type(self).model_fields[name].default:
                data.pop(name, None)
        return data


class GeometryConfig(StrictModel):
    """Optional initial geometry relative to the chaser; each given field overrides the one
    implied by ``target.north_m/east_m/altitude_m`` (so that Monte Carlo can disperse range,
    LOS bearing and LOS elevation directly).

    los_bearing_deg: direction of the target seen from the chaser, from north, positive east.
    los_elevation_deg: positive when the target is above the chaser.
    """

    range_m: between(gt=0.0, le=MAX_DISTANCE_M) | None = None
    los_bearing_deg: Angle | None = None
    los_elevation_deg: between(ge=-90.0, le=90.0) | None = None


class ModelErrorConfig(StrictModel):
    """The aircraft the chaser really is, relative to the model its controller assumes.

    aero_scale multiplies all six aerodynamic coefficients of the plant, control_scale its
    moment control derivatives, mass_scale and inertia_scale its mass and inertias. The
    controller always uses the nominal model. All 1.0: no model error. Each is within
    MIN_MODEL_SCALE..MAX_MODEL_SCALE (a tenth to ten times the model).
    """

    aero_scale: between(ge=MIN_MODEL_SCALE, le=MAX_MODEL_SCALE) = 1.0
    control_scale: between(ge=MIN_MODEL_SCALE, le=MAX_MODEL_SCALE) = 1.0
    mass_scale: between(ge=MIN_MODEL_SCALE, le=MAX_MODEL_SCALE) = 1.0
    inertia_scale: between(ge=MIN_MODEL_SCALE, le=MAX_MODEL_SCALE) = 1.0


class SensorConfig(StrictModel):
    """1-sigma white noise on the chaser states the controller sees (seeded, reproducible).

    Each sigma is bounded by the size of what it blurs: speed 100 m/s, angle of attack and
    sideslip 45 deg (the tables' span), attitude 180 deg, rates 360 deg/s, position 10 km.
    """

    seed: Annotated[int, Field(strict=True, ge=0, lt=2**52)] = 0
    """Below 2**52 so that it travels exactly in the engine's float64 parameter vector."""
    speed_mps: between(ge=0.0, le=100.0) = 0.0
    alpha_beta_deg: between(ge=0.0, le=45.0) = 0.0
    attitude_deg: between(ge=0.0, le=180.0) = 0.0
    rates_dps: between(ge=0.0, le=360.0) = 0.0
    position_m: between(ge=0.0, le=10_000.0) = 0.0
    latency_s: between(ge=0.0, le=MAX_DURATION_S) = 0.0
    """Transport delay on everything the law measures, s (a whole number of plant steps)."""
    sample_rate_hz: Positive | None = None
    """The law's (and the throttle's) rate; None: every plant step. Commands are held between samples."""


class SimulationConfig(StrictModel):
    """Fixed-step RK4 settings."""

    duration_s: between(gt=0.0, le=MAX_DURATION_S) = 130.0
    """At most MAX_STEPS steps of step_s."""
    step_s: between(gt=0.0, le=0.05) = 0.01
    actuators: Annotated[bool, Field(strict=True)] = True
    xcg: between(ge=0.0, le=1.0) = 0.35
    tables: Literal["textbook", "aerobench", "nasa-s119"] = "textbook"

    @model_validator(mode="after")
    def _whole_steps(self):
        steps = self.duration_s / self.step_s
        if steps > MAX_STEPS + 0.5:
            count = f"{round(steps):,}" if steps < 1e9 else f"{steps:.6g}"
            raise ValueError(
                f"duration_s {self.duration_s:g} at step_s {self.step_s:g} is {count} steps; at most "
                f"{MAX_STEPS:,} per run (a history row per step must fit in memory)"
            )
        n = round(steps)
        if n < 1 or abs(n * self.step_s - self.duration_s) > 1e-6 * self.step_s:
            raise ValueError(f"duration_s ({self.duration_s:g}) must be a whole number of steps of {self.step_s:g} s")
        return self

    @property
    def n_steps(self) -> int:
        """Number of integration steps."""
        return round(self.duration_s / self.step_s)


class SiteConfig(StrictModel):
    """Where the flat-earth origin (north = east = altitude = 0) lies on the WGS-84 ellipsoid,
    for exports such as Tacview ACMI. Default: over the Gulf of Mexico, off Eglin AFB, at sea level."""

    latitude_deg: between(ge=-90.0, le=90.0) = 30.0
    longitude_deg: between(ge=-180.0, le=180.0) = -86.5
    ground_elevation_m: between(ge=-500.0, le=9000.0) = 0.0


class Scenario(StrictModel):
    """A validated engagement scenario (SI units and degrees)."""

    name: Annotated[str, Field(strict=True)] = "custom"
    chaser: ChaserConfig = ChaserConfig()
    target: TargetConfig = TargetConfig()
    controller: ControllerConfig = ControllerConfig()
    range_keeper: RangeKeeperConfig = RangeKeeperConfig()
    simulation: SimulationConfig = SimulationConfig()
    geometry: GeometryConfig = GeometryConfig()
    model: ModelErrorConfig = ModelErrorConfig()
    sensors: SensorConfig = SensorConfig()
    site: SiteConfig = SiteConfig()
    wind: WindConfig | None = None
    turbulence: TurbulenceConfig | None = None
    gust: GustConfig | None = None

    @model_validator(mode="after")
    def _air_and_sensors_fit_the_run(self):
        sim, sens = self.simulation, self.sensors
        check_against_run(self.gust, sim.duration_s, self.chaser.speed_mps, wind=self.wind)
        if sens.latency_s > sim.duration_s:
            raise ValueError(f"sensors.latency_s: {sens.latency_s:g} s is longer than the run ({sim.duration_s:g} s)")
        if abs(round(sens.latency_s / sim.step_s) * sim.step_s - sens.latency_s) > 1e-9:
            raise ValueError(
                f"sensors.latency_s: {sens.latency_s:g} s must be a whole number of steps of {sim.step_s:g} s"
            )
        if sens.sample_rate_hz is not None:
            plant_hz = 1.0 / sim.step_s
            if sens.sample_rate_hz < MIN_SAMPLE_RATE_HZ:
                raise ValueError(
                    f"sensors.sample_rate_hz: {sens.sample_rate_hz:.6g} Hz is below {MIN_SAMPLE_RATE_HZ:g} Hz: the law "
                    "must sample at least once a second of flight (the F-16's roll and pitch modes settle within a "
                    "second and its Dutch roll oscillates at 0.5 Hz; between samples it flies open loop)"
                )
            if sens.sample_rate_hz > plant_hz * (1 + 1e-9):
                raise ValueError(
                    f"sensors.sample_rate_hz: {sens.sample_rate_hz:g} Hz is above the plant's rate ({plant_hz:g} Hz)"
                )
            n = round(plant_hz / sens.sample_rate_hz)
            if abs(n / plant_hz - 1.0 / sens.sample_rate_hz) > 1e-9:
                raise ValueError(
                    f"sensors.sample_rate_hz: {sens.sample_rate_hz:g} Hz must divide the plant's rate ({plant_hz:g} Hz)"
                )
        return self

    @property
    def latency_steps(self) -> int:
        """Sensor latency in plant steps."""
        return round(self.sensors.latency_s / self.simulation.step_s)

    @property
    def sample_steps(self) -> int:
        """Plant steps between two law samples."""
        rate = self.sensors.sample_rate_hz
        return 1 if rate is None else round(1.0 / (rate * self.simulation.step_s))

    @model_validator(mode="after")
    def _separated(self):
        north, east, alt = self.target_position_m()
        if alt < 0.0:
            raise ValueError(f"geometry: the target would start below the ground (altitude {alt:.1f} m)")
        c = self.chaser
        d = math.dist((c.north_m, c.east_m, c.altitude_m), (north, east, alt))
        if d < 10.0:
            raise ValueError(f"target is on top of the chaser (initial range {d:.3g} m; at least 10 m needed)")
        return self

    def initial_geometry(self) -> tuple[float, float, float]:
        """Initial (range m, LOS bearing deg, LOS elevation deg) of the target from the chaser."""
        c, t, g = self.chaser, self.target, self.geometry
        dn, de, dh = t.north_m - c.north_m, t.east_m - c.east_m, t.altitude_m - c.altitude_m
        rng = math.sqrt(dn * dn + de * de + dh * dh)
        bearing = math.degrees(math.atan2(de, dn))
        elevation = math.degrees(math.atan2(dh, math.hypot(dn, de))) if rng > 0 else 0.0
        return (
            g.range_m if g.range_m is not None else rng,
            g.los_bearing_deg if g.los_bearing_deg is not None else bearing,
            g.los_elevation_deg if g.los_elevation_deg is not None else elevation,
        )

    def initial_los_error_deg(self) -> float:
        """The LOS error at t = 0 (method.md: the angle between velocity and LOS), deg.

        The chaser starts trimmed for wings-level, level flight at its heading, so its
        velocity is horizontal along ``chaser.heading_deg`` (flight-path angle = pitch -
        alpha = 0, no sideslip); the LOS error follows from the initial geometry alone:
        cos(error) = cos(LOS elevation) cos(LOS bearing - heading).
        """
        _, bearing, elevation = self.initial_geometry()
        rel = math.radians(bearing - self.chaser.heading_deg)
        cos_err = math.cos(math.radians(elevation)) * math.cos(rel)
        return math.degrees(math.acos(max(-1.0, min(1.0, cos_err))))

    def target_position_m(self) -> tuple[float, float, float]:
        """The target's initial (north, east, altitude) in m, with ``geometry`` applied."""
        g, t = self.geometry, self.target
        if g.range_m is None and g.los_bearing_deg is None and g.los_elevation_deg is None:
            return t.north_m, t.east_m, t.altitude_m
        rng, bearing, elevation = self.initial_geometry()
        c = self.chaser
        horiz = rng * math.cos(math.radians(elevation))
        return (
            c.north_m + horiz * math.cos(math.radians(bearing)),
            c.east_m + horiz * math.sin(math.radians(bearing)),
            c.altitude_m + rng * math.sin(math.radians(elevation)),
        )

    def law(self, kind: str | type[Law] | Law | None = None) -> Law:
        """The law that flies this scenario (or ``kind``), with its ``[controller.<name>]`` parameters.

        Raises ``ValueError`` (a :class:`~smigc.laws.LawError`) naming the law or the parameter.
        """
        if isinstance(kind, Law):
            return kind
        cls = law_class(self.controller.kind if kind is None else kind)
        return cls(self.controller.tables().get(cls.name, {}))

    def controller_params(self, kind: str | None = None) -> Law:
        """Alias of :meth:`law` (the name of smigc 0.1)."""
        return self.law(kind)

    def validate_laws(self) -> None:
        """Check the law named by ``controller.kind`` and every ``[controller.<law>]`` table."""
        try:
            kind_cls = law_class(self.controller.kind)
        except LawError as exc:
            raise LawError(f"controller.kind: {exc}") from None
        kind_cls(self.controller.tables().get(kind_cls.name, {}))
        for name, table in self.controller.tables().items():
            if name == kind_cls.name:
                continue
            if name not in known_laws():
                near = difflib.get_close_matches(name.lower(), [kind_cls.name, *known_laws()], n=1, cutoff=0.6)
                hint = f" (did you mean [controller.{near[0]}]?)" if near else ""
                raise LawError(
                    f"controller.{name}: no such law{hint} (known: {', '.join(known_laws())}; a law of your own "
                    "gets its table under its `name`)"
                )
            law_class(name)(table)

    def range_keeper_params(self) -> RangeKeeper:
        """The range keeper's parameter object."""
        rk = self.range_keeper
        return RangeKeeper(
            desired_range_m=rk.desired_range_m,
            range_gain_per_s=rk.range_gain_per_s,
            speed_gain_per_s=rk.speed_gain_per_s,
            braking_decel_mps2=rk.braking_decel_mps2,
            min_delta_speed_mps=rk.min_delta_speed_mps,
            max_delta_speed_mps=rk.max_delta_speed_mps,
        )

    def with_controller(self, kind: str) -> Scenario:
        """A copy flown by another law (any name :func:`smigc.laws.law_class` takes)."""
        if not isinstance(kind, str):
            raise LawError(f"controller.kind: with_controller takes a law's name or 'module:Class', got {kind!r}")
        try:
            cls = law_class(kind)
        except LawError as exc:
            raise LawError(f"controller.kind: {exc}") from None
        cls(self.controller.tables().get(cls.name, {}))
        kind = canonical_name(kind.strip())
        return self.model_copy(update={"controller": self.controller.model_copy(update={"kind": kind})})


def section_type(annotation) -> type[BaseModel] | None:
    """The settings model a field holds (``WindConfig`` for ``WindConfig | None``), or None."""
    import types as _types
    import typing

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    if typing.get_origin(annotation) in (typing.Union, _types.UnionType):
        models = [a for a in typing.get_args(annotation) if isinstance(a, type) and issubclass(a, BaseModel)]
        if len(models) == 1:
            return models[0]
    return None


def section_model(path: tuple | list) -> type[BaseModel] | None:
    """The pydantic model of the scenario section at ``path`` (``("target", "maneuver")``), if any."""
    model: type[BaseModel] = Scenario
    for part in path:
        field = model.model_fields.get(str(part))
        sub = section_type(field.annotation) if field is not None else None
        if sub is None:
            return None
        model = sub
    return model


def unknown_key_message(section: tuple | list, key: str) -> str:
    """Why ``key`` is not valid in ``section``: the valid keys there and the nearest one.

    Parameters
    ----------
    section
        Path of the section (``()`` for the top level, ``("sensors",)``...).
    key
        The unknown key as written.
    """
    model = section_model(section)
    if model is None:
        return "unknown key (check the spelling)"
    where = f"[{'.'.join(map(str, section))}]" if section else "the top level"
    return unknown_key_text(list(model.model_fields), where, key)


_TYPE_NAMES = {"float_type": "a number", "int_type": "an integer", "bool_type": "true or false"}


def scenario_warnings(scenario: Scenario) -> list[str]:
    """Valid settings that probably do not do what was meant (one line each)."""
    m = scenario.target.maneuver
    if m.kind in ("turn", "weave") and m.turn_rate_dps == 0.0:
        return [
            f"target.maneuver.kind = {m.kind!r} with turn_rate_dps = 0: the target flies straight; "
            "set target.maneuver.turn_rate_dps"
        ]
    return []


_UNION_TAKES = {("gust", "direction"): "'u', 'v', 'w' or a body-axes vector [x, y, z]"}
"""What a field that takes two kinds of value takes, in words (others are described from their kinds)."""


def _format_validation_error(exc: ValidationError, source: str) -> str:
    parts = []
    for err in merge_union_errors(exc.errors(), _UNION_TAKES):
        loc = ".".join(str(p) for p in err["loc"]) or "scenario"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = unknown_key_message(err["loc"][:-1], err["loc"][-1])
        elif err["type"] in _TYPE_NAMES and isinstance(err.get("input"), str):
            msg = f"expected {_TYPE_NAMES[err['type']]}, got the text {err['input']!r} (write it without quotes)"
        elif err["type"] in _TYPE_NAMES:
            msg = f"expected {_TYPE_NAMES[err['type']]}, got {err.get('input')!r}"
        elif err["type"] != "union_merged":
            msg = error_text(err)
        head = msg.split(":", 1)[0]
        if not err["loc"] and "." in head and " " not in head:
            parts.append(msg)  # a whole-scenario rule that names its own field
            continue
        parts.append(f"{loc}: {msg}")
    return f"{source}: " + "; ".join(parts)


def scenario_from_dict(data: dict, *, source: str = "scenario", name: str | None = None) -> Scenario:
    """Validate a plain dict (e.g. parsed TOML) into a :class:`Scenario`."""
    if name is not None and "name" not in data:
        data = {**data, "name": name}
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ValueError(_format_validation_error(exc, source)) from None
    try:
        scenario.validate_laws()
    except LawError as exc:
        raise LawError(f"{source}: {exc}") from None
    return scenario


def read_toml(spec: str | Path) -> tuple[dict, str, str]:
    """Parse a preset name or a TOML file: (data, source for messages, scenario name).

    A file's ``[controller] kind = "path/file.py:Class"`` is resolved against the file's folder.
    """
    preset = isinstance(spec, str) and spec in PRESETS
    if preset:
        text = resources.files("smigc").joinpath(f"scenarios/{spec}.toml").read_text()
        source, name = f"preset {spec!r}", spec
    else:
        path = Path(spec)
        if not path.is_file():
            raise ValueError(f"scenario {str(spec)!r}: no such preset or file (presets: {', '.join(PRESETS)})")
        text = path.read_text()
        source, name = str(path), path.stem
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{source}: invalid TOML: {exc}") from None
    if not preset:
        _law_file_beside(data, Path(spec).parent)
    return data, source, name


def _law_file_beside(data: dict, folder: Path) -> None:
    """A ``[controller] kind = "path/file.py:Class"`` read from a file is relative to that file's folder."""
    controller = data.get("controller")
    if isinstance(controller, dict) and isinstance(controller.get("kind"), str):
        controller["kind"] = resolve_law_spec(controller["kind"], folder)


def load_scenario(spec: str | Path = "paper") -> Scenario:
    """Load a preset (``"paper"``) or a TOML file into a validated :class:`Scenario`.

    A campaign file's ``[dispersions]`` table is left to :mod:`smigc.studies.montecarlo`: this
    returns its nominal scenario.

    Raises
    ------
    ValueError
        With a one-line message naming the file and the field at fault.
    """
    data, source, name = read_toml(spec)
    data.pop("dispersions", None)
    return scenario_from_dict(data, source=source, name=name)
