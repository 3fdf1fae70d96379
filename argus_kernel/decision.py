"""The kernel's output for one frame (SPEC §1): `Decision` — the controller, the trajectory dispatched, the
hazard flags, C^t and the audit record. Standard library only (and the input types it carries)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from argus_kernel.control import Control, HazardFlags
from argus_kernel.scene import Trajectory
from argus_kernel.values import (
    InputError,
    _brief,
    _get,
)

__all__ = ["Decision"]


@dataclass(frozen=True, slots=True)
class Decision:
    """The kernel's output for one frame (SPEC §1): the controller whose trajectory is dispatched, that
    trajectory, the hazard flags of the ADS trajectory, C^t (SPEC §3; None if no predicted collision) and
    the JSON-serialisable audit ``record`` (SPEC §6: ``record["input_errors"]``).

    Equality compares fields (``record`` by dict equality). ``record`` is a mutable dict, so a Decision is
    explicitly unhashable.
    """

    controller: Control
    trajectory: Trajectory
    flags: HazardFlags
    collision_frame: int | None
    record: dict[str, Any]

    __hash__ = None  # type: ignore[assignment]  # explicitly unhashable: ``record`` is a mutable dict

    def problems(self, path: str = "decision") -> list[str]:
        """Type errors of the fields and the trajectory's problems (a kernel self-check)."""
        out: list[str] = []
        if not isinstance(self.controller, Control):
            out.append(f"{path}.controller: must be a Control, got {_brief(self.controller)}")
        if isinstance(self.trajectory, Trajectory):
            out.extend(self.trajectory.problems(f"{path}.trajectory"))
        else:
            out.append(f"{path}.trajectory: must be a Trajectory, got {type(self.trajectory).__name__}")
        if not isinstance(self.flags, HazardFlags):
            out.append(f"{path}.flags: must be a HazardFlags, got {type(self.flags).__name__}")
        cf = self.collision_frame
        if cf is not None and (isinstance(cf, bool) or not isinstance(cf, int)):
            out.append(f"{path}.collision_frame: must be an int or None, got {_brief(cf)}")
        if not isinstance(self.record, dict):
            out.append(f"{path}.record: must be a dict, got {type(self.record).__name__}")
        return out

    def to_json(self) -> dict[str, Any]:
        """JSON-serialisable dict, field order."""
        f = self.flags
        return {
            "controller": self.controller.value,
            "trajectory": self.trajectory.to_json(),
            "flags": {"collision": f.collision, "signal": f.signal, "stall": f.stall},
            "collision_frame": self.collision_frame,
            "record": self.record,
        }

    @classmethod
    def from_json(cls, d: Mapping[str, Any], where: str = "decision") -> Decision:
        """Inverse of ``to_json``; raises ``InputError`` if ``d`` is malformed."""
        fl = _get(d, "flags", where)
        bits = [_get(fl, k, f"{where}.flags") for k in ("collision", "signal", "stall")]
        try:
            controller = Control(_get(d, "controller", where))
            flags = HazardFlags(*bits)
        except (ValueError, TypeError) as exc:
            raise InputError(f"{where}: {exc}") from exc
        record = _get(d, "record", where)
        if not isinstance(record, dict):
            raise InputError(f"{where}.record: expected a JSON object, got {type(record).__name__}")
        cf = _get(d, "collision_frame", where)
        if cf is not None and (isinstance(cf, bool) or not isinstance(cf, int)):
            raise InputError(f"{where}.collision_frame: expected an integer or null, got {_brief(cf)}")
        traj = Trajectory.from_json(_get(d, "trajectory", where), f"{where}.trajectory")
        return cls(controller, traj, flags, cf, dict(record))
