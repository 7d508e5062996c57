"""Validation against the thesis, claim by claim: regenerates docs/validation.md and its figures.

    python -m tools.validation             # full (≈ 6 min) -> docs/validation.md, docs/validation/**.png
    python -m tools.validation --quick     # CI size: shorter runs, fewer thresholds, same claims

Every case runs on each env version (default LocoTraction-v1 and -v0: their parameter sets differ) and
the report puts the verdicts side by side.

Controller cases run the env at the thesis' timing (1 ms control period, exact
measurements), as the thesis simulated its controllers (docs/model.md interpretation 25).
Each case returns claims (claim, thesis value, ours, agrees?, why not) and a section of the
report; ``agrees`` is decided by the stated tolerance, never edited by hand.

One module per case (``polach.py`` … ``drives.py``), what they share in ``common.py``.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Callable

from .acceleration import case_acceleration
from loco_env.versions import FIRST, BENCHMARK_ENV_ID, VERSIONS
from .common import (BY_CONSTRUCTION, DERIVED, DISAGREES, KINDS, MODEL_DEFECT, NOT_PRINTED,  # noqa: F401 (the API)
                     REPRODUCED, THESIS_INCONSISTENCY, Case, Claim, under)
from .drives import case_drives
from .envelopes import case_envelopes
from .modes import case_modes
from .oil_transients import case_oil_transients
from .oscillations import case_oscillations
from .pi_fuzzy import case_pi_fuzzy
from .polach import case_polach
from .response import case_response
from .smc import case_smc
from .threshold_sweep import case_threshold_sweep
from .wear import case_wear

__all__ = ["CASES", "Case", "Claim", "counts", "main", "report", "run_cases"]

CASES: tuple[Callable[[Path, bool], Case], ...] = (case_polach, case_envelopes, case_acceleration, case_modes,
                                                   case_pi_fuzzy, case_smc, case_threshold_sweep, case_wear,
                                                   case_oscillations, case_oil_transients, case_drives, case_response)


def counts(cases: list[Case]) -> str:
    """One version's tally: how many claims that could have failed are reproduced, and every class."""
    claims = [c for case in cases for c in case.claims]
    n = {k: sum(c.kind == k for c in claims) for k in KINDS}
    could_fail = len(claims) - n[BY_CONSTRUCTION] - n[DERIVED]
    return (f"{n[REPRODUCED]} of {could_fail} claims that could have failed are reproduced ({sum(c.agrees for c in claims)} "
            f"of {len(claims)} agree; {n[BY_CONSTRUCTION]} hold by construction, {n[DERIVED]} are derived from another "
            "row). Classes: " + ", ".join(f"{k} {v}" for k, v in n.items()) + ".")


def _verdict(c: Claim | None) -> tuple[str, str, str]:
    if c is None:
        return "—", "—", ""
    return c.ours, f"{'yes' if c.agrees else '**no**'}, {c.kind}", c.why


def report(runs: dict[str, list[Case]], header: str) -> str:
    """docs/validation.md: every claim under each env version side by side, the counts of each, then each
    case's text per version (the latest first)."""
    ids = list(runs)
    lines = ["# Validation against the thesis", "", header, "",
             "| # | claim | thesis (section/figure) | " + " | ".join(f"{v}: ours | {v}: agrees, class" for v in ids)
             + " | " + " | ".join(f"why ({v})" for v in ids) + " |",
             "|---|---|---|" + "---|---|" * len(ids) + "---|" * len(ids)]
    latest = runs[ids[0]]
    for k, case in enumerate(latest):
        num = case.title.split(".")[0]
        by_version = [{c.claim: c for c in runs[v][k].claims} for v in ids]
        names = list(dict.fromkeys([c.claim for v in ids for c in runs[v][k].claims]))
        for name in names:
            cells = [_verdict(d.get(name)) for d in by_version]
            thesis = next(d[name].thesis for d in by_version if name in d)
            lines.append(f"| {num} | {name} | {thesis} | " + " | ".join(f"{o} | {v}" for o, v, _ in cells)
                         + " | " + " | ".join(w for _, _, w in cells) + " |")
    desc = {v: f" ({dict(VERSIONS[v]) or 'Table 1'})" if v in VERSIONS else "" for v in ids}
    lines += [""] + [f"- **{v}**{desc[v]}: {counts(runs[v])}" for v in ids] + [""]
    for v in ids:
        lines += [f"# Cases on {v}", ""]
        for case in runs[v]:
            text = case.text if v == ids[0] else case.text.replace("](validation/", f"](validation/{v}/")
            lines += [f"## {case.title} ({v})", "", text]
    return "\n".join(lines) + "\n"


def run_cases(env_id: str, fig_dir: Path, quick: bool) -> list[Case]:
    """Every case on env version ``env_id``, figures into ``fig_dir``."""
    fig_dir.mkdir(parents=True, exist_ok=True)
    cases = []
    with under(env_id):
        for fn in CASES:
            t1 = time.perf_counter()
            cases.append(fn(fig_dir, quick))
            print(f"{env_id} {cases[-1].title}: {time.perf_counter() - t1:.1f} s", flush=True)
    return cases


def main(argv: list[str] | None = None) -> dict[str, list[Case]]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--quick", action="store_true", help="CI size: shorter runs, fewer thresholds")
    ap.add_argument("--versions", nargs="*", default=[BENCHMARK_ENV_ID, FIRST], help=f"env versions (default {BENCHMARK_ENV_ID} {FIRST}; "
                                                                            "the first gets the main figures)")
    ap.add_argument("--output", default=None, help="report file (default docs/validation.md; quick: "
                                                    "runs/validation_quick/validation.md)")
    argv = sys.argv[1:] if argv is None else list(argv)
    args = ap.parse_args(argv)
    out_md = Path(args.output or ("runs/validation_quick/validation.md" if args.quick else "docs/validation.md"))
    t0 = time.perf_counter()
    runs = {v: run_cases(v, out_md.parent / "validation" / ("" if k == 0 else v), args.quick)
            for k, v in enumerate(args.versions)}
    import platform
    header = (f"Generated by `python -m tools.validation{' ' + ' '.join(argv) if argv else ''}` on "
              f"{platform.machine()}, {time.strftime('%Y-%m-%d', time.gmtime())}, in {time.perf_counter() - t0:.0f} s. "
              f"Each claim under {' and '.join(runs)} (`loco_env/versions.py`; the parameter sets: "
              "[parameter_sets.md](parameter_sets.md)). "
              "Controller cases: 1 ms control period, exact measurements. A claim agrees when ours lies within the "
              "tolerance coded next to it in `tools/validation/`: at most ±15 % relative for times, ratios and "
              "frequencies; ±3 points for force changes and adhesion losses; ±10 points for creep changes and "
              "mass-loss ratios; the stated side of a limit (60 N/mm², 2 % creep). Every claim that is not reproduced "
              "carries its class and its own reason.")
    out_md.write_text(report(runs, header))
    print(f"wrote {out_md}")
    return runs
