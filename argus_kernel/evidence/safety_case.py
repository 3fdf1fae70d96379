"""The safety case: the paper's Eq. (formal) argument as a GSN-style goal structure (claims → strategies →
evidence), its assumptions and the limitations the kernel does not cover (issue 7; paper §Formal
Guarantees: "This safety guarantee is supported by four key proofs (a)–(d)").

One data structure, two renderings: `markdown()` (kept in docs/safety-case.md, which a test compares with
this module) and `html()` (in the evidence report, with each evidence node's live status).
"""

from __future__ import annotations

import html as _html
from collections.abc import Mapping
from dataclasses import dataclass, field

__all__ = ["ASSUMPTIONS", "LIMITATIONS", "ROOT", "Node", "html", "markdown"]


@dataclass(frozen=True)
class Node:
    """A GSN node. ``kind``: Goal, Strategy, Solution (evidence: ``claims`` are claim ids of `argus-kernel
    verify`, ``tests`` requirement ids whose tests count, or a named artifact), Context, Assumption."""

    id: str
    kind: str
    text: str
    claims: tuple[str, ...] = ()
    artifact: str = ""
    children: tuple[Node, ...] = field(default=())


ASSUMPTIONS: tuple[tuple[str, str], ...] = (
    ("A1", "Accurate perception and dynamics for F-b: every actor moves as the monitor predicts (the KBM with "
           "the (a, δ) estimated from two frames, pedestrians at constant velocity); F-b says nothing about "
           "misperceived or erratic actors."),
    ("A2", "Actuator and braking bounds for F-c: the speed command is tracked within one frame (gain 1/dt) "
           "with one frame of latency, the ego brakes with at least b_ego and at most b_phys, "
           "b_ego ≤ b_phys ≤ B_lead = 8 m/s², acceleration ≤ a_max = 4 m/s², dt = 0.05 s."),
    ("A3", "Leaders for F-c move along the ego's path and never brake harder than B_lead; crossing, oncoming "
           "and lateral conflicts are not F-c's subject."),
    ("A4", "s_0 ∈ Φ_safe (F-a) is an assumption the kernel checks and reports at its first frame; it does not "
           "act on it."),
    ("A5", "The gate's code runs as CPython executes the translated subset (unbounded ints); the proof covers "
           "window sizes M ≤ 32 with N, R, l symbolic."),
    ("A6", "Timing (F-d) is measured on the machine that ran the evidence, not bounded: the work per step is "
     "bounded (checked), its duration on the deployment machine is the integrator's to confirm "
     "(`argus-kernel bench kernel --bound-ms 5`)."),
    ("A7", "Composed safety (G0) assumes the plant and leaders of A2 and A3 at every frame; the kernel's "
           "assumption monitors (ego tracking, leader braking ≤ B_lead, frame period) detect violations larger "
           "than their tolerances and then let the mitigator drive; a leader that becomes tracked already "
           "outside J (cut-in, late detection) is outside G0."),
)

LIMITATIONS: tuple[str, ...] = (
    "F-b as the SPEC words it is false for the paper's C^t ≤ C^{t−1} rule (REFUTED with a stored scene); what "
    "holds is F-b.prediction (tested) and F-b.eventual (proved).",
    "The raw IDM is not safe (F-c.raw-idm REFUTED); safety rests on the verified envelope min(IDM, envelope).",
    "A static leader can stall the mitigator for good (F-c.static-leader-stall REFUTED): no-stall holds only "
    "with the restart gap of F-c.no-stall.",
    "No road-departure hazard: the monitor does not flag a trajectory leaving the road; the closed loop shows "
    "road-edge collisions of a noisy planner that no claim covers.",
    "Lateral and crossing conflicts (a car crossing with priority, a pedestrian stepping in from the side) are "
    "outside F-c; the collider response (F-c.R1–R3) answers them by prediction, without a proof. The closed-loop "
    "evaluation lists every mitigator collision with its cause and with exact counterfactuals from the takeover "
    "state (full braking for 3 s, braking and standing for 10 s, driving on); a state from which neither "
    "standing nor driving on escapes is reported as lost at the takeover, and steering escapes are not searched.",
    "In the paper preset the return to the ADS after R clean frames uses the paper's C^t ≤ C^{t−1} rule, "
    "which does not flag a collision the ADS trajectory keeps predicting at a constant time ahead, and no "
    "check that the ADS path is clear of static obstacles; KernelConfig.recovery_strict adds both (the "
    "closed-loop evaluation uses it). Neither checks moving traffic beside the ego beyond the monitor's "
    "prediction.",
    "Perception errors beyond the perturbed BEV model of the evaluation (occlusion, ghost objects, "
    "localisation error) are not evaluated.",
    "The closed-loop evidence comes from the project's own small simulator, not CARLA.",
)


