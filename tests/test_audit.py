"""Audit log v2 (issue 13; docs/specification.md §6 revision 2, docs/kernel.md): replay tells apart sealed,
unsealed (truncated), torn tail, tampered (with the line), wrong key, key required and wrong version;
segments on reopen; timings outside the determinism hash."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from argus_kernel import ArgusKernel
from argus_kernel.audit import _chain
from argus_kernel.replay import replay
from argus_kernel.scene import Actor, ActorKind, EgoState, Frame, NavPoint, Scene, Trajectory

BOUNDS = (np.array([[-100.0, -5.25], [400.0, -5.25]]), np.array([[-100.0, 8.75], [400.0, 8.75]]))


def frame(t: int) -> Frame:
    x = 0.4 * t
    return Frame(t, EgoState(x, 0.0, 0.0, 8.0), Trajectory([(x + 2.0 * (k + 1), 0.0) for k in range(20)], 8.0),
                 Scene((Actor(1, ActorKind.STATIC, 60.0, 0.0, 0.0, 0.0, 4.5, 2.0),), (), BOUNDS, 13.9),
                 NavPoint(x + 35.0, 0.0, 0.0))


def drive(path: Path, n: int, *, key: bytes | None = None, start: int = 0, close: bool = True) -> ArgusKernel:
    k = ArgusKernel(audit_path=str(path), audit_key=key)
    for t in range(start, start + n):
        k.step(frame(t))
    if close:
        k.close()
    return k


def lines(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").split("\n")


def test_a_cleanly_closed_log_replays_sealed(tmp_path: Path) -> None:
    p = tmp_path / "a.jsonl"
    drive(p, 30)
    r = replay(str(p))
    assert r.ok and r.outcome == "sealed" and r.frames == 30, r
    header = json.loads(lines(p)[0])
    assert header["format"] == "argus-kernel-audit/2" and header["software"].startswith("argus_kernel ")
    assert header["config_digest"] and json.loads(lines(p)[-2])["type"] == "seal"


def test_identical_runs_give_identical_chains_timings_are_outside_the_hash(tmp_path: Path) -> None:
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    drive(a, 20)
    drive(b, 20)
    ha = [json.loads(x)["hash"] for x in lines(a) if x]
    hb = [json.loads(x)["hash"] for x in lines(b) if x]
    assert ha == hb
    assert any("timings" in json.loads(x).get("measured", {}) for x in lines(a) if x)


def test_dropping_trailing_records_is_unsealed_not_ok(tmp_path: Path) -> None:
    p = tmp_path / "a.jsonl"
    drive(p, 30)
    text = lines(p)
    p.write_text("\n".join(text[:-6]) + "\n", encoding="utf-8")  # the seal and four frames gone
    r = replay(str(p))
    assert not r.ok and r.outcome == "unsealed" and r.frames == 26, r


def test_a_crash_torn_last_line_is_told_apart_from_tampering(tmp_path: Path) -> None:
    p = tmp_path / "a.jsonl"
    drive(p, 10, close=False)
    text = p.read_text(encoding="utf-8")
    p.write_text(text[: len(text) - 40], encoding="utf-8")  # a line cut in the middle of its write
    r = replay(str(p))
    assert not r.ok and r.outcome == "torn" and r.frames == 9, r


def test_an_edited_record_is_tampered_at_its_line(tmp_path: Path) -> None:
    p = tmp_path / "a.jsonl"
    drive(p, 20)
    text = lines(p)
    text[7] = text[7].replace('"controller":"ADS"', '"controller":"MITIGATOR"', 1)
    p.write_text("\n".join(text), encoding="utf-8")
    r = replay(str(p))
    assert not r.ok and r.outcome == "tampered" and r.line == 8, r


def test_a_keyed_log_needs_the_key_and_refuses_a_wrong_one(tmp_path: Path) -> None:
    p = tmp_path / "k.jsonl"
    drive(p, 10, key=b"secret-key")
    assert replay(str(p), key=b"secret-key").outcome == "sealed"
    assert replay(str(p), key=b"other-key").outcome == "wrong key"
    assert replay(str(p)).outcome == "key required"


def test_a_forged_chain_without_the_key_is_rejected(tmp_path: Path) -> None:
    """Re-hashing an edited keyed log with plain SHA-256 (what a forger without the key can do) fails."""
    p = tmp_path / "k.jsonl"
    drive(p, 5, key=b"k")
    text = [json.loads(x) for x in lines(p) if x]
    text[2]["record"]["controller"] = "MITIGATOR"
    prev = text[1]["hash"]
    h = _chain(prev, {"seq": text[2]["seq"], "record": text[2]["record"]}, None)
    text[2]["hash"] = h
    p.write_text("\n".join(json.dumps(o) for o in text) + "\n", encoding="utf-8")
    assert replay(str(p), key=b"k").outcome == "tampered"


def test_wrong_version_is_its_own_outcome(tmp_path: Path) -> None:
    p = tmp_path / "a.jsonl"
    drive(p, 3)
    text = lines(p)
    text[0] = text[0].replace("argus-kernel-audit/2", "argus-kernel-audit/1")
    p.write_text("\n".join(text), encoding="utf-8")
    assert replay(str(p)).outcome == "wrong version"


def test_reopening_a_log_starts_a_linked_segment_and_replay_verifies_all(tmp_path: Path) -> None:
    p = tmp_path / "a.jsonl"
    drive(p, 10)
    drive(p, 10, start=0)  # a new kernel (a new run) on the same file
    r = replay(str(p))
    assert r.ok and r.outcome == "sealed" and r.frames == 20, r
    headers = [json.loads(x) for x in lines(p) if x and json.loads(x)["type"] == "header"]
    assert [h["segment"] for h in headers] == [1, 2] and headers[1]["prev"]
    # dropping the first segment breaks the link
    text = lines(p)
    second = next(i for i, x in enumerate(text) if x and i > 0 and json.loads(x)["type"] == "header")
    p.write_text("\n".join(text[second:]), encoding="utf-8")
    assert replay(str(p)).outcome == "tampered"


def test_a_segment_after_a_torn_line_starts_fresh(tmp_path: Path) -> None:
    p = tmp_path / "a.jsonl"
    drive(p, 5, close=False)
    text = p.read_text(encoding="utf-8")
    p.write_text(text[: len(text) - 30], encoding="utf-8")
    drive(p, 5)
    header = [json.loads(x) for x in lines(p) if x.startswith('{"after_torn_line"')]
    assert header and header[0]["segment"] == 2
    r = replay(str(p))
    assert r.outcome == "sealed" and "torn line" in r.message and r.frames == 9, r


@pytest.mark.parametrize("field", ["idm_a", "M"])
def test_a_config_not_matching_its_digest_is_tampered(tmp_path: Path, field: str) -> None:
    p = tmp_path / "a.jsonl"
    drive(p, 3)
    text = lines(p)
    head = json.loads(text[0])
    head.pop("hash")
    head["config"][field] = head["config"][field] + 1
    head["hash"] = _chain("", head, None)  # a forger re-hashes the header, but not the digest
    text[0] = json.dumps(head)
    p.write_text("\n".join(text), encoding="utf-8")
    r = replay(str(p))
    assert r.outcome == "tampered" and "digest" in r.message, r


def test_frames_beyond_the_declared_counts_and_unserialisable_ones_replay_from_stand_ins(tmp_path: Path) -> None:
    """Bounded work (issue 13): a frame beyond a declared count is rejected on its counts, logged as a
    bounded stand-in, and still replays bit-identically; so do frames too hostile to serialise, a frame
    that is not a Frame and a late oversize frame (rejected by sequencing)."""
    from argus_kernel.testing import HostileObject

    p = tmp_path / "s.jsonl"
    k = ArgusKernel(audit_path=str(p))
    many = np.column_stack([np.linspace(1.0, 1e4, 200_000), np.zeros(200_000)])
    good = frame(1)
    oversize = Frame(2, good.ego, Trajectory(many, 8.0), good.scene, good.nav_point)
    hostile = Frame(3, HostileObject(), good.ads, good.scene, good.nav_point)  # type: ignore[arg-type]
    late = Frame(1, good.ego, Trajectory(many, 8.0), good.scene, good.nav_point)
    decisions = [k.step(f) for f in (frame(0), good, oversize, hostile, None, late, frame(7))]  # type: ignore[arg-type]
    k.close()
    over = decisions[2].record
    assert over["input_errors"] == ["frame.ads.waypoints: at most 1000 waypoints, got 200000"]
    assert over["controller"] == "MITIGATOR" and decisions[5].record["rejected"] is True
    size = p.stat().st_size
    assert size < 200_000, f"the oversize frames were logged in full ({size} bytes)"
    r = replay(str(p))
    assert r.ok and r.outcome == "sealed" and r.frames == 7, r
    # the stand-in's reasons are in the hash chain: editing them is tampering
    rows = lines(p)
    n = next(i for i, x in enumerate(rows) if x and "at most 1000 waypoints" in x)
    rows[n] = rows[n].replace("got 200000", "got 200001")
    p.write_text("\n".join(rows), encoding="utf-8")
    r = replay(str(p))
    assert not r.ok, r
