"""The detailed drives measured: sizing, step responses, steady torque on the notch curves,
switching ripple, energy balance and speed -> docs/drives.md (+ docs/drives/*.png).

    python -m loco_env.tools.drive_report                 # -> docs/drives.md
    python -m loco_env.tools.drive_report --output -      # print only

Every figure comes from the motor kernel (``loco_env.physics.motors``) on a test bench (one motor
at a fixed shaft speed) or from the env; speeds are wall-clock after warm-up on this machine.
"""
from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from ..params import DRIVE_KINDS, DriveParams, ModelParams
from ..physics import motors as M
from ..physics.drive import tractive_envelope_numpy
from ..physics.reference.motors import induction_steady_torque

ELECTRIC = DRIVE_KINDS[1:]
KMH = 1 / 3.6
SIZING_SPEEDS_KMH = (1, 18, 40, 60, 80, 100, 115, 125)
STEP_SPEEDS_KMH = (10.0, 60.0)
STEADY_SPEEDS_KMH = (3.0, 15.0, 30.0, 55.0, 90.0, 120.0)


def envelope_motor_torque(v: float, notch: int, p: ModelParams) -> float:
    """The notch envelope at speed v (m/s) as one motor's shaft torque, N·m."""
    return float(tractive_envelope_numpy(v, notch, p.drive)) * p.loco.wheel_radius / 6.0 * p.drive.gear_ratio


def bench(kind: str, t_ref: np.ndarray, v: float, params: ModelParams | None = None):
    """One motor at train speed v (m/s) under the shaft-torque references ``t_ref`` (one per substep):
    (mean torque per substep, energy accumulators, magnetic energy before and after)."""
    p = (params or ModelParams()).with_drive(kind)
    k, D = DRIVE_KINDS.index(kind), M.pack_motor(p)
    wm = p.motor_speed(v)
    xm = np.zeros(M.N_MOTOR_STATE)
    M.motor_initial_state(k, xm, wm, D)
    em = np.zeros(M.N_MOTOR_ENERGY)
    w0 = M.motor_readings(k, xm, D)[2]
    torque = np.zeros(len(t_ref))
    M.run_motor(k, xm, np.asarray(t_ref, float), wm, p.substep, D, em, torque)
    return torque, em, (w0, M.motor_readings(k, xm, D)[2])


def step_metrics(kind: str, v: float) -> tuple[float, float]:
    """(10–90 % rise time in ms, overshoot in %) of a 0 → notch-8 envelope torque step at v."""
    p = ModelParams()
    target = envelope_motor_torque(v, 8, p)
    t_ref = np.full(400, target)
    t_ref[:10] = 0.0
    tq = bench(kind, t_ref, v)[0]
    t10, t90 = np.argmax(tq >= 0.1 * target), np.argmax(tq >= 0.9 * target)
    return (t90 - t10) * p.substep * 1e3, (tq.max() / target - 1.0) * 100


def steady_error(kind: str) -> tuple[float, str]:
    """Largest |mean torque / envelope − 1| (%) over notches 1–8, −4, −8 and the speeds, and where."""
    p = ModelParams()
    worst, where = 0.0, ""
    for notch in (*range(1, 9), -4, -8):
        for v_kmh in STEADY_SPEEDS_KMH:
            target = envelope_motor_torque(v_kmh * KMH, notch, p)
            if abs(target) < 1.0:
                continue
            got = bench(kind, np.full(2000, target), v_kmh * KMH)[0][-500:].mean()
            err = abs(got / target - 1.0) * 100
            if err > worst:
                worst, where = err, f"notch {notch}, {v_kmh:g} km/h"
    return worst, where


