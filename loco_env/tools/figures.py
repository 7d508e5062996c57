"""Regenerate the figures of docs/model.md:  python -m loco_env.tools.figures [--out docs/figures]."""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..params import DriveParams, LocomotiveParams
from ..physics.contact import adhesion_coefficient
from ..physics.drive import tractive_envelope_numpy


def envelope_figure(path: Path) -> None:
    import matplotlib.pyplot as plt
    d = DriveParams()
    v = np.linspace(0, 130, 1301) / 3.6
    fig, ax = plt.subplots(figsize=(8, 5))
    for n in range(1, 9):
        ax.plot(v * 3.6, tractive_envelope_numpy(v, n, d) / 1e3, color=plt.cm.viridis(n / 8), label=f"notch {n}")
    for n in (-8, -4):
        ax.plot(v * 3.6, tractive_envelope_numpy(v, n, d) / 1e3, "--", color="tab:red", label=f"dyn. brake {n}")
    # rail-data §5 anchors for the GT46C-ACe: starting effort, continuous effort, 3.2 MW hyperbola
    ax.axhline(600, color="k", lw=0.6, ls=":")
    ax.text(60, 610, "600 kN starting (GT46C-ACe)", fontsize=8)
    ax.axhline(520, color="k", lw=0.6, ls=":")
    ax.text(60, 530, "520 kN continuous (speed not published)", fontsize=8)
    vv = np.linspace(15, 130, 100) / 3.6
    ax.plot(vv * 3.6, 3.2e6 / vv / 1e3, "k:", lw=1, label="3.2 MW / v")
    ax.axhline(-270, color="tab:red", lw=0.6, ls=":")
    ax.text(60, -260, "270 kN dynamic brake (GT46MAC)", fontsize=8)
    ax.set_xlabel("speed, km/h")
    ax.set_ylabel("tractive effort, kN")
    ax.set_ylim(-320, 700)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


ADHESION_CONDITIONS = ("dry", "wet", "dry_tian", "wet_tian", "fm", "oil")
ADHESION_SPEEDS_KMH = (10.0, 50.0, 120.0)


def adhesion_figure(path: Path, creep: np.ndarray | None = None, log_creep: bool = False,
                    dpi: int = 110) -> dict[tuple[str, float], tuple[float, float]]:
    """Polach curves F/Q(creep) at the static wheel load for every preset at 10, 50 and 120 km/h,
    peaks marked; returns {(condition, km/h): (peak creep, peak F/Q)} on the ``creep`` grid."""
    import matplotlib.pyplot as plt
    s = np.linspace(0, 0.3, 601) if creep is None else np.asarray(creep)
    q = LocomotiveParams().weight / 12
    peaks = {}
    fig, axs = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    for ax, v in zip(axs, ADHESION_SPEEDS_KMH):
        for name in ADHESION_CONDITIONS:
            mu = adhesion_coefficient(s, v / 3.6, q, name)
            (line,) = ax.plot(s * 100, mu, label=name)
            i = int(np.argmax(mu))
            peaks[name, v] = (float(s[i]), float(mu[i]))
            ax.plot(s[i] * 100, mu[i], "v", color=line.get_color())
        ax.set_title(f"{v:.0f} km/h")
        ax.set_xlabel("creep (%)")
        if log_creep:
            ax.set_xscale("log")
        ax.grid(alpha=0.3)
    axs[0].set_ylabel("adhesion coefficient F/Q")
    axs[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return peaks


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="docs/figures")
    out = Path(ap.parse_args(argv).out)
    out.mkdir(parents=True, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    envelope_figure(out / "notch_envelope.png")
    adhesion_figure(out / "adhesion_curves.png")
    print(f"wrote {out}/notch_envelope.png, {out}/adhesion_curves.png")


if __name__ == "__main__":
    main()
