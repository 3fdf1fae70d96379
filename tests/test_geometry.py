"""Oriented-box intersection (argus_kernel.geometry; SPEC §1, §3: boxes are closed, touching boxes intersect).

Oracle: shapely 2 (``shapely.polygons`` of `obb_corners`, ``shapely.intersects``, vectorised). The SAT works on
(centre, cos, sin, half extents) and shapely on the rounded corners, so the two can only disagree when the
boxes are within a few ulps (~1e-15 m) of touching; random draws never get there, and every boundary case
below with a gap or overlap of at least 1e-9 m is checked against both the construction and shapely.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import numpy.typing as npt
import pytest
import shapely

from argus_kernel.geometry import obb_corners, obb_intersect, obb_intersect_batch, obb_overlap

Arr = npt.NDArray[np.float64]
GAPS = (1e-9, 1e-6, 1e-3)


def _shapely(a: Arr, b: Arr) -> npt.NDArray[np.bool_]:
    """Oracle: do the polygons with the corners of boxes a, b (arrays (N, 5)) intersect?"""
    pa = shapely.polygons(obb_corners(a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4]))
    pb = shapely.polygons(obb_corners(b[:, 0], b[:, 1], b[:, 2], b[:, 3], b[:, 4]))
    return np.asarray(shapely.intersects(pa, pb), dtype=bool)


def _overlap_of_boxes(a: Arr, b: Arr) -> npt.NDArray[np.bool_]:
    """`obb_overlap` on boxes (..., 5), trig and half extents computed here."""
    return obb_overlap(a[..., 0], a[..., 1], np.cos(a[..., 2]), np.sin(a[..., 2]), a[..., 3] / 2, a[..., 4] / 2,
                       b[..., 0], b[..., 1], np.cos(b[..., 2]), np.sin(b[..., 2]), b[..., 3] / 2, b[..., 4] / 2)


def _random_pairs(rng: np.random.Generator, n: int) -> tuple[Arr, Arr]:
    """Pairs of boxes of which about half intersect: positions anywhere in a 200 m square, the second box
    within ±5.2 m of the first; lengths 0.3–12 m, widths 0.3–3.5 m; a fifth of the pairs with headings
    snapped to multiples of π/2 and a tenth with equal headings (parallel edges)."""
    a = np.empty((n, 5))
    b = np.empty((n, 5))
    a[:, 0:2] = rng.uniform(-100.0, 100.0, (n, 2))
    b[:, 0:2] = a[:, 0:2] + rng.uniform(-5.2, 5.2, (n, 2))
    a[:, 2] = rng.uniform(-math.pi, math.pi, n)
    b[:, 2] = rng.uniform(-math.pi, math.pi, n)
    snap = rng.random(n) < 0.2
    a[snap, 2] = rng.integers(-2, 3, int(snap.sum())) * (math.pi / 2)
    b[snap, 2] = rng.integers(-2, 3, int(snap.sum())) * (math.pi / 2)
    same = rng.random(n) < 0.1
    b[same, 2] = a[same, 2]
    a[:, 3] = rng.uniform(0.3, 12.0, n)
    b[:, 3] = rng.uniform(0.3, 12.0, n)
    a[:, 4] = rng.uniform(0.3, 3.5, n)
    b[:, 4] = rng.uniform(0.3, 3.5, n)
    return a, b


def _disagreements(name: str, got: npt.NDArray[np.bool_], want: npt.NDArray[np.bool_], a: Arr, b: Arr) -> str:
    bad = np.flatnonzero(got != want)
    rows = "\n".join(f"  a={a[i].tolist()} b={b[i].tolist()} {name}={bool(got[i])} oracle={bool(want[i])}"
                     for i in bad[:5])
    return f"{bad.size} disagreements of {name} with the oracle:\n{rows}"


# --------------------------------------------------------------------------- oracle agreement


def test_random_pairs_agree_with_shapely_all_four_implementations() -> None:
    rng = np.random.default_rng(20240617)
    n = 120_000
    a, b = _random_pairs(rng, n)
    want = _shapely(a, b)
    assert 0.4 < want.mean() < 0.6, f"the draw should make about half the pairs intersect, got {want.mean():.3f}"
    vec = _overlap_of_boxes(a, b)
    batch = obb_intersect_batch(a, b)
    assert vec.shape == batch.shape == (n,)
    assert vec.dtype == batch.dtype == np.bool_
    assert np.array_equal(vec, want), _disagreements("obb_overlap", vec, want, a, b)
    assert np.array_equal(batch, want), _disagreements("obb_intersect_batch", batch, want, a, b)
    sub = rng.choice(n, 12_000, replace=False)
    scalar = np.array([obb_intersect(a[i], b[i]) for i in sub])
    assert np.array_equal(scalar, want[sub]), _disagreements("obb_intersect", scalar, want[sub], a[sub], b[sub])


def test_random_pairs_are_symmetric_bit_for_bit() -> None:
    a, b = _random_pairs(np.random.default_rng(7), 50_000)
    assert np.array_equal(obb_intersect_batch(a, b), obb_intersect_batch(b, a))


def test_random_nested_and_concentric_boxes_intersect() -> None:
    rng = np.random.default_rng(11)
    n = 20_000
    big = np.column_stack([rng.uniform(-50, 50, (n, 2)), rng.uniform(-math.pi, math.pi, n),
                           rng.uniform(2.0, 12.0, n), rng.uniform(1.0, 3.5, n)])
    # a small box strictly inside the big one: centre within the big box, shrunk by the small box's radius
    small = np.empty_like(big)
    small[:, 3] = rng.uniform(0.05, 0.45, n) * big[:, 4]
    small[:, 4] = rng.uniform(0.05, 0.45, n) * big[:, 4]
    rad = 0.5 * np.hypot(small[:, 3], small[:, 4])
    u = rng.uniform(-1, 1, n) * (0.5 * big[:, 3] - rad)
    v = rng.uniform(-1, 1, n) * (0.5 * big[:, 4] - rad)
    c, s = np.cos(big[:, 2]), np.sin(big[:, 2])
    small[:, 0] = big[:, 0] + u * c - v * s
    small[:, 1] = big[:, 1] + u * s + v * c
    small[:, 2] = rng.uniform(-math.pi, math.pi, n)
    concentric = big.copy()
    concentric[:, 2] = rng.uniform(-math.pi, math.pi, n)
    for other in (small, concentric, big):
        assert obb_intersect_batch(big, other).all()
        assert obb_intersect_batch(other, big).all()
        assert _shapely(big, other).all()


# --------------------------------------------------------------------------- exact boundary cases

# Dyadic sizes and centres: every sum below is exact, so "touching" is exact for axis-aligned boxes.
_SIZES = ((4.0, 2.0), (0.5, 0.25), (12.0, 3.0), (1.0, 1.0), (4.75, 2.125))
_CENTRES = ((0.0, 0.0), (1000.5, -250.25), (-37.125, 12.0))
# Exact trig of the four axis-aligned headings 0, π/2, π, 3π/2 (math.cos(math.pi / 2) is 6.1e-17, not 0).
_TRIG = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))
# Contact kinds: (sx, sy, kind): edge-to-edge along x / y, corner-to-corner, corner-of-b-on-edge-of-a.
_CONTACTS = ((1, 0, "edge"), (-1, 0, "edge"), (0, 1, "edge"), (0, -1, "edge"),
             (1, 1, "corner"), (-1, 1, "corner"), (1, -1, "corner"), (-1, -1, "corner"),
             (1, 0, "corner-edge"), (0, -1, "corner-edge"), (-1, 0, "corner-edge"), (0, 1, "corner-edge"))


def _axis_aligned_cases(gap: float) -> tuple[Arr, list[str]]:
    """Rows (x1, y1, c1, s1, hl1, hw1, x2, y2, c2, s2, hl2, hw2): box 2 placed at world-axis gap `gap` (< 0:
    overlap) from box 1, for every centre, size pair, exact axis-aligned / 90°-rotated trig and contact."""
    rows: list[tuple[float, ...]] = []
    labels: list[str] = []
    for (cx, cy), t1, t2, (l1, w1), (l2, w2), (sx, sy, kind) in itertools.product(
            _CENTRES, _TRIG, _TRIG, _SIZES, _SIZES, _CONTACTS):
        ex1, ey1 = (l1 / 2, w1 / 2) if t1[1] == 0.0 else (w1 / 2, l1 / 2)  # world half extents
        ex2, ey2 = (l2 / 2, w2 / 2) if t2[1] == 0.0 else (w2 / 2, l2 / 2)
        dx, dy = sx * (ex1 + ex2 + gap), sy * (ey1 + ey2 + gap)
        if kind == "corner-edge":  # a corner of box 2 on the interior of an edge of box 1
            if sx:
                dy = ey2 - ey1 / 2
            else:
                dx = ex2 - ex1 / 2
        rows.append((cx, cy, *t1, l1 / 2, w1 / 2, cx + dx, cy + dy, *t2, l2 / 2, w2 / 2))
        labels.append(f"{kind} c={(cx, cy)} trig={t1},{t2} sizes={(l1, w1)},{(l2, w2)} dir={(sx, sy)}")
    return np.array(rows), labels


def _check_rows(rows: Arr, labels: list[str], want: bool) -> None:
    got = obb_overlap(*rows.T)
    bad = [labels[i] for i in np.flatnonzero(got != want)]
    assert not bad, f"{len(bad)} cases not {want}: {bad[:5]}"
    swapped = obb_overlap(*np.concatenate([rows[:, 6:], rows[:, :6]], axis=1).T)
    assert np.array_equal(swapped, got)
    for i in range(0, len(rows), 97):  # the scalar kernel on a sample (exact trig through obb_overlap, 0-d)
        assert bool(obb_overlap(*rows[i].tolist())) is want, labels[i]


def test_exactly_touching_boxes_intersect_edge_corner_and_corner_on_edge() -> None:
    rows, labels = _axis_aligned_cases(0.0)
    _check_rows(rows, labels, True)


@pytest.mark.parametrize("gap", GAPS)
def test_boxes_separated_by_a_tiny_gap_do_not_intersect(gap: float) -> None:
    rows, labels = _axis_aligned_cases(gap)
    _check_rows(rows, labels, False)


def test_boxes_overlapping_by_1e_9_intersect() -> None:
    rows, labels = _axis_aligned_cases(-1e-9)
    _check_rows(rows, labels, True)


@pytest.mark.parametrize("gap", (0.0, *GAPS, -1e-9))
def test_heading_based_api_axis_aligned_boundary(gap: float) -> None:
    """Heading 0 has exact trig, so obb_intersect / obb_intersect_batch see exact contacts too; shapely agrees."""
    rows, _ = _axis_aligned_cases(gap)
    rows = rows[(rows[:, 2] == 1.0) & (rows[:, 8] == 1.0)]
    a = np.column_stack([rows[:, 0], rows[:, 1], np.zeros(len(rows)), 2 * rows[:, 4], 2 * rows[:, 5]])
    b = np.column_stack([rows[:, 6], rows[:, 7], np.zeros(len(rows)), 2 * rows[:, 10], 2 * rows[:, 11]])
    want = gap <= 0.0
    assert (obb_intersect_batch(a, b) == want).all()
    assert all(obb_intersect(a[i], b[i]) is want for i in range(len(a)))
    assert (_shapely(a, b) == want).all()


def test_named_touching_cases() -> None:
    a = (0.0, 0.0, 0.0, 4.0, 2.0)  # x in [-2, 2], y in [-1, 1]
    assert obb_intersect(a, (4.0, 0.0, 0.0, 4.0, 2.0))  # edge to edge
    assert obb_intersect(a, (3.0, 1.5, 0.0, 2.0, 1.0))  # corner (2, 1) to corner
    assert obb_intersect(a, (4.0, 2.0, 0.0, 4.0, 2.0))  # corner to corner, diagonal
    assert obb_intersect(a, (3.0, 0.0, 0.0, 2.0, 4.0))  # edge against a longer edge
    assert obb_intersect(a, (0.0, 1.5, 0.0, 1.0, 1.0))  # short edge on a long edge
    assert not obb_intersect(a, (4.0 + 1e-9, 0.0, 0.0, 4.0, 2.0))
    assert not obb_intersect(a, (4.0, 2.0 + 1e-9, 0.0, 4.0, 2.0))
    assert obb_intersect(a, (4.0 - 1e-9, 0.0, 0.0, 4.0, 2.0))
    # 90° rotation with exact trig (obb_overlap): b spans x in [2, 4], y in [-2, 2] / y in [1, 5]
    assert bool(obb_overlap(0.0, 0.0, 1.0, 0.0, 2.0, 1.0, 3.0, 0.0, 0.0, 1.0, 2.0, 1.0))
    assert bool(obb_overlap(0.0, 0.0, 1.0, 0.0, 2.0, 1.0, 3.0, 3.0, 0.0, 1.0, 2.0, 1.0))
    assert not bool(obb_overlap(0.0, 0.0, 1.0, 0.0, 2.0, 1.0, 3.0 + 1e-9, 3.0, 0.0, 1.0, 2.0, 1.0))
    assert not bool(obb_overlap(0.0, 0.0, 1.0, 0.0, 2.0, 1.0, 3.0, 3.0 + 1e-9, 0.0, -1.0, 2.0, 1.0))


def test_heading_pi_over_2_is_not_an_exact_rotation() -> None:
    """math.cos(math.pi / 2) = 6.1e-17 (and math.sin(math.pi) = 1.2e-16): a box at heading π/2 is turned by
    90° − 6.1e-17 rad and its corners move by about size × 6e-17, so a nominally exact corner contact at such a
    heading is really a gap or an overlap of ~1e-16 m. The float SAT answers within its own rounding there, and
    shapely (which rounds the corners first) may answer differently: e.g. a = (0, 0, 0, 4, 2) against
    b = (3, 3, 3π/2, 4, 2) is True for the SAT and False for shapely, and exact rational arithmetic on the
    represented boxes also finds a ~1e-16 m gap. These are the only SAT/shapely disagreements seen; any
    gap or overlap of 1e-9 m is resolved, and with exact trig (obb_overlap) the contact is exact."""
    a = (0.0, 0.0, 0.0, 4.0, 2.0)
    for h, (bx, by), (sx, sy) in ((math.pi / 2, (-3.5, 7.0), (-1.0, 1.0)), (3 * math.pi / 2, (3.0, 3.0), (1.0, 1.0)),
                                  (math.pi, (4.0, 2.0), (1.0, 1.0))):
        length, width = (12.0, 3.0) if h == math.pi / 2 else (4.0, 2.0)
        for g in GAPS:
            assert not obb_intersect(a, (bx + sx * g, by + sy * g, h, length, width))
        assert obb_intersect(a, (bx - sx * 1e-9, by - sy * 1e-9, h, length, width))
        c, s = (0.0, 1.0) if h == math.pi / 2 else (0.0, -1.0) if h == 3 * math.pi / 2 else (-1.0, 0.0)
        assert bool(obb_overlap(0.0, 0.0, 1.0, 0.0, 2.0, 1.0, bx, by, c, s, length / 2, width / 2))


def test_identical_boxes_intersect() -> None:
    for box in ((0.0, 0.0, 0.0, 4.9, 2.1), (12.3, -7.7, 0.3, 0.5, 0.5), (1e3, 1e3, -2.9, 18.0, 2.6)):
        assert obb_intersect(box, box)


def test_one_box_containing_another() -> None:
    big = (10.0, 5.0, 0.3, 8.0, 4.0)
    small = (10.5, 5.2, -1.1, 1.0, 0.6)
    assert obb_intersect(big, small)
    assert obb_intersect(small, big)


def test_degenerate_zero_size_boxes_are_closed_sets() -> None:
    a = (0.0, 0.0, 0.0, 4.0, 2.0)
    assert obb_intersect(a, (2.0, 1.0, 0.0, 0.0, 0.0))  # a point on a corner
    assert not obb_intersect(a, (2.0 + 1e-9, 1.0, 0.0, 0.0, 0.0))
    assert obb_intersect(a, (3.0, 0.0, 0.0, 2.0, 0.0))  # a segment touching an edge


# --------------------------------------------------------------------------- rotated boxes, gap along a face normal


def _face_normal_cases(rng: np.random.Generator, n: int, gap: float, corner: bool,
                       heading1: float | None = None) -> tuple[Arr, Arr]:
    """Box b placed so that its corner nearest to box a along one of a's face normals n lies at distance
    `gap` beyond a's face (gap < 0: that deep inside a). The contact point is the face interior
    (corner=False) or a's corner, pushed out of / into a by |gap| along the face too (corner=True).
    By the separating axis theorem gap > 0 separates (along n) and gap < 0 puts b's corner inside a."""
    a = np.column_stack([rng.uniform(-50, 50, (n, 2)),
                         np.full(n, heading1) if heading1 is not None else rng.uniform(-math.pi, math.pi, n),
                         rng.uniform(0.5, 12.0, n), rng.uniform(0.5, 3.5, n)])
    b = np.column_stack([np.zeros((n, 2)), rng.uniform(-math.pi, math.pi, n),
                         rng.uniform(0.5, 12.0, n), rng.uniform(0.5, 3.5, n)])
    same = rng.random(n) < 0.2
    b[same, 2] = a[same, 2]  # parallel edges: edge-to-edge contact
    c, s = np.cos(a[:, 2]), np.sin(a[:, 2])
    u, v = np.column_stack([c, s]), np.column_stack([-s, c])
    along_u = rng.random(n) < 0.5
    sign = np.where(rng.random(n) < 0.5, 1.0, -1.0)[:, None]
    normal = np.where(along_u[:, None], u, v) * sign
    tangent = np.where(along_u[:, None], v, u)
    e_normal = np.where(along_u, a[:, 3], a[:, 4]) / 2
    e_tangent = np.where(along_u, a[:, 4], a[:, 3]) / 2
    if corner:
        t = np.where(rng.random(n) < 0.5, 1.0, -1.0) * (e_tangent + gap)
    else:
        t = rng.uniform(-0.9, 0.9, n) * e_tangent
    offsets = obb_corners(0.0, 0.0, b[:, 2], b[:, 3], b[:, 4])  # (n, 4, 2) corners of b relative to its centre
    k = np.argmin(np.einsum("nkj,nj->nk", offsets, normal), axis=1)
    nearest = offsets[np.arange(n), k]
    contact = a[:, 0:2] + (e_normal + gap)[:, None] * normal + t[:, None] * tangent
    b[:, 0:2] = contact - nearest
    return a, b