def sizing_rows() -> list[str]:
    """Torque capability of the sized induction motor at its flux reference vs the notch-8 need."""
    p = ModelParams(drive=DriveParams(kind="induction"))
    m = p.drive.induction
    D = M.pack_motor(p)
    vmax = m.dc_link_voltage / np.sqrt(3)
    rows = ["| speed (km/h) | envelope torque (N·m) | flux reference (V·s) | capability at |v| ≤ V_dc/√3 (N·m) | "
            "margin | stator current (A) | voltage (V) |", "|---|---|---|---|---|---|---|"]
    slip = np.linspace(1e-3, 40.0, 40000)
    for v_kmh in SIZING_SPEEDS_KMH:
        v = v_kmh * KMH
        wm = p.motor_speed(v)
        need = envelope_motor_torque(v, 8, p)
        psi = min(D[M.D_PSI], m.voltage_margin * vmax / (m.pole_pairs * wm))
        torque, cur, volt = induction_steady_torque(m, wm, psi, slip)
        cap = torque[volt <= vmax].max()
        k = int(np.argmax(torque >= need))
        rows.append(f"| {v_kmh} | {need:.0f} | {psi:.2f} | {cap:.0f} | {cap / need:.2f} | {cur[k]:.0f} | {volt[k]:.0f} |")
    return rows


def ripple(v_kmh: float = 20.0) -> tuple[float, float, np.ndarray, np.ndarray]:
    """Switching DTC at the notch-8 torque, torque sampled every comparator step: (share of the AC
    power above 1 kHz, ripple std in % of the mean, frequencies, spectrum)."""
    sample = DriveParams().induction.switching_sample
    p = ModelParams(substep=sample)
    target = envelope_motor_torque(v_kmh * KMH, 8, p)
    tq = bench("induction_dtc", np.full(24000, target), v_kmh * KMH, p)[0][8000:]
    ac = tq - tq.mean()
    power = np.abs(np.fft.rfft(ac)) ** 2
    freq = np.fft.rfftfreq(ac.size, sample)
    return float(power[freq > 1000].sum() / power.sum()), float(ac.std() / tq.mean() * 100), freq, power


def efficiency_range(kind: str, seconds: float = 3.0) -> tuple[float, float]:
    """Lowest and highest ``info["motor_efficiency"]`` over the axles and periods of ``seconds`` of
    ``thesis_low_speed`` at notch 8 with zero compensation (motoring periods only)."""
    import gymnasium as gym

    import loco_env  # noqa: F401

    env = gym.make("LocoTraction-v0", drive=kind, scenario="thesis_low_speed")
    env.reset(seed=0)
    eff = []
    for _ in range(int(round(seconds / env.unwrapped.config.control_period))):
        eff.append(env.step(np.zeros(6, np.float32))[4]["motor_efficiency"])
    eff = np.asarray(eff)
    eff = eff[eff > 0]
    return float(eff.min()), float(eff.max())


def reference_deviation(kind: str) -> float:
    """Largest |kernel − NumPy/SciPy reference| of the mean torque per substep, as a fraction of the
    step (0 → notch-8 torque → 40 % of it at 10 km/h): ``reference.motors`` re-implements the averaged
    DTC and the DC current loops around the exactly integrated machine."""
    from ..physics.reference.motors import averaged_dtc_reference, dc_loop_reference

    p = ModelParams().with_drive(kind)
    v = 10.0 * KMH
    target = envelope_motor_torque(v, 8, p)
    t_ref = np.concatenate([np.zeros(5), np.full(60, target), np.full(60, 0.4 * target)])
    ref = (averaged_dtc_reference if kind == "induction" else dc_loop_reference)(p, t_ref, p.motor_speed(v))
    return float(np.abs(bench(kind, t_ref, v)[0] - ref).max() / target)


