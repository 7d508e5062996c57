"""Benchmark figures: the Pareto plot and the per-scenario time histories (matplotlib, Agg)."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from loco_env.params import WearParams


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _colours(names: list[str]) -> dict[str, Any]:
    plt = _plt()
    cmap = plt.get_cmap("tab10" if len(names) <= 10 else "tab20")
    return {n: cmap(i % cmap.N) for i, n in enumerate(names)}


PARETO_FORCE_GAIN = 1.05   # goal: 5 % more force than wear_pi at wear_pi's mass loss
PARETO_WEAR_SHARE = 0.5    # goal: half pi_creep's mass loss at pi_creep's force


def pareto_goals(rows: list[dict[str, Any]], scenario: str) -> list[tuple[tuple[float, float], str]]:
    """The two Pareto targets of a scenario panel ((mass loss g, force kN), label): wear_pi's
    mass loss with 5 % more force, and pi_creep's force with half its mass loss."""
    by = {r["policy"]: r for r in rows if r["scenario"] == scenario}
    out = []
    if "wear_pi" in by:
        w = by["wear_pi"]
        out.append(((max(w["mass_loss_g"], 1e-6), PARETO_FORCE_GAIN * w["mean_force_kN"]), "goal: wear_pi wear, +5 % force"))
    if "pi_creep" in by:
        p = by["pi_creep"]
        out.append(((max(PARETO_WEAR_SHARE * p["mass_loss_g"], 1e-6), p["mean_force_kN"]), "goal: pi_creep force, ½ wear"))
    return out


def pareto_figure(rows: list[dict[str, Any]], path: Path) -> None:
    """Mean tractive force (kN) against cumulative mass loss (g, log scale), one point per
    policy with its episode spread as error bars, one panel per scenario."""
    plt = _plt()
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    col = _colours(policies)
    ncol = min(3, len(scenarios))
    nrow = int(np.ceil(len(scenarios) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 4.2 * nrow), squeeze=False)
    for ax, sc in zip(axes.flat, scenarios):
        for r in (r for r in rows if r["scenario"] == sc):
            x = max(r["mass_loss_g"], 1e-6)
            lo = min(r["mass_loss_g_std"], 0.9 * x)  # keep the lower bar positive on the log axis
            ax.errorbar(x, r["mean_force_kN"], xerr=[[lo], [r["mass_loss_g_std"]]],
                        yerr=r["mean_force_kN_std"], fmt="o", color=col[r["policy"]], label=r["policy"], ms=6)
        for (x, y), label in pareto_goals(rows, sc):  # issue 13's Pareto goals, as points to reach
            ax.plot(x, y, marker="*", ms=12, mfc="none", mec="k", ls="none", label=label)
        ax.set_xscale("log")
        ax.set_title(sc, fontsize=10)
        ax.set_xlabel("cumulative mass loss, all wheels (g)")
        ax.set_ylabel("mean total tractive force (kN)")
        ax.grid(alpha=0.3, which="both")
    for ax in list(axes.flat)[len(scenarios):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(policies), 6), fontsize=8)
    fig.suptitle("Traction against rail wear: up and to the left is better")
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def history_figure(hist: dict[str, dict[str, np.ndarray]], scenario: str, path: Path) -> None:
    """Axle-1 creep, tractive force and P/A against time, total force against speed (first
    episode of every policy), as the thesis' Fig. 58–63."""
    plt = _plt()
    col = _colours(list(hist))
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5))
    for name, h in hist.items():
        kw = {"color": col[name], "lw": 1.0, "label": name}
        axes[0, 0].plot(h["time"], h["creep1"], **kw)
        axes[0, 1].plot(h["time"], h["force1"] / 1e3, **kw)
        axes[1, 0].plot(h["time"], h["pd1"], **kw)
        axes[1, 1].plot(h["speed"] * 3.6, h["total_force"] / 1e3, **kw)
    axes[0, 0].set(xlabel="time (s)", ylabel="axle-1 creep (-)", yscale="symlog")
    axes[0, 0].set_yscale("symlog", linthresh=0.01)
    axes[0, 1].set(xlabel="time (s)", ylabel="axle-1 tractive force (kN)")
    axes[1, 0].set(xlabel="time (s)", ylabel="axle-1 P/A (W/mm²)")
    axes[1, 0].set_yscale("symlog", linthresh=10.0)
    axes[1, 0].axhline(WearParams().type3_power_density, color="k", ls=":", lw=0.8)
    axes[1, 1].set(xlabel="speed (km/h)", ylabel="total tractive force (kN)")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    axes[0, 1].legend(fontsize=7, ncol=2)
    fig.suptitle(f"{scenario}: first benchmark episode")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def scores_figure(aggregates: list[dict[str, Any]], profiles: dict[str, tuple[np.ndarray, np.ndarray]],
                  taus: np.ndarray, path: Path, title: str = "") -> None:
    """Left: IQM normalized score with its 95 % bootstrap CI per policy (agents.scores); right: the
    performance profiles (fraction of runs with score > τ, shaded CI), as rliable draws them."""
    plt = _plt()
    names = [a["policy"] for a in aggregates]
    col = _colours(names)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 0.35 * len(names) + 2.5), gridspec_kw={"width_ratios": [1, 1.2]})
    for i, a in enumerate(aggregates[::-1]):
        ax.errorbar(a["iqm"], i, xerr=[[a["iqm"] - a["ci_low"]], [a["ci_high"] - a["iqm"]]], fmt="o",
                    color=col[a["policy"]], capsize=3)
    ax.set_yticks(range(len(names)), names[::-1], fontsize=8)
    ax.axvline(0.0, color="0.6", lw=0.8, ls=":")
    ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("IQM normalized score (0: pi_creep_thesis, 1: best known)")
    ax.grid(alpha=0.3)
    for n, (prof, ci) in profiles.items():
        bx.plot(taus, prof, color=col.get(n, "k"), label=n, lw=1.2)
        bx.fill_between(taus, ci[0], ci[1], color=col.get(n, "k"), alpha=0.15)
    bx.set_xlabel("normalized score τ")
    bx.set_ylabel("fraction of runs with score > τ")
    bx.legend(fontsize=7, ncol=2)
    bx.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