@pytest.mark.parametrize("corner", (False, True), ids=("corner-or-edge-on-face", "corner-to-corner"))
@pytest.mark.parametrize("gap", (*GAPS, -1e-9, -1e-6, -1e-3))
def test_rotated_boxes_gap_along_a_face_normal(gap: float, corner: bool) -> None:
    rng = np.random.default_rng(int(1e9 * abs(gap)) + 2 * corner + (gap > 0))
    a, b = _face_normal_cases(rng, 4000, gap, corner)
    want = gap < 0
    for name, got in (("obb_overlap", _overlap_of_boxes(a, b)), ("obb_intersect_batch", obb_intersect_batch(a, b)),
                      ("obb_intersect_batch swapped", obb_intersect_batch(b, a))):
        assert (got == want).all(), _disagreements(name, got, np.full(len(a), want), a, b)
    assert all(obb_intersect(a[i], b[i]) is want for i in range(0, len(a), 20))
    oracle = _shapely(a, b)
    assert (oracle == want).all(), _disagreements("shapely", oracle, np.full(len(a), want), a, b)


@pytest.mark.parametrize("gap", (1e-9, -1e-9))
def test_heading_0_3_with_gap_1e_9_along_a_face_normal(gap: float) -> None:
    h = 0.3
    c, s = math.cos(h), math.sin(h)
    a = (1.0, 2.0, h, 4.0, 2.0)
    # same heading, shifted by length + gap along the heading: edge to edge
    edge = (1.0 + (4.0 + gap) * c, 2.0 + (4.0 + gap) * s, h, 4.0, 2.0)
    # same heading, shifted by width + gap across: long edge to long edge, offset along the edge by 1 m
    side = (1.0 + 1.0 * c - (2.0 + gap) * s, 2.0 + 1.0 * s + (2.0 + gap) * c, h, 4.0, 2.0)
    want = gap < 0
    assert obb_intersect(a, edge) is want
    assert obb_intersect(a, side) is want
    rng = np.random.default_rng(3)
    for corner in (False, True):
        aa, bb = _face_normal_cases(rng, 500, gap, corner, heading1=h)
        assert (obb_intersect_batch(aa, bb) == want).all()
        assert (_shapely(aa, bb) == want).all()
    both = np.array([a, a]), np.array([edge, side])
    assert (_shapely(*both) == want).all()


