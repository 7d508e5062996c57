"""Drawing of the env: locomotive over the track with the friction under each axle,
per-axle creep and force bars, and short time histories (matplotlib, Agg for rgb_array)."""
from __future__ import annotations

from collections import deque

import numpy as np

CONDITION_COLOURS = {"dry": "#c8a165", "wet": "#4f8fd1", "fm": "#7bc47f", "oil": "#333333",
                     "dry_tian": "#d1b07a", "wet_tian": "#6fa7dc"}
LEAF_COLOUR = "#8b5a2b"
HISTORY_SECONDS = 5.0


def _colour(name: str) -> str:
    return CONDITION_COLOURS.get(name, LEAF_COLOUR)


class Renderer:
    """Keeps the last few seconds of history and draws one frame per call."""

    def __init__(self, mode: str, dt: float, width: int = 960, height: int = 600) -> None:
        import matplotlib
        if mode == "rgb_array":
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
        self.plt = plt
        self.mode = mode
        self.fig = plt.figure(figsize=(width / 100, height / 100), dpi=100)
        n = int(round(HISTORY_SECONDS / dt))
        self.t: deque[float] = deque(maxlen=n)
        self.creep: deque[np.ndarray] = deque(maxlen=n)
        self.force: deque[float] = deque(maxlen=n)
        if mode == "human":
            plt.ion()
            self.fig.show()

    def clear_history(self) -> None:
        self.t.clear(), self.creep.clear(), self.force.clear()

    def record(self, info: dict) -> None:
        self.t.append(float(info["time"]))
        self.creep.append(np.asarray(info["creep"]))
        self.force.append(float(info["total_tractive_force"]) / 1e3)

    def draw(self, info: dict, friction) -> np.ndarray | None:
        """One frame; ``friction``: the episode's FrictionMap."""
        fig = self.fig
        fig.clf()
        gs = fig.add_gridspec(2, 3, height_ratios=[1.0, 1.3])
        ax = fig.add_subplot(gs[0, :])
        x = np.asarray(info["axle_position"])
        lead = x[0]
        lo, hi = x[-1] - 4, lead + 4
        bounds = list(friction.positions[1:]) + [np.inf]
        # the strip along the track exists only for spatial maps (time/speed triggers switch every axle)
        spans = zip(friction.positions, bounds, friction.conditions) if friction.trigger == "position" else ()
        for start, stop, cond in spans:
            a, b = max(start, lo), min(stop, hi)
            if b > a:
                ax.add_patch(self.plt.Rectangle((a, -0.3), b - a, 0.2, color=_colour(cond.name)))
        for j, (xj, cond) in enumerate(zip(x, info["condition"])):
            ax.add_patch(self.plt.Rectangle((xj - 0.6, -0.1), 1.2, 0.1, color=_colour(cond)))
            ax.add_patch(self.plt.Circle((xj, 0.5), 0.5, fill=False, lw=2))
            ax.text(xj, 0.5, str(j + 1), ha="center", va="center")
        ax.add_patch(self.plt.Rectangle((x[-1] - 1.5, 1.1), lead - x[-1] + 3.0, 1.2, fill=False, lw=2))
        ax.set_xlim(lo, hi)
        ax.set_ylim(-0.5, 2.6)
        ax.set_aspect("equal")
        ax.set_yticks([])
        ax.set_xlabel("track position, m (strip: rail condition; dry tan, wet blue, FM green, oil black, "
                      "low μ0 brown)")
        ax.set_title(f"{info['scenario']}  t = {float(info['time']):.2f} s   V = {float(info['speed']) * 3.6:.2f} km/h"
                     f"   notch {int(info['notch'])}   under axles: {', '.join(dict.fromkeys(info['condition']))}")
        axc = fig.add_subplot(gs[1, 0])
        axc.bar(np.arange(1, 7), 100 * np.asarray(info["creep"]), color="tab:red")
        axc.set(xlabel="axle", ylabel="creep, %", ylim=(min(-1, 100 * min(info["creep"])),
                                                         max(10, 100 * max(info["creep"]))))
        axf = fig.add_subplot(gs[1, 1])
        axf.bar(np.arange(1, 7), np.asarray(info["tractive_force"]) / 1e3, color="tab:blue")
        axf.set(xlabel="axle", ylabel="force, kN", ylim=(0, 120))
        axh = fig.add_subplot(gs[1, 2])
        if self.t:
            t = np.array(self.t)
            axh.plot(t, 100 * np.array(self.creep)[:, 0], "r", label="creep axle 1, %")
            axh2 = axh.twinx()
            axh2.plot(t, np.array(self.force), "b", label="total force, kN")
            axh2.set_ylabel("total force, kN", color="b")
        axh.set(xlabel="time, s", ylabel="creep axle 1, %")
        fig.tight_layout()
        fig.canvas.draw()
        if self.mode == "human":
            self.plt.pause(0.001)
            return None
        return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        self.plt.close(self.fig)
