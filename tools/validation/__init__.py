"""Validation against the thesis, claim by claim: regenerates docs/validation.md and its figures.

    python -m tools.validation             # full (≈ 6 min) -> docs/validation.md, docs/validation/**.png
    python -m tools.validation --quick     # CI size: shorter runs, fewer thresholds, same claims

Every case runs on each env version (default LocoTraction-v1 and -v0: their parameter sets differ), and
the cases about Paper F's model (4, 9, 12) also on Paper F's own parameters, the ``paper_f`` set
(``--parameter-sets``); the report puts the verdicts side by side.

Controller cases run the env at the thesis' timing (1 ms control period, exact
measurements), as the thesis simulated its controllers (docs/model.md interpretation 25).
Each case returns claims (claim, thesis value with its seed line, ours, agrees?, why not, tolerance and
why that tolerance) and a section of the report; ``agrees`` is decided by the stated tolerance, never
edited by hand.

One module per case (``polach.py`` … ``drives.py``), what they share in ``common.py``.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Callable

from .acceleration import case_acceleration
from loco_env.versions import BENCHMARK_ENV_ID, FIRST, LATEST, VERSIONS
from .common import (BY_CONSTRUCTION, DERIVED, DISAGREES, KINDS, MODEL_DEFECT, NOT_A_TEST, NOT_PRINTED,  # noqa: F401
                     OTHER_MODEL, PAPER_F_SET, REPRODUCED, THESIS_INCONSISTENCY, Case, Claim, under)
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


SET_CASES: tuple[Callable[[Path, bool], Case], ...] = (case_modes, case_oscillations, case_response)
"""The cases about Paper F's model, run also on its own parameter set (``--parameter-sets``, default ``paper_f``)."""


def counts(cases: list[Case]) -> str:
    """One run's tally: how many claims could have failed (all but those that hold by construction, are derived
    from another row or compare the set with another model's result), how many of them did not fail, how many of
    those are reproductions, and every class."""
    claims = [c for case in cases for c in case.claims]
    n = {k: sum(c.kind == k for c in claims) for k in KINDS}
    tests = [c for c in claims if c.kind not in NOT_A_TEST]
    held = sum(c.agrees for c in tests)
    return (f"{n[REPRODUCED]} of {len(tests)} claims that could have failed are reproduced; {held} of the {len(tests)} "
            f"did not fail ({held - n[REPRODUCED]} of those agree on inputs of ours the thesis does not print, so are no "
            f"reproduction); {len(claims) - len(tests)} could not fail ({n[BY_CONSTRUCTION]} hold by construction, "
            f"{n[DERIVED]} are derived from another row, {n[OTHER_MODEL]} compare the set with another model's result); "
            f"{sum(c.agrees for c in claims)} of {len(claims)} agree. Classes: "
            + ", ".join(f"{k} {v}" for k, v in n.items()) + ".")


def _verdict(c: Claim | None) -> tuple[str, str, str]:
    if c is None:
        return "—", "—", ""
    return c.ours, f"{'yes' if c.agrees else '**no**'}, {c.kind}", c.why


def _number(case: Case) -> str:
    return case.title.split(".")[0]


def report(runs: dict[str, list[Case]], header: str) -> str:
    """docs/validation.md: every claim under each run (env version or parameter set) side by side with its tolerance,
    the counts of each, then each case's text per run (the first run first).  A run may hold a subset of the cases
    (a parameter-set run: ``SET_CASES``); its cells elsewhere are "—"."""
    ids = list(runs)
    lines = ["# Validation against the thesis", "", header, "",
             "| # | claim | thesis (section/figure, seed line) | tolerance (why) | "
             + " | ".join(f"{v}: ours | {v}: agrees, class" for v in ids) + " | " + " | ".join(f"why ({v})" for v in ids)
             + " |", "|---|---|---|---|" + "---|---|" * len(ids) + "---|" * len(ids)]
    by_number = {v: {_number(case): case for case in runs[v]} for v in ids}
    for case in runs[ids[0]]:
        num = _number(case)
        by_version = [{c.claim: c for c in by_number[v][num].claims} if num in by_number[v] else {} for v in ids]
        names = list(dict.fromkeys([name for d in by_version for name in d]))
        for name in names:
            cells = [_verdict(d.get(name)) for d in by_version]
            first = next(d[name] for d in by_version if name in d)
            tol = next((d[name].tolerance for d in by_version if name in d and d[name].tolerance), "")
            lines.append(f"| {num} | {name} | {first.thesis} | {tol} | " + " | ".join(f"{o} | {v}" for o, v, _ in cells)
                         + " | " + " | ".join(w for _, _, w in cells) + " |")
    desc = {v: f" ({dict(VERSIONS[v]) or 'Table 1'})" if v in VERSIONS else f" (cases {', '.join(map(_number, runs[v]))} "
            "only)" for v in ids}
    lines += [""] + [f"- **{v}**{desc[v]}: {counts(runs[v])}" for v in ids] + [""]
    for v in ids:
        lines += [f"# Cases on {v}", ""]
        for case in runs[v]:
            text = case.text if v == ids[0] else case.text.replace("](validation/", f"](validation/{v}/")
            lines += [f"## {case.title} ({v})", "", text]
    return "\n".join(lines) + "\n"