# --------------------------------------------------------------------------- broadcasting and shapes


def test_broadcast_ego_frames_against_actor_frames() -> None:
    rng = np.random.default_rng(5)
    n_actors, n_frames = 16, 61
    ego = np.column_stack([np.linspace(0, 30, n_frames), rng.normal(0, 0.3, n_frames),
                           rng.normal(0, 0.2, n_frames), np.full(n_frames, 4.9), np.full(n_frames, 2.1)])
    actors = np.stack([np.column_stack([rng.uniform(0, 30, n_frames), rng.uniform(-4, 4, n_frames),
                                        rng.uniform(-math.pi, math.pi, n_frames),
                                        rng.uniform(0.5, 6, n_frames), rng.uniform(0.5, 2.5, n_frames)])
                       for _ in range(n_actors)])
    got = obb_overlap(ego[:, 0], ego[:, 1], np.cos(ego[:, 2]), np.sin(ego[:, 2]), ego[:, 3] / 2, ego[:, 4] / 2,
                      actors[..., 0], actors[..., 1], np.cos(actors[..., 2]), np.sin(actors[..., 2]),
                      actors[..., 3] / 2, actors[..., 4] / 2)
    assert got.shape == (n_actors, n_frames) and got.dtype == np.bool_
    assert 0 < got.sum() < got.size
    want = np.array([[obb_intersect(ego[f], actors[j, f]) for f in range(n_frames)] for j in range(n_actors)])
    assert np.array_equal(got, want)
    assert np.array_equal(obb_intersect_batch(ego, actors), want)
    assert np.array_equal(obb_intersect_batch(actors, ego), want)