def _sol(nid: str, text: str, *claims: str, artifact: str = "") -> Node:
    return Node(nid, "Solution", text, tuple(claims), artifact)


ROOT = Node("G-top", "Goal", "While ADS + Argus drive, the state stays in Φ_safe at every frame "
            "(paper Eq. formal: ∀ t, s_t ∈ Φ_safe) for the hazards collision, stop signal and stall.", children=(
    Node("C0", "Context", "Φ_safe: for every leader, gap ≥ RSS-style stopping distance with one frame of "
         "latency (argus_kernel/envelope.py phi_safe); hazards and parameters as SPEC §2–§5."),
    Node("S0", "Strategy", "Induction over frames along the paper's four legs (a)–(d), and the composition "
         "of the kernel step (e).", children=(
        Node("G-a", "Goal", "(a) Initial safety: s_0 ∈ Φ_safe.", children=(
            Node("A4", "Assumption", dict(ASSUMPTIONS)["A4"]),
            _sol("Sn-a", "The first frame's record reports F-a per leader (tests named Fa).", "F-a"),
        )),
        Node("G-b", "Goal", "(b) The hazard monitor flags every hazard of its hazard set.", children=(
            Node("A1", "Assumption", dict(ASSUMPTIONS)["A1"]),
            Node("S-b", "Strategy", "Split F-b into what holds and what does not (SPEC wording refuted).",
                 children=(
                     _sol("Sn-b1", "Counterexample to F-b as worded (receding earlier prediction).", "F-b"),
                     _sol("Sn-b2", "Hypothesis property on exact-prediction scenes.", "F-b.prediction"),
                     _sol("Sn-b3", "z3 proof that every predicted hit is flagged eventually.", "F-b.eventual"),
                     _sol("Sn-b4", "IPOPT worst-case search: enlargement covers KBM controls in the bound.",
                          "F-b.enlargement"),
                     _sol("Sn-b5", "Stop lines: the signal flag is set exactly when the plan crosses a binding "
                          "line (sample against an oracle; the paper's rule misses stopped egos).",
                          "F-b.stopline"),
                 )),
        )),
        Node("G-c", "Goal", "(c) While the mitigator drives, Φ_safe is forward-invariant: no rear-end with any "
             "leader, no stall.", children=(
            Node("A2", "Assumption", dict(ASSUMPTIONS)["A2"]),
            Node("A3", "Assumption", dict(ASSUMPTIONS)["A3"]),
            Node("S-c", "Strategy", "Prove the braking envelope once (casadi symbols through the runtime "
                 "code) and the dispatched speed min(IDM, envelope) against it.", children=(
                _sol("Sn-c1", "Envelope keeps J (hence Φ_safe) invariant.", "F-c.envelope"),
                _sol("Sn-c2", "HazardMitigator.speed as shipped (its source) dispatches in [0, envelope]: it "
                     "inherits it.", "F-c.envelope-idm"),
                _sol("Sn-c3", "No stall while the leader moves away / with the restart gap.", "F-c.no-stall"),
                _sol("Sn-c4", "Counter-evidence kept: raw IDM rear-ends; a static leader stalls.", "F-c.raw-idm",
                     "F-c.static-leader-stall"),
                _sol("Sn-c5", "Closed loop: no mitigator collision with F-c's premise holding.",
                     artifact="closed_loop"),
                _sol("Sn-c6", "Collider response F-c.R1–R3 (tests named Fc_R1–Fc_R3): every candidate it "
                     "dispatches is inside every leader's envelope (checked on every mitigator frame of a closed "
                     "loop); closed loops where the stop, the proceed and the collider hold each avoid a "
                     "collision the plan alone has.", "F-c"),
            )),
        )),
        Node("G-d", "Goal", "(d) When a takeover is necessary, control switches within the same frame.",
             children=(
            Node("A6", "Assumption", dict(ASSUMPTIONS)["A6"]),
            Node("A5", "Assumption", dict(ASSUMPTIONS)["A5"]),
            _sol("Sn-d1", "Gate proofs about the shipped code (z3, every M ≤ 32).", "G1", "G2", "G3", "G4", "G5",
                 "G6", "G7", "G8", "G9"),
            _sol("Sn-d2", "Bounded work per step (checked on the shipped code) and the measured worst-case step "
                 "time against its 5 ms target.", "F-d"),
        )),
        Node("G-e", "Goal", "(e) Composed (revision 2): whatever the ADS commands, every kernel step keeps every "
             "tracked leader's state in J (Φ_safe with the committed acceleration), so no rear-end.", children=(
            Node("A7", "Assumption", dict(ASSUMPTIONS)["A7"]),
            Node("S-e", "Strategy", "Simplex switching proved about the composed step: the ADS's command goes "
                 "out only inside every leader's envelope (the switch and the hand-back check), else the "
                 "mitigator's or the stop's, which are inside it.", children=(
                _sol("Sn-e1", "z3 over ArgusKernel._dispatch with the translated gate step and envelope; five wrong "
                     "kernels rejected.", "G0"),
                _sol("Sn-e2", "Counter-evidence kept: the measured state alone does not stay in Φ_safe.",
                     "G0.state-only"),
                _sol("Sn-e3", "Closed loop with adversarial ADS stand-ins (pulsing, surging, ramming, tailgating).",
                     artifact="closed_loop"),
            )),
        )),
    )),
))


