"""Append-only, hash-chained audit log v2 in JSON Lines (docs/specification.md §6 revision 2; docs/kernel.md
"Audit log and replay"): the writer the kernel uses. Replay, which needs the kernel, is `argus_kernel.replay`.

Lines (each written whole, then flushed):

* ``{"type": "header", "format", "software", "config", "config_digest", "mac", "segment", "prev", "hash"}``
  opens a *segment*. A new kernel on an existing log appends a new segment whose ``prev`` is the last hash
  of the file, so the segments form one chain (if the file ended in a torn line, the header records
  ``"after_torn_line": true`` and starts on a fresh line).
* ``{"type": "frame", "seq", "prev", "record", "timings", "hash"}``: one per `ArgusKernel.step`. The hash
  covers ``seq`` and the record *without* its measurements (``timings``, ``overrun``), which sit beside it:
  two runs of the same inputs give the same chain (the determinism comparison), and an edited timing is
  not detected (it is a measurement, not a decision).
* ``{"type": "reset", "seq", "prev", "hash"}`` for `kernel.reset()`.
* ``{"type": "seal", "frames", "last", "prev", "hash"}`` on a clean `close()`.

Hash: ``h = H(prev ‖ canonical JSON of the payload)`` with H = SHA-256, or HMAC-SHA256 under a key
(``key=`` bytes, or the environment: ``ARGUS_AUDIT_KEY`` (the key as text) or ``ARGUS_AUDIT_KEY_FILE``
(a file holding it)); the header says which (``mac``), never the key.

Threat model: without a key the chain detects accidental corruption and edits by anyone who does not
recompute the chain, but whoever can write the file can also forge a consistent one. With a key, forging
or editing a log needs the key; deleting whole trailing segments or lines is still possible and shows as
"unsealed". Nothing here protects the key itself.

`argus_kernel.replay.replay(path, key=None)` checks the chain and re-executes every logged frame from the
log alone, comparing each decision bit for bit; its outcome is one of ``sealed`` (OK), ``unsealed`` (every
line verified, no seal at the end: a crash or a truncation), ``torn`` (the last line is incomplete: a crash
while writing; everything before it verified), ``tampered`` (with the line), ``diverged`` (a decision
differs), ``wrong key``, ``key required``, ``wrong version`` or ``unreadable``.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
from typing import IO, Any

from argus_kernel.config import KernelConfig

__all__ = ["FORMAT", "AuditLog", "audit_key_from_env", "canonical"]

FORMAT = "argus-kernel-audit/2"
_MEASURED = ("timings", "overrun")  # kept beside the record, outside the hash
_VOLATILE = ("timings", "overrun", "frame")  # not part of the decision (the frame is the input)


def canonical(obj: Any) -> str:
    """Canonical JSON: sorted keys, no spaces, floats as repr (exact), NaN/inf allowed as JSON extensions."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def audit_key_from_env() -> bytes | None:
    """The HMAC key from ``ARGUS_AUDIT_KEY`` or the file named by ``ARGUS_AUDIT_KEY_FILE``, else None."""
    text = os.environ.get("ARGUS_AUDIT_KEY")
    if text:
        return text.encode("utf-8")
    name = os.environ.get("ARGUS_AUDIT_KEY_FILE")
    if name:
        with open(name, "rb") as fh:
            return fh.read().strip()
    return None


def _chain(prev: str, payload: Any, key: bytes | None) -> str:
    data = (prev + canonical(payload)).encode()
    if key is None:
        return hashlib.sha256(data).hexdigest()
    return hmac.new(key, data, hashlib.sha256).hexdigest()


def _software() -> str:
    from argus_kernel.version import __version__

    return f"argus_kernel {__version__}"


def _tail(path: str) -> tuple[str | None, int, bool]:
    """(last hash, number of segments, torn tail) of an existing log; (None, 0, False) for a new one."""
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return None, 0, False
    with open(path, encoding="utf-8", errors="replace") as fh:
        text = fh.read()
    torn = not text.endswith("\n")
    lines = text.split("\n")
    if torn:
        lines = lines[:-1]
    last, segments = None, 0
    for line in lines:
        if not line:
            continue
        try:
            obj = json.loads(line)
        except ValueError:
            continue
        if isinstance(obj, dict):
            last = obj.get("hash", last)
            segments += obj.get("type") == "header"
    return last, segments, torn


class AuditLog:
    """Writer of one log file (see the module docstring). Raises `OSError` when the file cannot be written;
    the kernel catches it, records it and closes the log (SPEC §6 never raise)."""

    def __init__(self, path: str, config: KernelConfig, *, fsync: bool = False, key: bytes | None = None) -> None:
        self._key = key if key is not None else audit_key_from_env()
        prev, segments, torn = _tail(path)
        self._fh: IO[str] | None = open(path, "a", encoding="utf-8")  # noqa: SIM115 - closed by close()
        self._fsync = fsync
        self._seq = 0
        self._frames = 0
        header: dict[str, Any] = {
            "type": "header", "format": FORMAT, "software": _software(), "config": config.to_json(),
            "config_digest": config.digest(), "mac": "hmac-sha256" if self._key is not None else "sha256",
            "segment": segments + 1, "prev": prev or "",
        }
        if torn:
            header["after_torn_line"] = True
            self._fh.write("\n")
        self._prev = _chain(prev or "", header, self._key)
        self._write({**header, "hash": self._prev})

    def _write(self, obj: dict[str, Any]) -> None:
        if self._fh is None:
            return
        self._fh.write(canonical(obj) + "\n")
        self._fh.flush()
        if self._fsync:
            os.fsync(self._fh.fileno())

    def append(self, record: dict[str, Any]) -> None:
        """Write one frame record to the log, chained to the previous entry by its hash (docs/kernel.md, audit log
        v2): the decided part is hashed, the measured part (timings) is stored beside it, unhashed."""
        self._seq += 1
        self._frames += 1
        decided = {k: v for k, v in record.items() if k not in _MEASURED}
        measured = {k: record[k] for k in _MEASURED if k in record}
        h = _chain(self._prev, {"seq": self._seq, "record": decided}, self._key)
        self._write({"type": "frame", "seq": self._seq, "prev": self._prev, "record": decided,
                     "measured": measured, "hash": h})
        self._prev = h

    def mark_reset(self) -> None:
        """Write a reset entry (the kernel was reset; replay starts a fresh kernel there), chained like a frame."""
        self._seq += 1
        h = _chain(self._prev, {"seq": self._seq, "reset": True}, self._key)
        self._write({"type": "reset", "seq": self._seq, "prev": self._prev, "hash": h})
        self._prev = h

    def close(self) -> None:
        """Write the seal (frame count and last hash) and close; idempotent."""
        if self._fh is not None:
            try:
                seal = {"type": "seal", "frames": self._frames, "last": self._prev, "prev": self._prev}
                self._write({**seal, "hash": _chain(self._prev, seal, self._key)})
            finally:
                fh, self._fh = self._fh, None
                fh.close()

    def abandon(self) -> None:
        """Close without a seal (after a write failure: the log then replays as unsealed)."""
        if self._fh is not None:
            fh, self._fh = self._fh, None
            fh.close()