def test_broadcast_shapes_scalars_columns_and_empty() -> None:
    rng = np.random.default_rng(9)
    a = np.column_stack([rng.uniform(-3, 3, (7, 2)), rng.uniform(-3, 3, 7), rng.uniform(1, 5, 7),
                         rng.uniform(1, 2, 7)])
    b = np.column_stack([rng.uniform(-3, 3, (5, 2)), rng.uniform(-3, 3, 5), rng.uniform(1, 5, 5),
                         rng.uniform(1, 2, 5)])
    grid = obb_intersect_batch(a[:, None, :], b[None, :, :])
    assert grid.shape == (7, 5)
    assert np.array_equal(grid, [[obb_intersect(a[i], b[j]) for j in range(5)] for i in range(7)])
    # (A, 1) positions against (F,) trig and sizes
    col = obb_overlap(a[:, 0:1], a[:, 1:2], np.cos(a[:, 2:3]), np.sin(a[:, 2:3]), a[:, 3:4] / 2, a[:, 4:5] / 2,
                      b[:, 0], b[:, 1], np.cos(b[:, 2]), np.sin(b[:, 2]), b[:, 3] / 2, b[:, 4] / 2)
    assert np.array_equal(col, grid)
    # scalars: a 0-d bool array
    zero_d = obb_overlap(0.0, 0.0, 1.0, 0.0, 2.0, 1.0, 4.0, 0.0, 1.0, 0.0, 2.0, 1.0)
    assert isinstance(zero_d, np.ndarray) and zero_d.shape == () and bool(zero_d)
    assert obb_intersect_batch(a[0], b[0]).shape == ()
    # mixed scalar / array
    mixed = obb_overlap(0.0, 0.0, 1.0, 0.0, 2.0, 1.0, np.array([4.0, 4.5]), 0.0, 1.0, 0.0, 2.0, 1.0)
    assert mixed.tolist() == [True, False]
    # no actors
    empty = obb_intersect_batch(a[0], np.empty((0, 61, 5)))
    assert empty.shape == (0, 61)
    # inputs are not modified
    a_copy = a.copy()
    obb_intersect_batch(a, a)
    assert np.array_equal(a, a_copy)