def _walk(node: Node, depth: int = 0) -> list[tuple[int, Node]]:
    out = [(depth, node)]
    for c in node.children:
        out += _walk(c, depth + 1)
    return out


def _evidence(node: Node, status: Mapping[str, str] | None) -> str:
    parts = []
    for cid in node.claims:
        parts.append(f"`{cid}`" + (f" **{status.get(cid, 'not run')}**" if status is not None else ""))
    if node.artifact:
        parts.append(f"`{node.artifact}`" + (f" **{status.get(node.artifact, 'not run')}**"
                                            if status is not None else ""))
    return (" — evidence: " + ", ".join(parts)) if parts else ""


def markdown(status: Mapping[str, str] | None = None) -> str:
    """The goal structure as nested Markdown lists, then assumptions and limitations."""
    lines = ["# Safety case (GSN view)", "",
             "Generated from `argus_kernel/evidence/safety_case.py` (the evidence report renders the same "
             "structure with each evidence node's status from the run). Node kinds: Goal, Strategy, Solution "
             "(evidence), Context, Assumption.", ""]
    for depth, node in _walk(ROOT):
        lines.append(f"{'  ' * depth}- **{node.id}** ({node.kind}): {node.text}{_evidence(node, status)}")
    lines += ["", "## Assumptions", ""]
    lines += [f"- **{aid}**: {text}" for aid, text in ASSUMPTIONS]
    lines += ["", "## Limitations (what the kernel does not cover)", ""]
    lines += [f"- {text}" for text in LIMITATIONS]
    return "\n".join(lines) + "\n"


_COLOURS = {"Goal": "#dbeafe", "Strategy": "#fef3c7", "Solution": "#dcfce7", "Context": "#f3f4f6",
            "Assumption": "#fce7f3"}
_STATUS_COLOURS = {"PROVED": "#15803d", "EVIDENCED": "#1d4ed8", "REFUTED": "#b91c1c", "UNKNOWN": "#b45309",
                   "not run": "#6b7280", "OK": "#15803d", "FAILED": "#b91c1c"}


def _html_node(node: Node, status: Mapping[str, str], expected: Mapping[str, str]) -> str:
    ev = []
    for cid in (*node.claims, *((node.artifact,) if node.artifact else ())):
        st = status.get(cid, "not run")
        exp = expected.get(cid)
        note = "" if exp is None else (f" (expected {exp})" if exp != st else
                                         (" (as expected: a kept refutation)" if st == "REFUTED" else ""))
        ev.append(f'<span class="ev" style="color:{_STATUS_COLOURS.get(st, "#111")}">{_html.escape(cid)}: '
                  f"{_html.escape(st)}{_html.escape(note)}</span>")
    kids = "".join(_html_node(c, status, expected) for c in node.children)
    return (f'<div class="gsn" style="background:{_COLOURS.get(node.kind, "#fff")}"><b>{_html.escape(node.id)}'
            f"</b> <i>{_html.escape(node.kind)}</i>: {_html.escape(node.text)} {' '.join(ev)}"
            f"{'<div class=kids>' + kids + '</div>' if kids else ''}</div>")


def html(status: Mapping[str, str], expected: Mapping[str, str] | None = None) -> str:
    """The goal structure as nested boxes, with statuses, then assumptions and limitations."""
    body = _html_node(ROOT, status, expected or {})
    assumptions = "".join(f"<li><b>{a}</b>: {_html.escape(t)}</li>" for a, t in ASSUMPTIONS)
    limits = "".join(f"<li>{_html.escape(t)}</li>" for t in LIMITATIONS)
    return (f"{body}<h3>Assumptions</h3><ul>{assumptions}</ul>"
            f"<h3>Limitations (what the kernel does not cover)</h3><ul>{limits}</ul>")
