"""Road geometry of the simulator: arc-length polylines and a multi-lane road in (s, d) coordinates.

A road is a reference polyline (its right edge, built from straight and circular-arc segments) with
``lanes`` same-direction lanes (lane 0 the rightmost) and ``opposite_lanes`` lanes of the other direction on
their left, each ``lane_width`` wide. Road coordinates: ``s`` the arc length along the reference, ``d`` the
offset to its left (lane i's centre is at d = (i + ½)·width). Boundaries are the two road edges, with gaps
(junctions) where the scenario opens them. Not on the kernel's runtime path.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

__all__ = ["Polyline", "Road"]

FloatArray = npt.NDArray[np.float64]


class Polyline:
    """A polyline with arc-length parameter: projection, interpolation and lateral offsets."""

    def __init__(self, points: npt.ArrayLike) -> None:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        keep = np.ones(len(p), dtype=bool)
        keep[1:] = np.hypot(*(np.diff(p, axis=0).T)) > 1e-9
        p = p[keep]
        if len(p) < 2:
            raise ValueError("a polyline needs two distinct points")
        self.points: FloatArray = p
        seg = np.diff(p, axis=0)
        self._seg = seg
        self._len = np.hypot(seg[:, 0], seg[:, 1])
        self.s: FloatArray = np.concatenate([[0.0], np.cumsum(self._len)])
        self._head = np.arctan2(seg[:, 1], seg[:, 0])
        self.length = float(self.s[-1])

    def project_many(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """`project` for many points at once (the same operations per point, so the same values)."""
        a = self.points[:-1]
        q = np.stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float)], axis=1)
        rel = q[:, None, :] - a[None, :, :]
        u = np.einsum("kij,ij->ki", rel, self._seg) / (self._len * self._len)
        uc = np.clip(u, 0.0, 1.0)
        nearest = a[None, :, :] + uc[:, :, None] * self._seg[None, :, :]
        dist2 = np.sum((q[:, None, :] - nearest) ** 2, axis=2)
        j = np.argmin(dist2, axis=1)
        rows = np.arange(len(j))
        uj = u[rows, j]
        outside = ((j > 0) & (uj < 0.0)) | ((j < u.shape[1] - 1) & (uj > 1.0))
        uj = np.where(outside, uc[rows, j], uj)
        s = self.s[j] + uj * self._len[j]
        sx, sy = self._seg[j, 0] / self._len[j], self._seg[j, 1] / self._len[j]
        d = -sy * rel[rows, j, 0] + sx * rel[rows, j, 1]
        return s, d, self._head[j]

    def project(self, x: float, y: float) -> tuple[float, float, float]:
        """(s, d, heading): arc length of the nearest point, signed offset (left +) and the tangent there.
        Beyond the ends the first/last segment is extended."""
        a = self.points[:-1]
        rel = np.array([x, y]) - a
        u = np.einsum("ij,ij->i", rel, self._seg) / (self._len * self._len)
        uc = np.clip(u, 0.0, 1.0)
        nearest = a + uc[:, None] * self._seg
        dist2 = np.sum((np.array([x, y]) - nearest) ** 2, axis=1)
        j = int(np.argmin(dist2))
        uj = float(u[j])
        if (j > 0 and uj < 0.0) or (j < len(u) - 1 and uj > 1.0):
            uj = float(uc[j])
        s = float(self.s[j]) + uj * float(self._len[j])
        sx, sy = self._seg[j] / self._len[j]
        d = float(-sy * rel[j, 0] + sx * rel[j, 1])
        return s, d, float(self._head[j])

    def at(self, s: float | npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(x, y, heading) at arc length(s) ``s`` (clamped to the ends' extension lines)."""
        sa = np.atleast_1d(np.asarray(s, dtype=float))
        j = np.clip(np.searchsorted(self.s, sa, side="right") - 1, 0, len(self._len) - 1)
        u = (sa - self.s[j]) / self._len[j]
        xy = self.points[j] + u[:, None] * self._seg[j]
        return xy[:, 0], xy[:, 1], self._head[j]

    def offset(self, d: float) -> FloatArray:
        """The points shifted by ``d`` to the left along the vertex normals (mitred)."""
        n = len(self.points)
        normals = np.zeros((n, 2))
        seg_n = np.stack([-self._seg[:, 1], self._seg[:, 0]], axis=1) / self._len[:, None]
        normals[:-1] += seg_n
        normals[1:] += seg_n
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        cos_half = np.ones(n)
        cos_half[1:-1] = np.einsum("ij,ij->i", normals[1:-1], seg_n[1:])
        return self.points + normals * (d / np.maximum(cos_half, 0.2))[:, None]