def test_corners_shape_order_and_orientation() -> None:
    corners = obb_corners(1.0, 2.0, 0.0, 4.0, 2.0)
    assert corners.shape == (4, 2)
    assert corners.tolist() == [[3.0, 3.0], [-1.0, 3.0], [-1.0, 1.0], [3.0, 1.0]]
    rng = np.random.default_rng(1)
    length, width = rng.uniform(0.5, 10, (3, 4)), rng.uniform(0.5, 3, (3, 4))
    many = obb_corners(rng.normal(size=(3, 4)), rng.normal(size=(3, 4)), rng.uniform(-4, 4, (3, 4)), length, width)
    assert many.shape == (3, 4, 4, 2)
    x, y = many[..., 0], many[..., 1]
    area = 0.5 * (x * np.roll(y, -1, axis=-1) - np.roll(x, -1, axis=-1) * y).sum(axis=-1)
    np.testing.assert_allclose(area, length * width, rtol=1e-12)  # counter-clockwise, the right size
    assert obb_corners(0.0, 0.0, np.zeros(6), 4.0, 2.0).shape == (6, 4, 2)


# --------------------------------------------------------------------------- invalid input


@pytest.mark.parametrize("bad", [(1.0, 2.0, 0.0, 4.0), (0.0, 0.0, 0.0, 4.0, 2.0, 1.0), (0.0, 0.0, 0.0, -4.0, 2.0),
                                 (0.0, 0.0, 0.0, 4.0, -0.1), (math.nan, 0.0, 0.0, 4.0, 2.0),
                                 (0.0, 0.0, math.inf, 4.0, 2.0), ("a", 0.0, 0.0, 4.0, 2.0)])