def env_speed(kind: str, copies: int = 0, steps: int = 400) -> float:
    """Env steps per second (single env through gymnasium.make, or the vector env), zero actions."""
    import gymnasium as gym

    import loco_env  # noqa: F401

    if copies:
        env = gym.make_vec("LocoTraction-v0", num_envs=copies, drive=kind)
        act = np.zeros((copies, 6), np.float32)
    else:
        env = gym.make("LocoTraction-v0", drive=kind)
        act = np.zeros(6, np.float32)
    env.reset(seed=0)
    for _ in range(20):
        env.step(act)
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(act)
    return steps * max(copies, 1) / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", default="docs/drives.md", help="report path, or - to print")
    args = ap.parse_args(argv)
    t_start = time.perf_counter()
    lines = ["# The detailed traction drives, measured", "",
             f"Generated by `python -m loco_env.tools.drive_report` on {platform.machine()} "
             f"({platform.processor() or 'cpu'}), {time.strftime('%Y-%m-%d', time.gmtime())}. Equations, parameters "
             "and choices: docs/model.md §8. Bench = one motor at a fixed shaft speed (`motors.run_motor`).", "",
             "## Sizing of the induction motor (steady state, phasor equations: `reference.motors.induction_steady_torque`)",
             "", *sizing_rows(), "",
             "## Torque step 0 → notch-8 envelope (bench)", "",
             "| drive | " + " | ".join(f"rise 10–90 % at {v:g} km/h (ms) | overshoot (%)" for v in STEP_SPEEDS_KMH) + " |",
             "|---|" + "---|---|" * len(STEP_SPEEDS_KMH)]
    for kind in ELECTRIC:
        cells = []
        for v in STEP_SPEEDS_KMH:
            rise, over = step_metrics(kind, v * KMH)
            cells += [f"{rise:.1f}", f"{over:.1f}"]
        lines.append(f"| {kind} | " + " | ".join(cells) + " |")
    lines += ["", "## Steady torque on the notch curves (bench: notches 1–8, −4, −8 at "
              + ", ".join(f"{v:g}" for v in STEADY_SPEEDS_KMH) + " km/h; mean of the last 0.25 s of 1 s)", "",
              "| drive | largest deviation from the envelope (%) | where |", "|---|---|---|"]
    for kind in ELECTRIC:
        err, where = steady_error(kind)
        lines.append(f"| {kind} | {err:.2f} | {where} |")
    share, std, freq, power = ripple()
    lines += ["", "## Switching ripple (bench, 20 km/h, notch-8 torque, torque every 25 µs comparator sample)", "",
              f"AC part of the torque: {std:.2f} % of the mean (standard deviation); {share * 100:.1f} % of its power "
              "lies above 1 kHz (Paper F: \"the frequency is over 1 KHz\").", ""]
    fig_dir = None if args.output == "-" else Path(args.output).with_suffix("")
    if fig_dir is not None:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig_dir.mkdir(parents=True, exist_ok=True)
        fig, ax = plt.subplots(figsize=(7, 3.2))
        ax.semilogy(freq[1:] / 1e3, power[1:] / power.sum(), lw=0.7)
        ax.axvline(1.0, color="k", ls=":")
        ax.set(xlabel="frequency (kHz)", ylabel="share of AC torque power", xlim=(0, 10),
               title="switching DTC torque ripple, 20 km/h, notch 8")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(fig_dir / "ripple_spectrum.png", dpi=80)
        plt.close(fig)
        lines += [f"![ripple]({fig_dir.name}/ripple_spectrum.png)", ""]
    lines += ["## Efficiency and reference checks", "",
              "| drive | motor efficiency on `thesis_low_speed` (3 s, notch 8, all axles; copper losses only) | "
              "closed loop vs NumPy/SciPy reference (max torque error / step) |", "|---|---|---|"]
    for kind in ELECTRIC:
        lo, hi = efficiency_range(kind)
        dev = f"{reference_deviation(kind):.1e}" if kind != "induction_dtc" else "— (switching: mean torque vs averaged, tested)"
        lines.append(f"| {kind} | {lo:.2f}–{hi:.2f} | {dev} |")
    lines += ["", "## Speed (env steps per second, zero actions, after warm-up)", "",
              "| drive | single env (`gymnasium.make`) | vector env, 64 copies |", "|---|---|---|"]
    for kind in DRIVE_KINDS:
        lines.append(f"| {kind} | {env_speed(kind):,.0f} | {env_speed(kind, 64, 100):,.0f} |")
    lines += ["", f"Report built in {time.perf_counter() - t_start:.0f} s.", ""]
    text = "\n".join(lines)
    if args.output == "-":
        print(text)
    else:
        Path(args.output).write_text(text)
        print(f"wrote {args.output}")
    return text


if __name__ == "__main__":
    main()