@dataclass
class Road:
    """A multi-lane road (module docstring). ``segments``: ("straight", length) or ("arc", radius, degrees)
    with positive degrees turning left; ``start``: (x, y, heading in degrees) of the reference start."""

    lanes: int = 2
    opposite_lanes: int = 0
    lane_width: float = 3.5
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    segments: Sequence[tuple[object, ...]] = (("straight", 200.0),)
    gaps: Sequence[tuple[float, float]] = ()
    spacing: float = 1.0
    reference: Polyline = field(init=False)

    def __post_init__(self) -> None:
        x, y, h = self.start[0], self.start[1], math.radians(self.start[2])
        pts = [(x, y)]
        for seg in self.segments:
            kind = seg[0]
            if kind == "straight":
                length = float(seg[1])  # type: ignore[arg-type]
                n = max(1, math.ceil(length / self.spacing))
                for k in range(1, n + 1):
                    pts.append((x + math.cos(h) * length * k / n, y + math.sin(h) * length * k / n))
                x, y = pts[-1]
            elif kind == "arc":
                radius, deg = float(seg[1]), float(seg[2])  # type: ignore[arg-type]
                turn = math.radians(deg)
                length = abs(turn) * radius
                n = max(2, math.ceil(length / self.spacing))
                sign = 1.0 if turn >= 0 else -1.0
                cx, cy = x - sign * radius * math.sin(h), y + sign * radius * math.cos(h)
                for k in range(1, n + 1):
                    hk = h + turn * k / n
                    pts.append((cx + sign * radius * math.sin(hk), cy - sign * radius * math.cos(hk)))
                x, y = pts[-1]
                h += turn
            else:
                raise ValueError(f"unknown road segment {kind!r} (use 'straight' or 'arc')")
        self.reference = Polyline(pts)

    @property
    def length(self) -> float:
        """Arc length of the reference polyline (m)."""
        return self.reference.length

    @property
    def width(self) -> float:
        """Width of the road, every lane of both directions (m)."""
        return (self.lanes + self.opposite_lanes) * self.lane_width

    def lane_offset(self, lane: int) -> float:
        """d of the centre of lane ``lane`` (0 … lanes−1 same direction, lanes … opposite, counted outwards
        from the centre line... i.e. simply left of the same-direction lanes)."""
        return (lane + 0.5) * self.lane_width

    def lane_direction(self, lane: int) -> int:
        """+1 if lane ``lane`` (0 … lanes + opposite_lanes − 1) runs along the reference (``lane`` < ``lanes``),
        else −1."""
        return 1 if lane < self.lanes else -1

    def to_xy(self, s: float | npt.ArrayLike, d: float | npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """World (x, y, tangent heading) of road coordinates (s, d)."""
        x, y, h = self.reference.at(s)
        da = np.asarray(d, dtype=float)
        return x - np.sin(h) * da, y + np.cos(h) * da, h

    def to_sd(self, x: float, y: float) -> tuple[float, float, float]:
        """Road coordinates (s, d in m, tangent heading in rad) of the world point (x, y) in m (`Polyline.project`)."""
        return self.reference.project(x, y)

    def to_sd_many(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """`to_sd` for arrays of points (`Polyline.project_many`: the same values)."""
        return self.reference.project_many(x, y)

    def lane_polyline(self, lane: int) -> FloatArray:
        """Centre line of lane ``lane`` (0 … lanes + opposite_lanes − 1), its points ordered in the lane's direction
        of travel (an opposite lane's reversed)."""
        pts = self.reference.offset(self.lane_offset(lane))
        return pts if self.lane_direction(lane) > 0 else pts[::-1].copy()

    def boundaries(self) -> list[FloatArray]:
        """The two road edges as polylines, split at the gaps."""
        out: list[FloatArray] = []
        s = self.reference.s
        keep = np.ones(len(s), dtype=bool)
        for a, b in self.gaps:
            keep &= ~((s > a) & (s < b))
        for d in (0.0, self.width):
            pts = self.reference.offset(d)
            run: list[int] = []
            for i in range(len(s)):
                if keep[i]:
                    run.append(i)
                elif run:
                    if len(run) >= 2:
                        out.append(pts[run])
                    run = []
            if len(run) >= 2:
                out.append(pts[run])
        return out

    def lane_lines(self) -> list[FloatArray]:
        """Lane centre lines (for plots)."""
        return [self.reference.offset(self.lane_offset(i)) for i in range(self.lanes + self.opposite_lanes)]


@dataclass
class RoutePlan:
    """The ego's route: ``lanes`` = [(lane, s_from), ...], the ego should be in ``lane`` from arc length
    ``s_from`` on (a change is driven over ``transition`` metres before it), from ``start_s`` to ``end_s``."""

    road: Road
    lanes: Sequence[tuple[int, float]]
    start_s: float
    end_s: float
    transition: float = 25.0

    def d_at(self, s: float) -> float:
        """The route's offset d (m) at arc length ``s`` (m, any): the first lane's centre, blended into each later
        lane's centre by a smoothstep over the ``transition`` metres before its ``s_from``."""
        d = self.road.lane_offset(self.lanes[0][0])
        for lane, s_from in self.lanes[1:]:
            target = self.road.lane_offset(lane)
            u = min(max((s - (s_from - self.transition)) / self.transition, 0.0), 1.0)
            d = d + (target - d) * u * u * (3.0 - 2.0 * u)
        return d

    def polyline(self) -> Polyline:
        """The route as a `Polyline` through (s, `d_at`(s)) every metre from ``start_s`` up to ``end_s`` (the last
        sample within 0.5 m of it)."""
        ss = np.arange(self.start_s, self.end_s + 0.5, 1.0)
        x, y, _ = self.road.to_xy(ss, np.array([self.d_at(float(q)) for q in ss]))
        return Polyline(np.stack([x, y], axis=1))
