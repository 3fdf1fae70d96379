"""F-b, monitor completeness (SPEC §5), as hypothesis properties on scenes with exact prediction.

Scenes are generated so that every participant moves *exactly* as the monitor's own model predicts:
vehicles follow `kbm_step` with constant (a, δ) (never stopping, so the two-frame estimate of SPEC §3 is
exact from the second frame on), pedestrians walk at constant velocity, static obstacles stay, and the
ego drives straight at constant speed along a straight ADS plan (the reference controller then parses
a = 0, δ = 0). The monitor sees frames 0 … T; the truth is simulated for frames 0 … T + H.

For every intersection of the *true* (unenlarged) boxes at a frame j, let t_p = max(1, j − H) be the first
frame at which it is predictable (frame 0 has no history for the (a, δ) estimate). Checked (the flag
checks at the onset j of each contact, i.e. the first frame of a run of intersecting frames with one actor):

* `Fb_prediction`: at every frame t ∈ [t_p, j] the monitor predicts a collision no later than j
  (C^t ≠ None and C^t ≤ j). This is what exact prediction and enlargement factors ≥ 1 guarantee.
* `Fb_flag_eventually`: the collision flag is set at some frame in [t_p, j], unless the ego is in
  contact at every frame t_p − 1 … j (then C^t = t rises by one each frame and the paper's rule
  C^t ≤ C^{t−1} never fires — a collision already in progress since before t_p).
* `Fb_flag_at_first_frame` (SPEC §5 F-b as written: flagged *at* t_p) is NOT a property of the paper's
  rule: an earlier, enlargement-only predicted collision at C^{t_p−1} < C^{t_p} suppresses the flag.
  `first_frame_failures` reports such cases; `proofs/monitor_claims.py` keeps a concrete counterexample.

Import in your own suite: `from properties.monitor_props import exact_scenes, run_exact_scene`.
"""

from __future__ import annotations

from argus_kernel.proofs.exact_scenes import (
    T_OBSERVED,
    ExactActor,
    ExactOutcome,
    ExactScene,
    exact_scenes,
    run_exact_scene,
)
from argus_kernel.properties.profiles import scaled_settings
from hypothesis import given

__all__ = ["T_OBSERVED", "ExactActor", "ExactOutcome", "ExactScene", "exact_scenes", "run_exact_scene"]


@scaled_settings(ci_examples=2000, thorough_examples=20000)
@given(scene=exact_scenes())
def test_Fb_prediction_and_eventual_flag_on_exact_scenes(scene: ExactScene) -> None:
    """F-b.prediction and F-b.eventual on one exact scene (≥ 2,000 scenes in the CI profile)."""
    out = run_exact_scene(scene)
    assert not out.prediction_failures, f"F-b.prediction: {out.prediction_failures[:3]}"
    assert not out.eventual_failures, f"F-b.eventual: {out.eventual_failures[:3]}"
