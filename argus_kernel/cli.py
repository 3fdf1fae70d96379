"""The `argus-kernel` command line (SPEC §1: verify | replay | bench | simulate | evidence).

This module is not on the runtime path: `verify` imports the verification code (z3, casadi) lazily.
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
import time
from collections.abc import Sequence
from typing import Any

from argus_kernel.benchmarks import BENCHMARKS  # the registry lives below the CLI and the evidence bundle

__all__ = ["BENCHMARKS", "main"]


def _progress(quiet: bool) -> Any:
    start = time.perf_counter()

    def show(message: str) -> None:
        if not quiet:
            print(f"[{time.perf_counter() - start:6.1f} s] {message}", file=sys.stderr, flush=True)

    return show


class CLIError(Exception):
    """A user mistake on the command line: reported as one line, exit code 2 (no traceback)."""


#: The extra that provides each optional third-party package a command needs (pyproject.toml).
_EXTRA_OF = {"z3": "verify", "cvc5": "verify", "casadi": "verify", "hypothesis": "verify",
             "matplotlib": "sim", "tqdm": "sim",
             "markdown": "evidence", "jsonschema": "evidence", "pytest": "evidence", "shapely": "test"}


def _missing_extra(err: ImportError, command: str) -> CLIError:
    top = (err.name or "").split(".")[0]
    extra = _EXTRA_OF.get(top)
    if extra is None:
        raise err
    return CLIError(f"{command} needs the '{extra}' extra ({top} is not installed): "
                    f"pip install 'argus-kernel[{extra}]'")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 1, got {value}")
    return value


def _verify(args: argparse.Namespace) -> int:
    try:
        from argus_kernel.proofs.registry import claim_selects, providers_for, run_all
    except ImportError as err:  # a lean install without the verification extra
        raise _missing_extra(err, "verify") from None

    only = None
    if args.claim:
        try:
            only = providers_for(args.claim)
        except ValueError as err:
            raise CLIError(str(err)) from None
    t0 = time.perf_counter()
    results = run_all(progress=_progress(args.quiet), only=only, recheck=not args.no_recheck)
    if args.claim:
        results = [r for r in results if any(claim_selects(sel, r.id) for sel in args.claim)]
        if not results:
            raise CLIError(f"no claim is named {' '.join(args.claim)}")
    total = time.perf_counter() - t0
    if args.json:
        print(json.dumps([r.to_json() for r in results], indent=2, ensure_ascii=False))
    else:
        rows: list[tuple[str, str, str, str, str]] = [
            ("claim", "status", "expected", "time", "statement / parameter bound")
        ]
        for res in results:
            rows.append((res.id, res.status, res.expected, f"{res.seconds:6.2f} s", res.statement))
            rows.append(("", "", "", "", f"bound: {res.bound}"))
            if args.assumptions:
                rows += [("", "", "", "", f"assumes: {a}") for a in res.assumptions]
            if "worst_step_ms" in res.measurements:
                m = res.measurements
                target = (f"; target {m['target_ms']:g} ms {'met' if m['target_met'] else 'EXCEEDED'} (a measurement, "
                          "not part of the status)") if "target_ms" in m else ""
                rows.append(("", "", "", "", f"measured on {m['machine']}: worst step {m['worst_step_ms']:.3f} ms "
                             f"= {m['frame_fraction']:.1%} of a frame{target}"))
        for row in rows:
            first, *rest = textwrap.wrap(row[4], 78) or [""]
            print(f"{row[0]:8} {row[1]:9} {row[2]:9} {row[3]:>9}  {first}")
            for line in rest:
                print(f"{'':8} {'':9} {'':9} {'':>9}    {line}")
        failed = [r.id for r in results if not r.holds]
        print(f"\n{len(results)} claims, {len(results) - len(failed)} with the expected outcome, "
              f"{len(failed)} without{': ' + ', '.join(failed) if failed else ''}; {total:.1f} s")
    return 0 if all(r.holds for r in results) else 1


def _bench(args: argparse.Namespace) -> int:
    import importlib

    names = list(BENCHMARKS) if args.component == "all" else [args.component]
    status = 0
    for name in names:
        module = importlib.import_module(f"argus_kernel.benchmarks.{name}")
        if args.profile:
            import cProfile
            import io
            import pstats

            profiler = cProfile.Profile()
            result = profiler.runcall(module.run)
            text = io.StringIO()
            pstats.Stats(profiler, stream=text).sort_stats("cumulative").print_stats(args.profile_top)
            print(f"profile of `bench {name}` (cProfile, sorted by cumulative time; its overhead inflates "
                  f"the times of small calls):\n{text.getvalue()}")
        else:
            result = module.run()
        print(json.dumps(result, indent=2) if args.json else module.report(result))
        if args.bound_ms is not None and "worst_step_ms" in result:
            over = result["worst_step_ms"] > args.bound_ms
            print(f"worst step {result['worst_step_ms']:.3f} ms {'>' if over else '≤'} the bound "
                  f"{args.bound_ms:g} ms: {'OVER the bound' if over else 'within the bound'}")
            status = 1 if over else status
    return status


def _replay(args: argparse.Namespace) -> int:
    from pathlib import Path

    from argus_kernel.replay import replay

    if not Path(args.log).is_file():
        raise CLIError(f"{args.log}: no such audit log")

    key = None
    if args.key_file:
        try:
            key = Path(args.key_file).read_bytes().strip()
        except OSError as err:
            raise CLIError(f"{args.key_file}: cannot read the key ({err.strerror})") from None
    result = replay(args.log, key=key)
    where = f" (line {result.line})" if result.line is not None else ""
    print(f"{'OK' if result.ok else 'FAIL'} [{result.outcome}]: {result.message}{where}")
    return 0 if result.ok else 1


def _simulate(args: argparse.Namespace) -> int:
    import shlex

    from argus_kernel.sim.ads import make_ads
    from argus_kernel.sim.scenario import ScenarioError, load_scenarios
    from argus_kernel.sim.simulate import simulate
    from argus_kernel.sim.tables import markdown

    for name in args.ads or ():
        try:
            make_ads(name, 0)
        except KeyError as err:
            raise CLIError(str(err.args[0])) from None
    try:
        if args.scenarios and not load_scenarios(args.scenarios):
            raise CLIError(f"no scenario found in {' '.join(args.scenarios)}")
    except ScenarioError as err:
        raise CLIError(str(err)) from None
    command = "argus-kernel simulate" + "".join(f" {shlex.quote(a)}" for a in args.argv)
    summary = simulate(args.scenarios, args.ads, args.perception, bare=not args.no_bare, ablation=args.ablation,
                       sweeps=args.sweep or (), out=args.out, jobs=args.jobs, seed=args.seed, plots=not args.no_plots,
                       quiet=args.quiet, command=command)
    if not args.quiet:
        print(markdown(summary))
        print(f"\nwritten to {args.out}/ (results.md, results.json, runs.jsonl, plots/)")
    return 0


def _evidence(args: argparse.Namespace) -> int:
    from pathlib import Path

    from argus_kernel.evidence.bundle import STEPS, EvidenceOptions, check_manifest, run_evidence

    if args.check:
        bad = check_manifest(args.check)
        for line in bad:
            print(line)
        print(f"{'OK' if not bad else 'FAIL'}: manifest of {args.check} "
              f"{'verifies' if not bad else f'has {len(bad)} mismatch(es)'}")
        return 0 if not bad else 1
    steps = tuple(s for s in STEPS if s in (args.only or STEPS))
    opts = EvidenceOptions(out=Path(args.out), full=args.full, steps=steps, providers=args.providers,
                           sim_scenarios=args.scenarios, jobs=args.jobs, quiet=args.quiet)
    code: int = run_evidence(opts)
    if not args.quiet:
        print(f"{'OK' if code == 0 else 'FAILED'}: {args.out}/report.html, evidence.json, manifest.json")
    return code


def build_parser() -> argparse.ArgumentParser:
    """The `argus-kernel` argument parser: one subcommand per job (evidence, verify, simulate, bench, replay, …)."""
    from argus_kernel.version import __version__

    parser = argparse.ArgumentParser(prog="argus-kernel", description=__doc__)
    parser.add_argument("--version", action="version", version=f"argus-kernel {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    v = sub.add_parser("verify", help="prove / check every formal claim (G0–G9, …) and print the results")
    v.add_argument("--json", action="store_true", help="print a JSON list of claim records")
    v.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    v.add_argument("--claim", nargs="+", metavar="ID",
                   help="run only these claims: ids (G9, F-c.envelope) or families (F-c); F-d also runs G1")
    v.add_argument("--assumptions", action="store_true",
                   help="also list every claim's assumptions and what it does not cover")
    v.add_argument("--no-recheck", action="store_true",
                   help="skip the independent re-check of every SMT query by cvc5 (docs/proofs.md)")
    v.set_defaults(func=_verify)
    r = sub.add_parser("replay", help="re-execute an audit log: sealed, unsealed, torn, tampered, wrong key or "
                       "wrong version (docs/kernel.md)")
    r.add_argument("log", help="the JSON Lines audit log written with ArgusKernel(audit_path=...)")
    r.add_argument("--key-file", help="the HMAC-SHA256 key of a keyed log (default: ARGUS_AUDIT_KEY / "
                   "ARGUS_AUDIT_KEY_FILE)")
    r.set_defaults(func=_replay)
    b = sub.add_parser("bench", help="run a shipped benchmark")
    b.add_argument("component", nargs="?", default="all", choices=["all", *BENCHMARKS],
                   help="which benchmark to run (default: all of them)")
    b.add_argument("--json", action="store_true", help="print the raw result as JSON")
    b.add_argument("--profile", action="store_true",
                   help="run the benchmark under cProfile and print where the time goes, before the report")
    b.add_argument("--profile-top", type=int, default=40, metavar="N",
                   help="how many functions the profile lists (default: 40)")
    b.add_argument("--bound-ms", type=float, default=None, metavar="MS",
                   help="judge the kernel bench's worst step against MS milliseconds: exit 1 over it (F-d's "
                   "target is 5; run it on the machine you deploy on, quiet)")
    b.set_defaults(func=_bench)
    s = sub.add_parser("simulate", help="closed-loop evaluation on the scenario library (paper RQ1, RQ3–RQ5)")
    s.add_argument("--scenarios", nargs="+", metavar="NAME|FILE|DIR",
                   help="built-in scenario names, scenario files or folders (default: the built-in library)")
    s.add_argument("--ads", nargs="+", metavar="NAME", help="ADS stand-ins (default: all; NAME+noisy adds noise)")
    s.add_argument("--perception", nargs="+", choices=["privileged", "perturbed"],
                   help="what the kernel sees (default: both)")
    s.add_argument("--no-bare", action="store_true", help="skip the bare-ADS runs")
    s.add_argument("--ablation", action="store_true", help="add the RQ4 ablation variants (perturbed perception)")
    s.add_argument("--sweep", nargs="+", choices=["buffers", "enlarge"], help="add the RQ5 parameter sweeps")
    s.add_argument("--out", default="argus-simulate", help="output folder (default: ./argus-simulate)")
    s.add_argument("--jobs", type=_positive_int, default=None, help="processes (default: one per core)")
    s.add_argument("--seed", type=int, default=0, help="base seed of the noise models")
    s.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    s.add_argument("--quiet", action="store_true", help="no progress bar and no table on stdout")
    s.set_defaults(func=_simulate)
    e = sub.add_parser("evidence", help="certification evidence: claims, tests, closed loop, benchmarks → a bundle")
    e.add_argument("--out", default="argus-evidence", help="output folder (default: ./argus-evidence)")
    e.add_argument("--full", action="store_true",
                   help="thorough hypothesis profile and the whole simulate default run instead of the subset")
    e.add_argument("--only", nargs="+", choices=["claims", "tests", "sim", "bench"],
                   help="run only these steps (a partial bundle: exits 1, the rest is reported as not run)")
    e.add_argument("--providers", nargs="+", metavar="TEXT",
                   help="only the claim providers whose name contains TEXT (e.g. 'gate', 'F-c')")
    e.add_argument("--scenarios", nargs="+", metavar="NAME", help="closed-loop subset (default: the case studies)")
    e.add_argument("--jobs", type=_positive_int, default=None, help="processes for the closed loop")
    e.add_argument("--check", metavar="DIR", help="verify the manifest hashes of a written bundle and exit")
    e.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    e.set_defaults(func=_evidence)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """The `argus-kernel` command: run the subcommand of ``argv`` (default: the process arguments) and return
    its exit code (0: success)."""
    raw = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(raw)
    args.argv = raw[1:]
    try:
        code: int = args.func(args)
    except ImportError as err:
        message = _missing_extra(err, f"argus-kernel {args.command}")  # re-raises what no extra provides
        print(f"argus-kernel {args.command}: error: {message}", file=sys.stderr)
        return 2
    except CLIError as err:
        print(f"argus-kernel {args.command}: error: {err}", file=sys.stderr)
        return 2
    return code


if __name__ == "__main__":
    raise SystemExit(main())
