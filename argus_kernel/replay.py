"""Replay of an audit log v2 (docs/specification.md §6 revision 2; docs/kernel.md "Audit log"): check the
hash chain of every segment and re-execute every frame on a fresh kernel, so that a log shows whether the
decisions it records are the ones this code makes.

Its own module, above `argus_kernel.kernel` and `argus_kernel.audit` (the log writer the kernel uses), so that
neither imports the other's user: replay needs the kernel, the kernel needs the writer. Runtime imports:
standard library and numpy.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from argus_kernel.audit import _VOLATILE, FORMAT, _chain, audit_key_from_env, canonical
from argus_kernel.config import KernelConfig
from argus_kernel.kernel import ArgusKernel
from argus_kernel.scene import Frame

__all__ = ["ReplayResult", "replay"]


@dataclass
class ReplayResult:
    """The outcome of `replay`: whether the log re-verified, how many frames were replayed, why not
    (``message``, ``outcome``), and the line of the first diverging or tampered record."""

    ok: bool
    frames: int
    message: str
    line: int | None = None  # 1-based line number of the first diverging / tampered record
    #: sealed | unsealed | torn | tampered | diverged | wrong key | key required | wrong version | unreadable
    outcome: str = ""


def _decision_view(record: dict[str, Any]) -> str:
    return canonical({k: v for k, v in record.items() if k not in _VOLATILE})


def replay(path: str, key: bytes | None = None) -> ReplayResult:
    """Check the chain of every segment and re-execute every frame (module docstring)."""
    key = key if key is not None else audit_key_from_env()
    with open(path, encoding="utf-8", errors="replace") as fh:
        text = fh.read()
    torn = bool(text) and not text.endswith("\n")
    lines = text.split("\n")
    if not torn and lines and lines[-1] == "":
        lines.pop()
    if not lines or lines == [""]:
        return ReplayResult(False, 0, "empty log", 1, "unreadable")
    prev, frames, sealed = "", 0, False
    kernel: ArgusKernel | None = None
    kernel_key: bytes | None = None
    notes: list[str] = []
    last = len(lines)
    for n, line in enumerate(lines, start=1):
        if torn and n == last:
            return ReplayResult(False, frames, f"torn last line (crash): {frames} frames verified before it", n,
                                "torn")
        if not line:  # the fresh line after a torn one: the next header says so
            continue
        try:
            obj = json.loads(line)
        except ValueError:
            nxt = lines[n] if n < last else ""
            if '"after_torn_line":true' in nxt and '"type":"header"' in nxt:
                notes.append(f"torn line {n} (a crash), then a new segment")
                continue
            return ReplayResult(False, frames, f"line {n} is not JSON (tampered)", n, "tampered")
        try:
            h = obj.pop("hash")
            kind = obj.get("type")
            if kind == "header":
                if obj.get("format") != FORMAT:
                    return ReplayResult(False, frames, f"wrong version: format {obj.get('format')!r}, this replay "
                                        f"reads {FORMAT!r}", n, "wrong version")
                mac = obj.get("mac")
                if mac == "hmac-sha256" and key is None:
                    return ReplayResult(False, frames, "key required: the log is keyed (HMAC-SHA256)", n,
                                        "key required")
                use = key if mac == "hmac-sha256" else None
                if obj.get("prev", "") != prev:
                    return ReplayResult(False, frames, "segment does not continue the chain (tampered or "
                                        "spliced)", n, "tampered")
                if _chain(prev, obj, use) != h:
                    if mac == "hmac-sha256" and n == 1:
                        return ReplayResult(False, frames, "wrong key (or tampered header)", n, "wrong key")
                    return ReplayResult(False, frames, "header hash mismatch (tampered header)", n, "tampered")
                config = KernelConfig.from_json(obj["config"])
                if config.digest() != obj.get("config_digest"):
                    return ReplayResult(False, frames, "config digest does not match the config (tampered)", n,
                                        "tampered")
                kernel = ArgusKernel(config)  # a new segment: a new kernel, as when it was written
                kernel_key = use
                prev, sealed = h, False
                continue
            if kernel is None:
                return ReplayResult(False, frames, "record before any header", n, "unreadable")
            if sealed:
                return ReplayResult(False, frames, "line after the seal (tampered)", n, "tampered")
            if obj.get("prev") != prev:
                return ReplayResult(False, frames, "chain broken (record removed, reordered or edited)", n,
                                    "tampered")
            if kind == "frame":
                expect = _chain(prev, {"seq": obj["seq"], "record": obj["record"]}, kernel_key)
            elif kind == "reset":
                expect = _chain(prev, {"seq": obj["seq"], "reset": True}, kernel_key)
            elif kind == "seal":
                expect = _chain(prev, obj, kernel_key)
            else:
                return ReplayResult(False, frames, f"unknown line type {kind!r}", n, "tampered")
            if expect != h:
                return ReplayResult(False, frames, "record hash mismatch (tampered record)", n, "tampered")
            prev = h
            if kind == "seal":
                sealed = True
                continue
            if kind == "reset":
                kernel.reset()
                continue
            logged = obj["record"]
            raw = logged.get("frame")
            kernel._replay_deadline = logged.get("deadline") or {}  # deadline events from the log, not the clock
            if isinstance(raw, dict) and "omitted" in raw:  # a frame kept as a stand-in (kernel.stand_in)
                decision = kernel.replay_stand_in(raw)
            else:
                decision = kernel.step(Frame.from_json(raw) if raw is not None else raw)  # type: ignore[arg-type]
        except Exception as err:
            return ReplayResult(False, frames, f"unreadable record: {type(err).__name__}: {err}", n, "unreadable")
        frames += 1
        if _decision_view(decision.record) != _decision_view(logged):
            return ReplayResult(False, frames, "decision diverges from the logged one", n, "diverged")
    extra = f" ({'; '.join(notes)})" if notes else ""
    if sealed:
        return ReplayResult(True, frames, f"sealed: {frames} frames replayed bit-identically{extra}", None, "sealed")
    return ReplayResult(False, frames, f"unsealed: {frames} frames verified (no seal: a crash or a truncation)"
                        f"{extra}", None, "unsealed")
