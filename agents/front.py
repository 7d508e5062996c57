"""The force–wear front (issue 40): the reward's trade shown as a choice, not a single number.

    python -m agents.front                              # suite v2's headline families, 8 benchmark episodes each
    python -m agents.front --episodes 4 --family thesis part_throttle --output runs/front

The env's reward weighs traction against wear with one ``wear_weight`` (0.2 by default).  Along a
front the weight moves: the privileged ``oracle`` re-optimised for each ``--wear-weights`` value
(0 = ``oracle_force``, the force-maximising reference) and ``wear_pi_retuned`` with its thresholds
scaled by each ``--threshold-scales`` value (its own front: the classical controller's knob), with
the learned agents (``--agents``, default the shipped ones nothing supersedes, ``agents.current()``)
and ``pi_creep_thesis`` as single points
— trained or designed for the default weight.  Per family and over the families (mean of the family
means): tractive work ∫F dx (MJ) against the mass loss (g) and the frictional energy per metre.

Writes ``front.csv`` (one row per policy and family: the ``METRICS`` means over episodes) and
``front.png`` (one panel per family and one for the mean) to ``--output`` (default runs/front).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from loco_env.suite import suite_spec

WEAR_WEIGHTS = (0.0, 0.05, 0.1, 0.2, 0.4, 0.8)
THRESHOLD_SCALES = (0.35, 0.45, 0.554, 0.7, 0.85, 1.0)
FRONT_COLUMNS = ("work_MJ", "mean_force_kN", "mass_loss_g", "friction_energy_kJ_per_m", "mean_reward")


def front_policies(wear_weights, threshold_scales) -> dict[str, list[str]]:
    """The two fronts as policy specs (``benchmark_core.parse_baseline_spec``)."""
    return {"oracle": [f"oracle:wear_weight={w:g}" for w in wear_weights],
            "wear_pi_retuned": [f"wear_pi_retuned:threshold_scale={s:g}" for s in threshold_scales]}


def front_rows(episodes: list[dict]) -> list[dict]:
    """Per (family, policy) the mean of ``FRONT_COLUMNS`` over episodes, then per policy the mean
    over families (family "mean")."""
    rows = []
    for fam in dict.fromkeys(r["family"] for r in episodes):
        for pol in dict.fromkeys(r["policy"] for r in episodes):
            sel = [r for r in episodes if r["family"] == fam and r["policy"] == pol]
            if sel:
                rows.append({"family": fam, "policy": pol, "episodes": len(sel),
                             **{k: float(np.mean([r[k] for r in sel])) for k in FRONT_COLUMNS}})
    for pol in dict.fromkeys(r["policy"] for r in rows):
        sel = [r for r in rows if r["policy"] == pol]
        rows.append({"family": "mean", "policy": pol, "episodes": sum(r["episodes"] for r in sel),
                     **{k: float(np.mean([r[k] for r in sel])) for k in FRONT_COLUMNS}})
    return rows


def front_figure(rows: list[dict], fronts: dict[str, list[str]], path: Path) -> None:
    """Tractive work against mass loss: each front as a line through its points, labelled by its
    parameter; single policies as markers; one panel per family and one for the mean."""
    from .plots import _colours, _plt
    plt = _plt()
    fams = list(dict.fromkeys(r["family"] for r in rows))
    ncol = min(3, len(fams))
    nrow = int(np.ceil(len(fams) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 4.2 * nrow), squeeze=False)
    on_front = {p for specs in fronts.values() for p in specs}
    singles = [p for p in dict.fromkeys(r["policy"] for r in rows) if p not in on_front]
    col = _colours([*fronts, *singles])
    for ax, fam in zip(axes.flat, fams):
        by = {r["policy"]: r for r in rows if r["family"] == fam}
        for name, specs in fronts.items():
            pts = [by[s] for s in specs if s in by]
            ax.plot([p["mass_loss_g"] for p in pts], [p["work_MJ"] for p in pts], "-o", color=col[name],
                    label=f"{name} front ({specs[0].split(':')[1].split('=')[0]})", ms=4)
            for s, p in zip(specs, pts):
                ax.annotate(s.split("=")[1], (p["mass_loss_g"], p["work_MJ"]), fontsize=6, xytext=(2, 2),
                            textcoords="offset points")
        for pol in singles:
            if pol in by:
                ax.plot(by[pol]["mass_loss_g"], by[pol]["work_MJ"], "s", color=col[pol], label=pol, ms=6)
        ax.set_title(fam if fam != "mean" else "mean over the families")
        ax.set_xlabel("mass loss (g)")
        ax.set_ylabel("tractive work ∫F dx (MJ)")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(fams):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    spec = suite_spec("v2")
    ap.add_argument("--family", nargs="+", default=list(spec.group("headline")), choices=spec.names)
    ap.add_argument("--episodes", type=int, default=8, help="benchmark episodes per family")
    ap.add_argument("--wear-weights", type=float, nargs="+", default=list(WEAR_WEIGHTS))
    ap.add_argument("--threshold-scales", type=float, nargs="+", default=list(THRESHOLD_SCALES))
    ap.add_argument("--agents", nargs="*", default=None, help="learned agents shown as points (default: shipped)")
    ap.add_argument("--seconds", type=float, default=None, help="episode length (default each family's)")
    ap.add_argument("--output", type=Path, default=Path("runs/front"))
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    import agents
    from loco_env.versions import version_kwargs

    from .benchmark_core import write_csv
    from .benchmark_v2 import TUNING
    from .family_benchmark import run_families
    agents.limit_torch_threads(agents.INFERENCE_TORCH_THREADS)
    fronts = front_policies(args.wear_weights, args.threshold_scales)
    policies = [p for specs in fronts.values() for p in specs] + ["pi_creep_thesis"] + \
        (args.agents if args.agents is not None else agents.current())
    fams = [f for f in spec.families if f.name in args.family]
    res = run_families(policies, fams, args.episodes, version_kwargs(spec.env_id), "benchmark",
                       progress=not args.no_progress, tuning=TUNING, desc="front", seconds=args.seconds,
                       one_batch=True)
    rows = front_rows(res.episodes)
    args.output.mkdir(parents=True, exist_ok=True)
    write_csv(args.output / "front.csv", rows)
    front_figure(rows, fronts, args.output / "front.png")
    print(f"wrote {args.output}/front.csv, front.png ({res.wall_s:.0f} s)")
    return rows


if __name__ == "__main__":
    main()