def test_obb_intersect_rejects_malformed_boxes(bad: tuple[object, ...]) -> None:
    good = (0.0, 0.0, 0.0, 4.0, 2.0)
    with pytest.raises(ValueError):
        obb_intersect(bad, good)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        obb_intersect(good, bad)  # type: ignore[arg-type]


def test_obb_intersect_batch_rejects_wrong_last_dimension() -> None:
    with pytest.raises(ValueError):
        obb_intersect_batch(np.zeros((3, 4)), np.zeros((3, 5)))
    with pytest.raises(ValueError):
        obb_intersect_batch(np.zeros(5), np.zeros(()))


def test_vectorised_form_reports_no_intersection_for_nan() -> None:
    """Documented: obb_overlap does not validate; NaN compares false, so validation is the caller's (SPEC §6)."""
    assert not bool(obb_overlap(math.nan, 0.0, 1.0, 0.0, 2.0, 1.0, 0.0, 0.0, 1.0, 0.0, 2.0, 1.0))


# --------------------------------------------------------------------------- the fast paths (F-d)


def test_few_pairs_path_equals_the_vectorised_sat() -> None:
    """Up to eight pairs `obb_overlap` runs the scalar `_sat` pair by pair: it must give what the numpy
    path gives for the same pairs (computed here inside a larger batch), near-touching pairs included."""
    rng = np.random.default_rng(7)
    a, b = _random_pairs(rng, 4000)
    b[::7, 0] = a[::7, 0] + 0.5 * (a[::7, 3] + b[::7, 3])  # exactly touching along x for equal headings
    b[::7, 1], b[::7, 2], a[::7, 2] = a[::7, 1], 0.0, 0.0
    big = _overlap_of_boxes(a, b)
    assert big.any() and not big.all()
    for n in (1, 2, 3, 5, 8):
        for start in range(0, 4000 - n, 97):
            part = _overlap_of_boxes(a[start:start + n], b[start:start + n])
            assert np.array_equal(part, big[start:start + n]), (n, start)
    # broadcast shapes on the few-pairs path: a scalar box against a column of boxes
    got = obb_overlap(0.0, 0.0, 1.0, 0.0, 2.0, 1.0, np.array([[4.0], [4.0 + 1e-9]]), 0.0, 1.0, 0.0, 2.0, 1.0)
    assert got.shape == (2, 1) and got.tolist() == [[True], [False]]  # touching meets, 1e-9 m apart does not


