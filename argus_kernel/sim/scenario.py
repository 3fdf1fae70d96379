"""The scenario file format (TOML or JSON; docs/evaluation.md "Scenario format") and its loader.

A scenario is one file: a road, the ego with its route, participants and signals. Users add scenarios by
dropping a file into a folder and passing ``--scenarios DIR`` (or a file); no code. Unknown keys are errors
(a typo must not silently change a scenario). Road coordinates (s, d): arc length along the road's right
edge and offset to its left (lane i's centre is at d = (i + ½) · lane_width).
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from argus_kernel.sim.road import Polyline, Road, RoutePlan
from argus_kernel.sim.vehicle import VehicleState
from argus_kernel.sim.world import BrakeEvent, LaneChange, Signal, SimActor, Trigger, World

__all__ = ["SKILLS", "Scenario", "ScenarioError", "builtin_scenarios", "load_scenario", "load_scenarios"]

SKILLS = ("Merge", "Overtake", "EmgBrake", "GiveWay", "TSign")  # Bench2Drive's skill groups
_SIZES = {"VEHICLE": (4.6, 1.9), "PEDESTRIAN": (0.6, 0.6), "STATIC": (4.5, 2.0)}


class ScenarioError(ValueError):
    """A scenario file that does not follow the format; the message names the file and the key."""


def _keys(where: str, table: Mapping[str, Any], allowed: set[str],
          required: frozenset[str] | set[str] = frozenset()) -> None:
    if not isinstance(table, Mapping):
        raise ScenarioError(f"{where}: must be a table, got {type(table).__name__}")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}")
    missing = sorted(required - set(table))
    if missing:
        raise ScenarioError(f"{where}: missing key(s) {', '.join(missing)}")


def _num(where: str, table: Mapping[str, Any], key: str, default: float, lo: float, hi: float) -> float:
    """``table[key]`` (or ``default``) as a finite float in [lo, hi], else `ScenarioError` naming the key."""
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(f"{where}.{key}: must be a number, got {type(value).__name__}")
    try:
        x = float(value)
    except OverflowError:
        raise ScenarioError(f"{where}.{key}: {value!r} is too large") from None
    if not (math.isfinite(x) and lo <= x <= hi):
        raise ScenarioError(f"{where}.{key}: must be finite and in [{lo:g}, {hi:g}], got {x!r}")
    return x


def _int(where: str, table: Mapping[str, Any], key: str, default: int, lo: int, hi: int) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ScenarioError(f"{where}.{key}: must be a whole number in [{lo}, {hi}], got {value!r}")
    return int(value)


def _trigger(where: str, spec: Mapping[str, Any] | None) -> Trigger:
    if spec is None:
        return Trigger()
    _keys(where, spec, {"time", "ego_s"})
    return Trigger(spec.get("time"), spec.get("ego_s"))


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario (the file's content, validated); `build()` makes a fresh `World`."""

    name: str
    skill: str
    hazards: tuple[str, ...]
    description: str
    case_study: str
    data: Mapping[str, Any]
    source: str

    def build(self) -> World:
        """A fresh `World` from the file's data (new objects on every call: runs share no state). Raises
        `ScenarioError` naming the key for a number out of range; the loader builds every scenario once to check it."""
        d = self.data
        where = self.source
        rd = d["road"]
        w = f"{where}: road"
        lanes_n, opposite = _int(w, rd, "lanes", 2, 1, 8), _int(w, rd, "opposite_lanes", 0, 0, 8)
        road = Road(lanes=lanes_n, opposite_lanes=opposite,
                    lane_width=_num(w, rd, "lane_width", 3.5, 2.0, 6.0), start=tuple(rd.get("start", (0.0, 0.0, 0.0))),
                    segments=[tuple(seg) for seg in rd.get("segments", [["straight", 200.0]])],
                    gaps=[tuple(g) for g in rd.get("gaps", [])])
        eg = d["ego"]
        w = f"{where}: ego"
        lane = _int(w, eg, "lane", 0, 0, lanes_n + opposite - 1)
        s0 = _num(w, eg, "s", 5.0, 0.0, 1e5)
        _num(w, eg, "speed", 0.0, 0.0, 60.0)
        x, y, h = road.to_xy(s0, road.lane_offset(lane))
        ego = VehicleState(float(x[0]), float(y[0]), float(h[0]), float(eg.get("speed", 0.0)))
        route = [(int(a), float(b)) for a, b in eg.get("route", [[lane, 0.0]])]
        plan = RoutePlan(road, route, s0, float(eg.get("route_end", road.length - 10.0)),
                         float(eg.get("transition", 25.0)))
        actors = [self._actor(f"{where}: actors[{i}]", road, a) for i, a in enumerate(d.get("actors", []))]
        signals: list[Signal] = []
        for i, g in enumerate(d.get("signals", [])):
            w = f"{where}: signals[{i}]"
            _keys(w, g, {"id", "kind", "lane", "lanes", "s", "phases", "trigger"}, {"id", "kind", "s"})
            kind = str(g["kind"]).upper()
            if kind not in ("STOP_SIGN", "TRAFFIC_LIGHT"):
                raise ScenarioError(f"{w}: kind must be stop_sign or traffic_light, got {g['kind']!r}")
            n_all = lanes_n + opposite
            lanes = g.get("lanes", [_int(w, g, "lane", 0, 0, n_all - 1)])
            if not isinstance(lanes, list) or not all(isinstance(q, int) and not isinstance(q, bool)
                                                      and 0 <= q < n_all for q in lanes):
                raise ScenarioError(f"{w}.lanes: must be a list of lane indices in [0, {n_all - 1}]")
            _num(w, g, "s", 0.0, 0.0, 1e5)
            phases = [(str(p[0]).upper(), float(p[1])) for p in g.get("phases", [["RED", 1e9]])]
            for lane_i in lanes:
                sid = str(g["id"]) if len(lanes) == 1 else f"{g['id']}:{lane_i}"
                signals.append(Signal(sid, kind, int(lane_i), float(g["s"]), phases=phases,
                                      trigger=_trigger(w + ".trigger", g.get("trigger"))))
        return World(road, ego, plan, actors, signals, speed_limit=_num(where, d, "speed_limit", 8.33, 0.1, 60.0),
                     time_limit=_num(where, d, "time_limit", 60.0, 0.05, 3600.0),
                     stall_seconds=_num(where, d, "stall_seconds", 12.0, 0.05, 3600.0))

    @staticmethod
    def _actor(where: str, road: Road, a: Mapping[str, Any]) -> SimActor:
        _keys(where, a, {"id", "kind", "behaviour", "lane", "s", "d", "heading", "speed", "v0", "headway", "length",
                         "width", "lane_changes", "brakes", "path_sd", "path_xy", "trigger", "accel", "obey_lights",
                         "reactive_lane_change", "stop_at_end"}, {"id", "kind"})
        kind = str(a["kind"]).upper()
        if kind not in _SIZES:
            raise ScenarioError(f"{where}: kind must be vehicle, pedestrian or static, got {a['kind']!r}")
        default = "static" if kind == "STATIC" else ("idm" if kind == "VEHICLE" else "path")
        behaviour = str(a.get("behaviour", default))
        if behaviour not in ("idm", "path", "static"):
            raise ScenarioError(f"{where}: behaviour must be idm, path or static, got {behaviour!r}")
        length = _num(where, a, "length", _SIZES[kind][0], 0.05, 50.0)
        width = _num(where, a, "width", _SIZES[kind][1], 0.05, 50.0)
        speed = _num(where, a, "speed", 0.0, 0.0, 60.0)
        for key in ("s", "d", "heading", "v0", "headway", "accel"):
            if key in a:
                _num(where, a, key, 0.0, -1e5, 1e5)
        actor = SimActor(str(a["id"]), kind, VehicleState(0.0, 0.0, 0.0, speed, length, width), behaviour)
        if behaviour == "path":
            if "path_sd" in a:
                pts = np.asarray(a["path_sd"], dtype=float)
                x, y, _ = road.to_xy(pts[:, 0], pts[:, 1])
                xy = np.stack([x, y], axis=1)
            elif "path_xy" in a:
                xy = np.asarray(a["path_xy"], dtype=float)
            else:
                raise ScenarioError(f"{where}: a path actor needs path_sd or path_xy")
            actor.path = Polyline(xy)
            px, py, ph = actor.path.at(0.0)
            actor.state.x, actor.state.y, actor.state.heading = float(px[0]), float(py[0]), float(ph[0])
            actor.state.speed = 0.0
            actor.v0 = float(a.get("v0", speed))
            actor.trigger = _trigger(where + ".trigger", a.get("trigger"))
            actor.accel = float(a.get("accel", 2.0))
            actor.stop_at_end = bool(a.get("stop_at_end", True))
            return actor
        lane = _int(where, a, "lane", 0, 0, road.lanes + road.opposite_lanes - 1)
        s = float(a.get("s", 0.0))
        d = float(a.get("d", road.lane_offset(lane)))
        x, y, h = road.to_xy(s, d)
        direction = road.lane_direction(lane)
        heading = float(h[0]) + (0.0 if direction > 0 else math.pi) + math.radians(float(a.get("heading", 0.0)))
        actor.state.x, actor.state.y, actor.state.heading = float(x[0]), float(y[0]), heading
        actor.lane = lane
        if behaviour == "static":
            actor.state.speed = 0.0
            return actor
        actor.v0 = float(a.get("v0", speed))
        actor.idm_T = float(a.get("headway", 1.2))
        actor.obey_lights = bool(a.get("obey_lights", True))
        actor.reactive_lane_change = bool(a.get("reactive_lane_change", True))
        for j, lc in enumerate(a.get("lane_changes", [])):
            w = f"{where}.lane_changes[{j}]"
            _keys(w, lc, {"to", "time", "ego_s", "length"}, {"to"})
            actor.lane_changes.append(LaneChange(int(lc["to"]), Trigger(lc.get("time"), lc.get("ego_s")),
                                                 float(lc.get("length", 25.0))))
        for j, br in enumerate(a.get("brakes", [])):
            w = f"{where}.brakes[{j}]"
            _keys(w, br, {"time", "ego_s", "decel", "hold"})
            actor.brakes.append(BrakeEvent(Trigger(br.get("time"), br.get("ego_s")), float(br.get("decel", 6.0)),
                                           float(br.get("hold", 1e9))))
        return actor


