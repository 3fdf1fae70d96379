"""What the kernel sees (issue 6, paper §RQ1 setup): privileged ground truth (Argus*) or a perturbed BEV
(the paper's realistic, BEVFormer-based Argus).

* ``privileged``: every participant within ``SENSOR_RANGE`` of the ego with its true state; the signals
  with their true states; the road edges near the ego.
* ``perturbed``: as privileged, then per actor: a late first detection (``late_frames`` after it comes into
  range), per-frame missed detections (probability per kind), AR(1) noise (ρ = 0.97) on position, heading and
  speed, and a fixed size error; seeded per run, so a run is reproducible bit for bit.

The ego state (localisation) is exact in both modes. Returns a kernel `Scene`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from argus_kernel.scene import Actor, ActorKind, Scene, SignalKind, SignalState, StopSignal
from argus_kernel.sim.world import World

__all__ = ["PERCEPTION_MODES", "SENSOR_RANGE", "Perception", "PerturbedNoise"]

SENSOR_RANGE = 60.0  # m
PERCEPTION_MODES = ("privileged", "perturbed")
FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class PerturbedNoise:
    """The perturbed BEV's error model (module docstring). Standard deviations are stationary ones."""

    position: float = 0.25  # m
    heading: float = 0.02  # rad
    speed: float = 0.2  # m/s
    size: float = 0.05  # relative
    rho: float = 0.97
    late_frames: int = 6
    miss_vehicle: float = 0.05
    miss_pedestrian: float = 0.12
    miss_static: float = 0.0  # static objects are persistent in any real stack (map, tracking)


@dataclass
class _Track:
    first_seen: int
    err: FloatArray = field(default_factory=lambda: np.zeros(4))
    scale: tuple[float, float] = (1.0, 1.0)


class Perception:
    """One run's perception model: `observe(world)` → the kernel's `Scene`."""

    def __init__(self, mode: str, seed: int, noise: PerturbedNoise | None = None) -> None:
        if mode not in PERCEPTION_MODES:
            raise ValueError(f"unknown perception mode {mode!r}; choose from {PERCEPTION_MODES}")
        self.mode = mode
        self.noise = noise or PerturbedNoise()
        self.rng = np.random.default_rng(seed)
        self._tracks: dict[str, _Track] = {}
        self._chunks: list[FloatArray] | None = None
        self._chunk_points: FloatArray = np.zeros((0, 2))
        self._chunk_starts: npt.NDArray[np.intp] = np.zeros(0, dtype=np.intp)

    def _boundaries(self, world: World) -> tuple[FloatArray, ...]:
        """The road-boundary pieces (11 points, overlapping by one) with a point within sensor range. The
        per-piece minimum distance is one `np.minimum.reduceat` over all points (same values as per piece)."""
        if self._chunks is None:
            chunks = []
            for b in world.boundaries:
                for i in range(0, len(b) - 1, 10):
                    chunks.append(np.ascontiguousarray(b[i:i + 11]))
            self._chunks = [c for c in chunks if len(c) >= 2]
            if self._chunks:
                self._chunk_points = np.concatenate(self._chunks)
                self._chunk_starts = np.cumsum([0] + [len(c) for c in self._chunks[:-1]]).astype(np.intp)
        if not self._chunks:
            return ()
        ex, ey = world.ego.x, world.ego.y
        pts = self._chunk_points
        near = np.minimum.reduceat(np.hypot(pts[:, 0] - ex, pts[:, 1] - ey), self._chunk_starts) < SENSOR_RANGE
        return tuple(c for c, keep in zip(self._chunks, near.tolist(), strict=True) if keep)

    def observe(self, world: World) -> Scene:
        """The kernel's `Scene` at this frame: the actors within `SENSOR_RANGE` of the ego (perturbed: after the
        late first detection, missed detections and errors of `PerturbedNoise`), the signals in range with their
        states at ``world.t``, the road-boundary pieces near the ego and the speed limit. Advances the perturbed
        tracks and the generator."""
        ego = world.ego
        actors: list[Actor] = []
        nz = self.noise
        for a in world.actors:
            st = a.state
            if math.hypot(st.x - ego.x, st.y - ego.y) > SENSOR_RANGE:
                self._tracks.pop(a.id, None)
                continue
            kind = ActorKind[a.kind]
            if self.mode == "privileged":
                actors.append(Actor(a.id, kind, st.x, st.y, st.heading, st.speed, st.length, st.width))
                continue
            tr = self._tracks.get(a.id)
            if tr is None:
                tr = _Track(world.frame, scale=(1.0 + nz.size * float(self.rng.normal()),
                                                1.0 + nz.size * float(self.rng.normal())))
                tr.err = np.array([nz.position, nz.position, nz.heading, nz.speed]) * self.rng.normal(size=4)
                self._tracks[a.id] = tr
            sd = np.array([nz.position, nz.position, nz.heading, nz.speed])
            if kind is ActorKind.STATIC:
                sd = sd * np.array([0.5, 0.5, 0.5, 0.0])
            tr.err = nz.rho * tr.err + math.sqrt(1.0 - nz.rho ** 2) * sd * self.rng.normal(size=4)
            miss = {"VEHICLE": nz.miss_vehicle, "PEDESTRIAN": nz.miss_pedestrian}.get(a.kind, nz.miss_static)
            draw = float(self.rng.random())
            if world.frame - tr.first_seen < nz.late_frames or draw < miss:
                continue
            e = tr.err
            speed = max(0.0, st.speed + float(e[3])) if kind is not ActorKind.STATIC else 0.0
            actors.append(Actor(a.id, kind, st.x + float(e[0]), st.y + float(e[1]), st.heading + float(e[2]),
                                speed, st.length * tr.scale[0], st.width * tr.scale[1]))
        signals = tuple(StopSignal(s.id, SignalKind[s.kind], s.x, s.y, s.heading, SignalState[s.state(world.t)])
                        for s in world.signals if math.hypot(s.x - ego.x, s.y - ego.y) < SENSOR_RANGE)
        return Scene(tuple(actors), signals, self._boundaries(world), world.speed_limit)