def run_cases(env_id: str, fig_dir: Path, quick: bool, parameter_set: str | None = None,
              cases: tuple[Callable[[Path, bool], Case], ...] = CASES) -> list[Case]:
    """The ``cases`` on env version ``env_id`` (with the locomotive ``parameter_set`` instead of its own, if given),
    figures into ``fig_dir``."""
    fig_dir.mkdir(parents=True, exist_ok=True)
    done = []
    with under(env_id, parameter_set):
        for fn in cases:
            t1 = time.perf_counter()
            done.append(fn(fig_dir, quick))
            print(f"{parameter_set or env_id} {done[-1].title}: {time.perf_counter() - t1:.1f} s", flush=True)
    return done


def main(argv: list[str] | None = None) -> dict[str, list[Case]]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--quick", action="store_true", help="CI size: shorter runs, fewer thresholds")
    default_versions = list(dict.fromkeys([BENCHMARK_ENV_ID, LATEST, FIRST]))
    ap.add_argument("--versions", nargs="*", default=default_versions,
                    help=f"env versions (default {' '.join(default_versions)}: the benchmark's, the newest, the first; "
                         "the first gets the main figures)")
    ap.add_argument("--output", default=None, help="report file (default docs/validation.md; quick: "
                                                    "runs/validation_quick/validation.md)")
    ap.add_argument("--parameter-sets", nargs="*", default=[PAPER_F_SET], help="parameter sets on which cases "
                    f"{', '.join(fn.__name__ for fn in SET_CASES)} also run (default {PAPER_F_SET}: Paper F's Table 3)")
    argv = sys.argv[1:] if argv is None else list(argv)
    args = ap.parse_args(argv)
    out_md = Path(args.output or ("runs/validation_quick/validation.md" if args.quick else "docs/validation.md"))
    t0 = time.perf_counter()
    runs = {v: run_cases(v, out_md.parent / "validation" / ("" if k == 0 else v), args.quick)
            for k, v in enumerate(args.versions)}
    # a parameter set runs on the first version's numerics (v0: implicit Euler, 0.5 ms) with its locomotive
    runs.update({ps: run_cases(FIRST, out_md.parent / "validation" / ps, args.quick, ps, SET_CASES)
                 for ps in args.parameter_sets})
    import platform
    header = (f"Generated by `python -m tools.validation{' ' + ' '.join(argv) if argv else ''}` on "
              f"{platform.machine()}, {time.strftime('%Y-%m-%d', time.gmtime())}, in {time.perf_counter() - t0:.0f} s. "
              f"Each claim under {' and '.join(args.versions)} (`loco_env/versions.py`), and cases "
              f"{', '.join(_number(c) for c in runs[args.parameter_sets[0]]) if args.parameter_sets else '—'} also under "
              f"the {', '.join(args.parameter_sets) or 'no'} parameter set (Paper F's Table 3 as printed, which is Table 1 "
              "field for field; the sets and the two models the thesis runs: [parameter_sets.md](parameter_sets.md)). "
              "Controller cases: 1 ms control period, exact measurements. A claim agrees when ours lies within the "
              "tolerance coded next to it in `tools/validation/` and printed in its row with why it is that wide; a "
              "reproduced claim names the printed value with its seed line. A claim whose agreement could not have "
              "failed is classed so (by construction, derived from another row, or another model's result: a Paper F "
              "claim on a set that is not Paper F's Table 3) and is not counted as a reproduction. Every claim that is "
              "not reproduced carries its class and its own reason.")
    out_md.write_text(report(runs, header))
    print(f"wrote {out_md}")
    return runs