def test_may_meet_is_true_wherever_the_sat_reports_a_meeting() -> None:
    """`may_meet` (the broad phase before the SAT) may only drop pairs that do not meet: on random pairs,
    exactly touching pairs and pairs 1e-9 m apart it is True wherever `obb_overlap` is, and it does drop
    the pairs that are far apart."""
    from argus_kernel.geometry import circumradius, may_meet

    rng = np.random.default_rng(11)
    a, b = _random_pairs(rng, 20000)
    a[:, :2], a[:, 3:], b[:, 3:] = np.round(a[:, :2] * 8) / 8, np.round(a[:, 3:] * 4) / 4, np.round(b[:, 3:] * 4) / 4
    b[::5, 0] = a[::5, 0] + 0.5 * (a[::5, 3] + b[::5, 3])  # touching along x (equal headings, same y; exact)
    b[::5, 1], b[::5, 2], a[::5, 2] = a[::5, 1], 0.0, 0.0
    b[1::5, 0] = a[1::5, 0] + 0.5 * (a[1::5, 3] + b[1::5, 3]) + 1e-9  # 1e-9 m apart
    b[1::5, 1], b[1::5, 2], a[1::5, 2] = a[1::5, 1], 0.0, 0.0
    meet = _overlap_of_boxes(a, b)
    reach = circumradius(a[:, 3] / 2, a[:, 4] / 2) + circumradius(b[:, 3] / 2, b[:, 4] / 2)
    maybe = may_meet(a[:, 0], a[:, 1], b[:, 0], b[:, 1], reach)
    assert meet[::5].all() and not meet[1::5].any()
    assert not (meet & ~maybe).any()
    assert (~maybe).sum() > 1000  # it drops far pairs
    assert not may_meet(0.0, 0.0, math.nan, 0.0, 5.0)
