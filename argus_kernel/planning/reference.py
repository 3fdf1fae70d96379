"""The reference path of the rerouting (paper Algorithm 1 lines 1–2, Dense Waypoint Generation; SPEC §4):
the cubic Bézier from the ego to the nav point (`bezier_reference`) and its dense waypoints, evenly spaced
by arc length (`sample_dense`). See `argus_kernel.rerouting` for the whole algorithm."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from argus_kernel.planning.arrays import FloatArray

__all__ = ["Bezier", "bezier_reference", "sample_dense"]

_INTERSECTION_LIMIT: Final = 1.0  # X farther than this many chord lengths from P0 or P3: "absurdly far"
_INTERSECTION_MIN: Final = 0.05  # X nearer than this many chord lengths to P0 or P3: a degenerate tangent
_INTERSECTION_FRACTION: Final = 2.0 / 3.0  # P1, P2 at 2/3 of the way to X (degree-elevated quadratic)


@dataclass(frozen=True, slots=True, eq=False)
class Bezier:
    """A cubic Bézier curve B(ζ) = (1−ζ)³P0 + 3(1−ζ)²ζP1 + 3(1−ζ)ζ²P2 + ζ³P3, ζ ∈ [0, 1] (paper §Dense
    Waypoint Generation). ``control`` is the (4, 2) array P0…P3; ``rule`` says how P1/P2 were placed:
    "intersection", "third-chord" or "degenerate" (P0 = P3)."""

    control: FloatArray
    rule: str

    def point(self, zeta: npt.ArrayLike) -> FloatArray:
        """B(ζ) for an array of parameters: shape (..., 2) (power basis, Horner's scheme)."""
        z = np.asarray(zeta, dtype=np.float64)[..., None]
        p0, p1, p2, p3 = self.control
        c1 = 3.0 * (p1 - p0)
        c2 = 3.0 * (p0 - 2.0 * p1 + p2)
        c3 = p3 - p0 + 3.0 * (p1 - p2)
        out: FloatArray = ((c3 * z + c2) * z + c1) * z + p0
        return out

    def derivative(self, zeta: npt.ArrayLike) -> FloatArray:
        """B′(ζ) = 3[(1−ζ)²(P1−P0) + 2(1−ζ)ζ(P2−P1) + ζ²(P3−P2)]: shape (..., 2)."""
        z = np.asarray(zeta, dtype=np.float64)
        w = 1.0 - z
        basis = np.stack([w * w, 2.0 * w * z, z * z], axis=-1)
        out: FloatArray = 3.0 * (basis @ np.diff(self.control, axis=0))
        return out


def bezier_reference(p0: Sequence[float] | FloatArray, h0: float,
                     p3: Sequence[float] | FloatArray, h3: float) -> Bezier:
    """The reference path of Algorithm 1 line 1 (GenerateBézierCurve; SPEC §4): a cubic Bézier with
    P0 = ego position ``p0`` (heading ``h0``) and P3 = nav point ``p3`` (heading ``h3``).

    P1 and P2 lie on the ego's heading line (forwards from P0) and on the nav point's heading line (followed
    *backwards* from P3), towards their intersection X = P0 + s·u0 = P3 − t·u3 (u = (cos h, sin h)):

    * if 0.05·d < s ≤ d and 0.05·d < t ≤ d (d = |P3 − P0|, the chord): P1 = P0 + (2/3)·s·u0,
      P2 = P3 − (2/3)·t·u3.
      This cubic is exactly the quadratic Bézier (P0, X, P3) raised to degree 3: tangent to both heading
      lines, inside the triangle P0 X P3, and close to a circular arc for turns up to ~120° (the paper
      places both at X; the 2/3 rule keeps the tangent directions and bends less sharply at X);
    * otherwise — parallel lines (|u0 × u3| ≤ 1e-9), X behind either point (s ≤ 0 or t ≤ 0, e.g. a lane
      change with converging headings), at one of them (s or t ≤ 0.05·d: the tangent there would nearly
      vanish) or absurdly far (s > d or t > d, e.g. near-parallel lines or a U-turn): P1 = P0 + (d/3)·u0,
      P2 = P3 − (d/3)·u3 ("third-chord");
    * d = 0: all four control points are P0 ("degenerate").

    In every case B(0) = P0, B(1) = P3, B′(0) ∥ +u0 and B′(1) ∥ +u3.
    """
    x0, y0 = float(p0[0]), float(p0[1])
    x3, y3 = float(p3[0]), float(p3[1])
    if not all(math.isfinite(v) for v in (x0, y0, x3, y3, h0, h3)):
        raise ValueError("bezier_reference: positions and headings must be finite")
    c0, s0, c3, s3 = math.cos(h0), math.sin(h0), math.cos(h3), math.sin(h3)
    dx, dy = x3 - x0, y3 - y0
    d = math.hypot(dx, dy)
    if d <= 1e-12:
        return Bezier(np.array([[x0, y0]] * 4, dtype=np.float64), "degenerate")
    # P0 + s u0 = P3 − t u3  ⇔  s u0 + t u3 = (dx, dy); Cramer's rule with det = u0 × u3.
    det = c0 * s3 - s0 * c3
    rule = "third-chord"
    a = b = d / 3.0
    if abs(det) > 1e-9:
        s = (dx * s3 - dy * c3) / det
        t = (c0 * dy - s0 * dx) / det
        lo, hi = _INTERSECTION_MIN * d, _INTERSECTION_LIMIT * d
        if lo < s <= hi and lo < t <= hi:
            rule = "intersection"
            a, b = _INTERSECTION_FRACTION * s, _INTERSECTION_FRACTION * t
    control = np.array([[x0, y0], [x0 + a * c0, y0 + a * s0], [x3 - b * c3, y3 - b * s3], [x3, y3]],
                       dtype=np.float64)
    return Bezier(control, rule)


def sample_dense(curve: Bezier, spacing: float = 0.5) -> FloatArray:
    """Dense waypoints of Algorithm 1 line 2 (Sampling): (K, 2) points of ``curve`` from B(0) to B(1)
    inclusive, evenly spaced by arc length at L/⌈L/spacing⌉ ≤ ``spacing`` (L the curve length).

    The arc length is tabulated on a fine, uniform ζ grid (≥ 4 samples per output interval); the output
    parameters are interpolated in that table and evaluated on the curve, so every point lies exactly on
    the curve and the arc-length spacing is even up to the table's error (consecutive points are at most
    ``spacing``·(1 + 1e-3) apart; closer only where the curve itself folds back, e.g. at a cusp of a
    U-turn reference). A degenerate curve gives one point.
    """
    if not (spacing > 0.0 and math.isfinite(spacing)):
        raise ValueError(f"sample_dense: spacing must be > 0 and finite, got {spacing!r}")
    ctrl = curve.control
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = ctrl.tolist()
    hull = math.hypot(x1 - x0, y1 - y0) + math.hypot(x2 - x1, y2 - y1) + math.hypot(x3 - x2, y3 - y2)
    if hull <= 1e-12:  # control polygon length ≥ curve length
        return ctrl[:1].copy()
    n_fine = max(32, 4 * math.ceil(hull / spacing)) + 1
    zeta = np.arange(n_fine) * (1.0 / (n_fine - 1))
    zeta[-1] = 1.0
    pts = curve.point(zeta)
    d = np.diff(pts, axis=0)
    cum = np.empty(n_fine)
    cum[0] = 0.0
    np.cumsum(np.hypot(d[:, 0], d[:, 1]), out=cum[1:])
    length = float(cum[-1])
    m = max(1, math.ceil(length / spacing - 1e-9))
    out = curve.point(np.interp(np.arange(m + 1) * (length / m), cum, zeta))
    out[0] = ctrl[0]
    out[-1] = ctrl[3]
    return out