def _parse(text: str, source: str) -> Scenario:
    """Parse and validate one scenario; every malformed input is a `ScenarioError` naming the file (and the
    key where there is one): wrong types, deep nesting, huge or non-finite numbers, ranges."""
    try:
        return _parse_checked(text, source)
    except ScenarioError:
        raise
    except (RecursionError, MemoryError) as err:
        raise ScenarioError(f"{source}: too deeply nested or too large ({type(err).__name__})") from None
    except Exception as err:  # anything else the format does not foresee
        raise ScenarioError(f"{source}: {type(err).__name__}: {err}") from None


def _parse_checked(text: str, source: str) -> Scenario:
    try:
        data: dict[str, Any] = json.loads(text) if source.endswith(".json") else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as err:
        raise ScenarioError(f"{source}: {err}") from err
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: the top level must be a table, got {type(data).__name__}")
    _keys(source, data, {"name", "skill", "hazards", "description", "case_study", "speed_limit", "time_limit",
                         "stall_seconds", "road", "ego", "actors", "signals"}, {"name", "skill", "road", "ego"})
    if not isinstance(data["skill"], str) or data["skill"] not in SKILLS:
        raise ScenarioError(f"{source}: skill must be one of {', '.join(SKILLS)}, got {data['skill']!r}")
    _keys(f"{source}: road", data["road"], {"lanes", "opposite_lanes", "lane_width", "start", "segments", "gaps"})
    _keys(f"{source}: ego", data["ego"], {"lane", "s", "speed", "route", "route_end", "transition"})
    sc = Scenario(str(data["name"]), str(data["skill"]), tuple(data.get("hazards", ())),
                  str(data.get("description", "")), str(data.get("case_study", "")), data, source)
    try:
        sc.build()  # every other error (bad numbers, bad geometry) shows up here, at load time
    except ScenarioError:
        raise
    except (ValueError, TypeError, KeyError, IndexError, OverflowError, AttributeError) as err:
        raise ScenarioError(f"{source}: {type(err).__name__}: {err}") from err
    return sc


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate one scenario file (``.json`` as JSON, anything else as TOML); `ScenarioError` naming the
    file when it cannot be read, is not UTF-8 or does not follow the format."""
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError(f"{p}: not UTF-8 text (byte {err.start})") from None
    except OSError as err:
        raise ScenarioError(f"{p}: cannot be read ({err.strerror})") from None
    return _parse(text, str(p))


def builtin_scenarios() -> list[Scenario]:
    """The shipped library (`argus_kernel/sim/scenarios/*.toml`), sorted by name."""
    root = resources.files("argus_kernel.sim") / "scenarios"
    out = [_parse(f.read_text(encoding="utf-8"), f"scenarios/{f.name}") for f in root.iterdir()
           if f.name.endswith((".toml", ".json"))]
    return sorted(out, key=lambda s: s.name)


def load_scenarios(specs: Sequence[str] | None) -> list[Scenario]:
    """Scenarios from names of built-ins, files or folders (None: the built-in library)."""
    lib = builtin_scenarios()
    if not specs:
        return lib
    by_name = {s.name: s for s in lib}
    out: list[Scenario] = []
    for spec in specs:
        p = Path(spec)
        if spec in by_name:
            out.append(by_name[spec])
        elif p.is_dir():
            out.extend(sorted((load_scenario(f) for f in p.iterdir() if f.suffix in (".toml", ".json")),
                              key=lambda s: s.name))
        elif p.is_file():
            out.append(load_scenario(p))
        else:
            raise ScenarioError(f"{spec}: not a built-in scenario ({', '.join(sorted(by_name))}), file or folder")
    names = [s.name for s in out]
    if len(set(names)) != len(names):
        raise ScenarioError(f"duplicate scenario names: {sorted({n for n in names if names.count(n) > 1})}")
    return out
