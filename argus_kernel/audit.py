"""Append-only, hash-chained audit log in JSON Lines (issue 5; SPEC §1 `audit_path`) and its replay.

Line 1 is a header (the config, its digest, the format version); then one line per frame, each
`{"type": "frame", "seq": n, "prev": <hash of the previous line>, "record": {...}, "hash": h}` with
h = SHA-256(prev ‖ canonical JSON of the record); `kernel.reset()` writes a `{"type": "reset"}` line into
the chain. Each line is written whole and flushed, so a crash loses at most the line being written.

`replay(path)` re-executes the logged frames from the log alone and compares every decision bit for bit
(canonical JSON of everything but the timings).
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from typing import IO, Any

from argus_kernel.config import KernelConfig

__all__ = ["FORMAT", "AuditLog", "ReplayResult", "canonical", "replay"]

FORMAT = "argus-kernel-audit/1"
_VOLATILE = ("timings", "overrun", "frame")  # not part of the decision (the frame is the input)


def canonical(obj: Any) -> str:
    """Canonical JSON: sorted keys, no spaces, floats as repr (exact), NaN/inf allowed as JSON extensions."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def _chain(prev: str, payload: Any) -> str:
    return hashlib.sha256((prev + canonical(payload)).encode()).hexdigest()


class AuditLog:
    """Writer of one log file (see the module docstring)."""

    def __init__(self, path: str, config: KernelConfig, *, fsync: bool = False) -> None:
        self._fh: IO[str] | None = open(path, "a", encoding="utf-8")  # noqa: SIM115 - closed by close()
        self._fsync = fsync
        self._seq = 0
        header = {"type": "header", "format": FORMAT, "config": config.to_json(), "config_digest": config.digest()}
        self._prev = _chain("", header)
        self._write({**header, "hash": self._prev})

    def _write(self, obj: dict[str, Any]) -> None:
        if self._fh is None:
            return
        self._fh.write(canonical(obj) + "\n")
        self._fh.flush()
        if self._fsync:
            os.fsync(self._fh.fileno())

    def append(self, record: dict[str, Any]) -> None:
        self._seq += 1
        h = _chain(self._prev, {"seq": self._seq, "record": record})
        self._write({"type": "frame", "seq": self._seq, "prev": self._prev, "record": record, "hash": h})
        self._prev = h

    def mark_reset(self) -> None:
        self._seq += 1
        h = _chain(self._prev, {"seq": self._seq, "reset": True})
        self._write({"type": "reset", "seq": self._seq, "prev": self._prev, "hash": h})
        self._prev = h

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


@dataclass
class ReplayResult:
    ok: bool
    frames: int
    message: str
    line: int | None = None  # 1-based line number of the first diverging / tampered record


def _decision_view(record: dict[str, Any]) -> str:
    return canonical({k: v for k, v in record.items() if k not in _VOLATILE})


def replay(path: str) -> ReplayResult:
    """Check the hash chain and re-execute every frame; the first problem is reported with its line."""
    from argus_kernel.kernel import ArgusKernel
    from argus_kernel.scene import Frame

    with open(path, encoding="utf-8") as fh:
        lines = fh.read().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines:
        return ReplayResult(False, 0, "empty log", 1)
    try:
        header = json.loads(lines[0])
        claimed = header.pop("hash")
        if header.get("type") != "header" or _chain("", header) != claimed:
            return ReplayResult(False, 0, "header hash mismatch (tampered header)", 1)
        config = KernelConfig.from_json(header["config"])
    except Exception as err:
        return ReplayResult(False, 0, f"unreadable header: {err}", 1)
    kernel = ArgusKernel(config)
    prev, frames = claimed, 0
    for n, line in enumerate(lines[1:], start=2):
        try:
            obj = json.loads(line)
            h = obj.pop("hash")
            if obj.get("prev") != prev:
                return ReplayResult(False, frames, "chain broken (record removed, reordered or edited)", n)
            if obj["type"] == "frame":
                expect = _chain(prev, {"seq": obj["seq"], "record": obj["record"]})
            else:
                expect = _chain(prev, {"seq": obj["seq"], "reset": True})
            if expect != h:
                return ReplayResult(False, frames, "record hash mismatch (tampered record)", n)
            prev = h
            if obj["type"] == "reset":
                kernel.reset()
                continue
            logged = obj["record"]
            decision = kernel.step(Frame.from_json(logged["frame"]))
        except Exception as err:
            return ReplayResult(False, frames, f"unreadable record: {type(err).__name__}: {err}", n)
        frames += 1
        if _decision_view(decision.record) != _decision_view(logged):
            return ReplayResult(False, frames, "decision diverges from the logged one", n)
    return ReplayResult(True, frames, f"{frames} frames replayed bit-identically")
