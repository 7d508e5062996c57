"""Validation case 3. Acceleration test (Table 7)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from loco_env.track import FrictionMap
from .common import GT46MAC_EFFORT, GT46MAC_POWER, KMH, NOT_PRINTED, START_KMH, Case, Claim, _fig, gt46mac_params

NOTCH_SCHEDULE = ((0.0, 1), (4.0, 2), (8.0, 3))  # (time s, notch): thesis silent; raised every 4 s


def single_axle_acceleration(interval: float, seconds: float) -> tuple[dict[float, float], object]:
    """Times to 10/20/30 km/h of the 1/6 model, notch 1 → 2 → 3 every ``interval`` s."""
    from loco_env.physics.reference.single_axle import simulate_single_axle
    def notch(t: float) -> int:
        return min(3, 1 + int(t // interval))
    r = simulate_single_axle(gt46mac_params(), FrictionMap.uniform("dry_tian"), START_KMH * KMH, notch, seconds)
    times = {v: float(r.time[np.argmax(r.speed >= v * KMH)]) for v in (10.0, 20.0, 30.0) if r.speed.max() >= v * KMH}
    return times, r


def case_acceleration(out: Path, quick: bool) -> Case:
    thesis_data = {10.0: 6.52, 20.0: 11.54, 30.0: 17.54}
    thesis_model = {10.0: 6.96, 20.0: 12.08, 30.0: 18.0}
    interval = NOTCH_SCHEDULE[1][0]
    times, r = single_axle_acceleration(interval, 20.0)
    # the notch-up interval is not printed: which interval would reproduce 0 → 10 km/h?
    fits = {} if quick else {k: single_axle_acceleration(k, 8.0)[0].get(10.0, np.inf) for k in (1.0, 2.0, 3.0, 4.0, 6.0)}
    plt, path = _fig(out, "acceleration.png")
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(r.time, r.speed * 3.6, label="speed (km/h)")
    ax2 = ax.twinx()
    ax2.plot(r.time, r.force * 6 / 1e3, "tab:orange", label="axle force × 6 (kN)")
    ax.set(xlabel="time (s)", ylabel="speed (km/h)")
    ax2.set_ylabel("axle force × 6 (kN)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    rows = ["| speed range | [106] data (s) | thesis model (s) | ours, 1/6 model, GT46MAC (s) |", "|---|---|---|---|"]
    claims = []
    for v in (10.0, 20.0, 30.0):
        ours = times.get(v, float("nan"))
        rows.append(f"| 0→{v:.0f} km/h | {thesis_data[v]} | {thesis_model[v]} | {ours:.2f} |")
        ok = bool(np.isfinite(ours) and abs(ours - thesis_data[v]) / thesis_data[v] < 0.15)
        # the time rests on a notch schedule of ours: agreeing or not, it is not a reproduction
        claims.append(Claim(f"acceleration time 0→{v:.0f} km/h, notch 1→3, 1/6 model with GT46MAC data",
                            f"{thesis_data[v]} s data, {thesis_model[v]} s model (Table 7, §4.1.3)", f"{ours:.2f} s", ok,
                            f"ours is {abs(ours / thesis_data[v] - 1) * 100:.0f} % "
                            f"{'faster' if ours < thesis_data[v] else 'slower'} and rests on a notch schedule of ours (up "
                            f"every {interval:g} s): the thesis prints neither its notch timing nor the GT46MAC notch power "
                            "fractions", NOT_PRINTED))
    fit_txt = ("; 0 → 10 km/h with a notch-up every " + ", ".join(f"{k:g} s: {t:.2f} s" for k, t in fits.items())
               if fits else "")
    text = ("The thesis' own load case (§4.1.3, seed line 780): the simplified 1/6 model — one axle carrying "
            f"134 t / 6, no structural dynamics (`physics/reference/single_axle.py`) — with the GT46MAC traction data of Fig. 37a "
            f"({GT46MAC_EFFORT / 1e3:.0f} kN starting effort, {GT46MAC_POWER / 1e6:.1f} MW, our notch power fractions), from "
            f"{START_KMH} km/h on dry rail (Table 2 set). Notch schedule (thesis silent): "
            f"{', '.join(f'notch {n} from {t:g} s' for t, n in NOTCH_SCHEDULE)}{fit_txt}.\n\n"
            + "\n".join(rows) + "\n\n![Acceleration](validation/acceleration.png)\n")
    return Case("3. Acceleration test (Table 7)", claims, text)
