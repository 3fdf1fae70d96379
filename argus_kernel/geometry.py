"""Oriented-box intersection by the separating axis theorem (paper §Hazard Monitor; SPEC §1, §3).

The paper's hazard monitor decides ``IS(Box_i, Box_j)`` "using the separating axis theorem": two convex
polygons are disjoint iff some axis separates their projections, and for two rectangles the four face
normals are the only candidate axes. SPEC §3 makes the boxes *closed* sets, so touching boxes intersect:
the boxes meet iff on every one of the four axes the projection intervals overlap or touch,

    |d · n| <= r_a(n) + r_b(n)        for n in {u_a, v_a, u_b, v_b},

with d the vector between the centres, u = (cos θ, sin θ) the heading axis, v = (−sin θ, cos θ) the lateral
axis and r(n) the projected half extent of a box on n. There is no tolerance beyond floating point: a gap of
1e-9 m is a gap.

A box is ``(x, y, heading, length, width)``: centre, heading in rad counter-clockwise from +x, length along
the heading, width across it. Sizes are ≥ 0 (a zero size is a degenerate but still closed box: a segment
or a point, for which the same four axes remain sufficient).

Radii. With Δ = θ_b − θ_a, u_a·u_b = v_a·v_b = cos Δ = c_a c_b + s_a s_b and |u_a·v_b| = |v_a·u_b| = |sin Δ|
= |s_a c_b − c_a s_b|, so every radius needs only |cos Δ| and |sin Δ|:

    r(u_a) = hl_a + hl_b |cos Δ| + hw_b |sin Δ|      r(v_a) = hw_a + hl_b |sin Δ| + hw_b |cos Δ|
    r(u_b) = hl_b + hl_a |cos Δ| + hw_a |sin Δ|      r(v_b) = hw_b + hl_a |sin Δ| + hw_a |cos Δ|

(hl, hw the half length and half width). The scalar `obb_intersect` and the vectorised `obb_overlap`
evaluate exactly the same IEEE-754 expressions in the same order, so they agree bit for bit whenever they
are given the same cos/sin values.

Inputs are not validated by the vectorised functions (the kernel validates frames first, SPEC §6): a NaN
anywhere makes every comparison false, i.e. *no* intersection is reported for that pair. `obb_intersect`
rejects non-finite values and negative sizes with ``ValueError``.

Standard library and numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Final

import numpy as np
import numpy.typing as npt

__all__ = ["circumradius", "may_meet", "obb_corners", "obb_intersect", "obb_intersect_batch", "obb_overlap",
           "segments_meet_boxes"]

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]

_mul: Final = np.multiply
_add: Final = np.add
_sub: Final = np.subtract
_abs: Final = np.absolute
_le: Final = np.less_equal
_copyto: Final = np.copyto
_all_planes: Final = np.logical_and.reduce

# Plane indices of the work buffer of `obb_overlap`.
_AC, _AS, _PU1, _PV1, _PU2, _PV2, _RU1, _RV1, _RU2, _RV2, _TMP = range(11)
_FIRST_COPY: Final = 11  # planes 11..18: full-shape copies of broadcast trig / half-size inputs
_N_PLANES: Final = 19
_SCALAR_PAIRS: Final = 8  # up to this many pairs `obb_overlap` runs `_sat` per pair (numpy's per-call cost)


def _sat(x1: float, y1: float, c1: float, s1: float, hl1: float, hw1: float,
         x2: float, y2: float, c2: float, s2: float, hl2: float, hw2: float) -> bool:
    """Scalar SAT on precomputed trig and half extents (the same expressions as `obb_overlap`)."""
    dx = x2 - x1
    dy = y2 - y1
    ac = abs(c1 * c2 + s1 * s2)
    as_ = abs(s1 * c2 - c1 * s2)
    return (abs(dx * c1 + dy * s1) <= (hl2 * ac + hw2 * as_) + hl1
            and abs(dy * c1 - dx * s1) <= (hl2 * as_ + hw2 * ac) + hw1
            and abs(dx * c2 + dy * s2) <= (hl1 * ac + hw1 * as_) + hl2
            and abs(dy * c2 - dx * s2) <= (hl1 * as_ + hw1 * ac) + hw2)


def _box(box: Iterable[float], name: str) -> tuple[float, float, float, float, float]:
    try:
        x, y, h, length, width = (float(v) for v in box)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: a box is five numbers (x, y, heading, length, width), got {box!r}") from exc
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(h) and math.isfinite(length)
            and math.isfinite(width)):
        raise ValueError(f"{name}: box values must be finite, got {(x, y, h, length, width)}")
    if length < 0.0 or width < 0.0:
        raise ValueError(f"{name}: box length and width must be >= 0, got {length}, {width}")
    return x, y, h, length, width


def obb_intersect(a: Iterable[float], b: Iterable[float]) -> bool:
    """Whether two oriented boxes ``(x, y, heading, length, width)`` intersect (SPEC §1, §3).

    Separating axis theorem on the four face normals (paper §Hazard Monitor) with closed-set semantics:
    touching boxes intersect (``|d·n| <= r_a + r_b`` on every axis), no tolerance beyond floating point.
    Raises ``ValueError`` for a malformed box, a non-finite value or a negative size.
    """
    x1, y1, h1, l1, w1 = _box(a, "a")
    x2, y2, h2, l2, w2 = _box(b, "b")
    return _sat(x1, y1, math.cos(h1), math.sin(h1), 0.5 * l1, 0.5 * w1,
                x2, y2, math.cos(h2), math.sin(h2), 0.5 * l2, 0.5 * w2)


def _full(arr: npt.ArrayLike, shape: tuple[int, ...], buf: FloatArray, plane: int) -> npt.ArrayLike:
    """`arr` itself if it already has the broadcast shape, else a full-shape copy in `buf[plane]`.

    A binary ufunc on two equal-shape contiguous arrays takes numpy's fast path; one on an (F,) operand
    broadcast against (A, F) costs about twice as much, so inputs used three or four times are expanded once.
    """
    if isinstance(arr, np.ndarray) and arr.shape == shape:
        return arr
    out: FloatArray = buf[plane]
    _copyto(out, arr)
    return out


def _floats(a: npt.ArrayLike, shape: tuple[int, ...], size: int) -> list[float]:
    """``a`` broadcast to ``shape``, raveled, as Python floats (the few-pairs path of `obb_overlap`)."""
    if isinstance(a, float):
        return [a] * size
    arr = np.asarray(a, dtype=np.float64)
    if arr.shape != shape:
        arr = np.broadcast_to(arr, shape)
    out: list[float] = arr.ravel().tolist()
    return out


def obb_overlap(x1: npt.ArrayLike, y1: npt.ArrayLike, c1: npt.ArrayLike, s1: npt.ArrayLike,
                hl1: npt.ArrayLike, hw1: npt.ArrayLike,
                x2: npt.ArrayLike, y2: npt.ArrayLike, c2: npt.ArrayLike, s2: npt.ArrayLike,
                hl2: npt.ArrayLike, hw2: npt.ArrayLike) -> BoolArray:
    """Vectorised SAT test of box 1 against box 2 on precomputed trig and half extents (SPEC §3).

    ``c = cos(heading)``, ``s = sin(heading)``, ``hl = length / 2``, ``hw = width / 2``. All twelve
    arguments broadcast together (e.g. ego boxes of shape (F,) against actor boxes of shape (A, F) give an
    (A, F) result); the result is a bool array of the broadcast shape (0-d for scalar inputs), True where the
    closed boxes intersect (separating axis theorem, paper §Hazard Monitor; touching counts). The arithmetic
    is that of `obb_intersect`, expression for expression.

    Cost: about 45 in-place numpy calls on the planes of one work buffer (no other float temporaries); inputs of
    a smaller shape that are used three or four times (typically the ego's trig and half extents) are first
    expanded into the buffer, so that the arithmetic runs on equal-shape contiguous planes.
    """
    shape = np.broadcast(x1, y1, c1, s1, hl1, hw1, x2, y2, c2, s2, hl2, hw2).shape
    if not shape:
        return np.array(_sat(float(x1), float(y1), float(c1), float(s1), float(hl1), float(hw1),  # type: ignore[arg-type]
                             float(x2), float(y2), float(c2), float(s2), float(hl2), float(hw2)))  # type: ignore[arg-type]
    size = math.prod(shape)
    if size <= _SCALAR_PAIRS:  # a few pairs: `_sat` on floats, pair by pair (the same expressions)
        cols = [_floats(a, shape, size) for a in (x1, y1, c1, s1, hl1, hw1, x2, y2, c2, s2, hl2, hw2)]
        return np.array([_sat(*pair) for pair in zip(*cols, strict=True)], dtype=bool).reshape(shape)
    buf: FloatArray = np.empty((_N_PLANES, *shape))
    c1 = _full(c1, shape, buf, _FIRST_COPY)
    s1 = _full(s1, shape, buf, _FIRST_COPY + 1)
    c2 = _full(c2, shape, buf, _FIRST_COPY + 2)
    s2 = _full(s2, shape, buf, _FIRST_COPY + 3)
    hl1 = _full(hl1, shape, buf, _FIRST_COPY + 4)
    hw1 = _full(hw1, shape, buf, _FIRST_COPY + 5)
    hl2 = _full(hl2, shape, buf, _FIRST_COPY + 6)
    hw2 = _full(hw2, shape, buf, _FIRST_COPY + 7)
    ac, as_, pu1, pv1, pu2, pv2 = buf[_AC], buf[_AS], buf[_PU1], buf[_PV1], buf[_PU2], buf[_PV2]
    ru1, rv1, ru2, rv2, t = buf[_RU1], buf[_RV1], buf[_RU2], buf[_RV2], buf[_TMP]
    dx = _sub(x2, x1, ru1)  # the radius planes are free until the projections are done
    dy = _sub(y2, y1, rv1)
    # cos Δ, sin Δ and the projections of d on u1, v1, u2, v2
    _mul(c1, c2, ac)
    _add(ac, _mul(s1, s2, t), ac)
    _mul(s1, c2, as_)
    _sub(as_, _mul(c1, s2, t), as_)
    _mul(dx, c1, pu1)
    _add(pu1, _mul(dy, s1, t), pu1)
    _mul(dy, c1, pv1)
    _sub(pv1, _mul(dx, s1, t), pv1)
    _mul(dx, c2, pu2)
    _add(pu2, _mul(dy, s2, t), pu2)
    _mul(dy, c2, pv2)
    _sub(pv2, _mul(dx, s2, t), pv2)
    proj = buf[_AC:_PV2 + 1]
    _abs(proj, proj)  # |cos Δ|, |sin Δ|, |d·u1|, |d·v1|, |d·u2|, |d·v2| in one call
    # summed radii on u1, v1, u2, v2
    _mul(hl2, ac, ru1)
    _add(ru1, _mul(hw2, as_, t), ru1)
    _add(ru1, hl1, ru1)
    _mul(hl2, as_, rv1)
    _add(rv1, _mul(hw2, ac, t), rv1)
    _add(rv1, hw1, rv1)
    _mul(hl1, ac, ru2)
    _add(ru2, _mul(hw1, as_, t), ru2)
    _add(ru2, hl2, ru2)
    _mul(hl1, as_, rv2)
    _add(rv2, _mul(hw1, ac, t), rv2)
    _add(rv2, hw2, rv2)
    overlaps: BoolArray = _all_planes(_le(buf[_PU1:_PV2 + 1], buf[_RU1:_RV2 + 1]), axis=0)
    return overlaps


def circumradius(hl: npt.ArrayLike, hw: npt.ArrayLike) -> FloatArray:
    """√(hl² + hw²): every point of a box with half extents (hl, hw) is within this of its centre."""
    h, w = np.asarray(hl, dtype=np.float64), np.asarray(hw, dtype=np.float64)
    out: FloatArray = np.sqrt(h * h + w * w)
    return out


def may_meet(x1: npt.ArrayLike, y1: npt.ArrayLike, x2: npt.ArrayLike, y2: npt.ArrayLike,
             reach: npt.ArrayLike) -> BoolArray:
    """The broad phase of `obb_overlap`: False where two boxes with centres (x1, y1), (x2, y2) certainly do
    not meet — the centres are more than ``reach`` apart, ``reach`` at least the sum of the two circumradii
    (`circumradius`) — and True where they may. A slack (relative 1e-9 on the squared distance, plus 1e-9 m²)
    lies far above the SAT's float rounding, so every pair `obb_overlap` reports as meeting is True here
    (``tests/test_geometry.py`` checks it). NaN gives False, as the SAT does. All arguments broadcast."""
    dx = np.subtract(x2, x1)
    dy = np.subtract(y2, y1)
    r = np.asarray(reach, dtype=np.float64)
    out: BoolArray = dx * dx + dy * dy <= r * r * (1.0 + 1e-9) + 1e-9
    return out


def obb_intersect_batch(a: npt.ArrayLike, b: npt.ArrayLike) -> BoolArray:
    """`obb_intersect` over arrays of boxes of shape (..., 5); the leading shapes broadcast together.

    Returns a bool array of the broadcast leading shape (SAT, closed boxes; paper §Hazard Monitor, SPEC §3).
    """
    A = np.asarray(a, dtype=np.float64)
    B = np.asarray(b, dtype=np.float64)
    if A.ndim < 1 or A.shape[-1] != 5 or B.ndim < 1 or B.shape[-1] != 5:
        raise ValueError(f"boxes must have shape (..., 5) = (x, y, heading, length, width), got {A.shape}, {B.shape}")
    return obb_overlap(A[..., 0], A[..., 1], np.cos(A[..., 2]), np.sin(A[..., 2]), 0.5 * A[..., 3], 0.5 * A[..., 4],
                       B[..., 0], B[..., 1], np.cos(B[..., 2]), np.sin(B[..., 2]), 0.5 * B[..., 3], 0.5 * B[..., 4])


def obb_corners(x: npt.ArrayLike, y: npt.ArrayLike, heading: npt.ArrayLike, length: npt.ArrayLike,
                width: npt.ArrayLike) -> FloatArray:
    """The corners of oriented boxes, shape (..., 4, 2) over the broadcast shape of the inputs.

    Counter-clockwise: front-left, rear-left, rear-right, front-right, i.e. centre + (±hl) u + (±hw) v with
    u = (cos θ, sin θ), v = (−sin θ, cos θ), each coordinate computed as ``x + (±hl)·c − (±hw)·s`` and
    ``y + (±hl)·s + (±hw)·c``.
    """
    X, Y, H, L, W = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (x, y, heading, length, width)))
    c, s = np.cos(H), np.sin(H)
    hl, hw = 0.5 * L, 0.5 * W
    out: FloatArray = np.empty((*X.shape, 4, 2))
    for k, (sl, sw) in enumerate(((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0))):
        a, b = sl * hl, sw * hw
        out[..., k, 0] = X + a * c - b * s
        out[..., k, 1] = Y + a * s + b * c
    return out


def segments_meet_boxes(segments: npt.ArrayLike, x: npt.ArrayLike, y: npt.ArrayLike, heading: npt.ArrayLike,
                        half_length: npt.ArrayLike, half_width: npt.ArrayLike) -> BoolArray:
    """For each box k (centre, heading, half extents; arrays of shape (K,)), whether any segment
    (S, 4) = (x0, y0, x1, y1) meets it (closed sets). Liang–Barsky clipping of every segment in every box's
    frame, vectorised over (K, S); used for road boundaries, which are polylines."""
    seg = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
    bx, by, bh = (np.asarray(v, dtype=np.float64).reshape(-1, 1) for v in (x, y, heading))
    hl = np.asarray(half_length, dtype=np.float64).reshape(-1, 1)
    hw = np.asarray(half_width, dtype=np.float64).reshape(-1, 1)
    if seg.shape[0] == 0 or bx.shape[0] == 0:
        return np.zeros(bx.shape[0], dtype=np.bool_)
    c, s = np.cos(bh), np.sin(bh)
    ax0, ay0 = seg[None, :, 0] - bx, seg[None, :, 1] - by
    ax1, ay1 = seg[None, :, 2] - bx, seg[None, :, 3] - by
    px, py = ax0 * c + ay0 * s, -ax0 * s + ay0 * c
    qx, qy = ax1 * c + ay1 * s, -ax1 * s + ay1 * c
    dx, dy = qx - px, qy - py
    t0 = np.zeros_like(px)
    t1 = np.ones_like(px)
    ok = np.ones(px.shape, dtype=np.bool_)
    for p, q in ((-dx, px + hl), (dx, hl - px), (-dy, py + hw), (dy, hw - py)):
        parallel = np.abs(p) < 1e-12
        ok &= ~(parallel & (q < 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(parallel, 0.0, q / np.where(parallel, 1.0, p))
        t0 = np.where(~parallel & (p < 0.0), np.maximum(t0, r), t0)
        t1 = np.where(~parallel & (p > 0.0), np.minimum(t1, r), t1)
    out: BoolArray = np.any(ok & (t0 <= t1), axis=1)
    return out
