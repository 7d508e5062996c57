"""Fuzzy adhesion controllers of the thesis.

``fuzzy`` (§3.3.2, Paper B): Mamdani inference on (ds/dt, dμ/dt), five triangular
membership functions each (Nb, Ns, 0, Ps, Pb), rule Table 3, min–max inference and
centroid defuzzification; the crisp output is a torque increment accumulated into the
torque command, T*(N) = T*(N−1) + T_comp(N) (eq. 3.18), kept within [0, envelope].

``fuzzy_smc`` (§3.3.3, Paper C): a fuzzy creep-reference generator driven by dμ/ds
(eq. 3.19–3.21, Table 4, four membership functions) and a sliding-mode creep tracker
(eq. 3.22–3.25) using the adhesion-force observer F̂ (eq. 3.24, the env's μ̂ · Q).

The thesis' membership-function figures (Fig. 27, Fig. 30) are not in the text; the ranges
below are ours (docs/model.md), chosen on the thesis low-speed case and on random
scenarios; the SMC gains (γ, D_c, K_s, boundary layer) are not printed in the thesis either.
"""
from __future__ import annotations

import numpy as np

from .base import Controller, LowPass, axle_speed, check_gains, envelope_torque
from .design import CREEP_LOOP_TAU, FILTER_FRACTION, loop_tau

# Table 3 (rows: ds/dt, columns: dμ/dt), both in the order Pb, Ps, 0, Ns, Nb; output labels.
LABELS5 = ("Nb", "Ns", "0", "Ps", "Pb")  # membership order along the axis (negative to positive)
RULES_TABLE3 = {
    "Pb": ("Pb", "Ps", "Ns", "Ns", "Nb"),
    "Ps": ("Ps", "Ps", "0", "Nb", "Nb"),
    "0": ("Ps", "0", "0", "Ps", "Ps"),
    "Ns": ("Ns", "Ns", "Ps", "Ps", "Pb"),
    "Nb": ("Ns", "Ns", "Ps", "Ps", "Pb"),
}
TABLE3_COLUMNS = ("Pb", "Ps", "0", "Ns", "Nb")
LABELS4 = ("NB", "N", "P", "PB")


def triangles(n: int, half_range: float) -> np.ndarray:
    """n evenly spaced triangular sets over [−R, R] (a, b, c rows); the outer two are
    shoulders (flat beyond ±R)."""
    centres = np.linspace(-half_range, half_range, n)
    step = centres[1] - centres[0]
    sets = np.stack([centres - step, centres, centres + step], axis=1)
    sets[0, 0] = -np.inf
    sets[-1, 2] = np.inf
    return sets


def membership(x: np.ndarray, sets: np.ndarray) -> np.ndarray:
    """Degrees (..., n_sets) of x (...) in triangular sets (a, b, c); ±inf feet are shoulders."""
    x = np.asarray(x, dtype=np.float64)[..., None]
    a, b, c = sets[:, 0], sets[:, 1], sets[:, 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        up = np.where(np.isinf(a), 1.0, (x - a) / (b - a))
        down = np.where(np.isinf(c), 1.0, (c - x) / (c - b))
    return np.clip(np.minimum(up, down), 0.0, 1.0)


class Mamdani:
    """Min–max Mamdani system with centroid defuzzification on a sampled output universe."""

    def __init__(self, input_sets: list[np.ndarray], output_sets: np.ndarray, rules: np.ndarray,
                 out_range: float, resolution: int = 201) -> None:
        self.input_sets = input_sets
        self.rules = rules  # int array over the input-label grid: index of the output set
        self.z = np.linspace(-out_range, out_range, resolution)
        self.out_mf = membership(self.z, output_sets).T  # (n_out_sets, resolution)
        # the rules grouped by output set (their firing strengths max-reduced group by group) and the centroid's
        # constant intervals
        flat_rules = rules.reshape(-1)
        if flat_rules.size and (flat_rules.min() < 0 or flat_rules.max() >= self.out_mf.shape[0]):
            raise ValueError(f"Mamdani rules name output sets {sorted(set(flat_rules.tolist()))}; there are "
                             f"{self.out_mf.shape[0]} (0 … {self.out_mf.shape[0] - 1})")
        self.rule_order = np.argsort(flat_rules, kind="stable")
        self.fired_outputs = np.unique(flat_rules)
        self.group_starts = np.searchsorted(flat_rules[self.rule_order], self.fired_outputs)
        self.z0, self.z1 = self.z[:-1], self.z[1:]
        self.h = self.z1 - self.z0
        self.h6 = self.h / 6

    def __call__(self, *inputs: np.ndarray) -> np.ndarray:
        degs = [membership(x, s) for x, s in zip(inputs, self.input_sets)]
        # firing strength of every rule: min over inputs (outer "product" with min)
        fire = degs[0]
        for d in degs[1:]:
            fire = np.minimum(fire[..., :, None], d[..., None, :]).reshape(*fire.shape[:-1], -1)
        # each output set's strength: the max over its rules (max is exact: any grouping gives the same bits)
        n_out = self.out_mf.shape[0]
        strength = np.zeros(fire.shape[:-1] + (n_out,))
        strength[..., self.fired_outputs] = np.maximum.reduceat(fire[..., self.rule_order], self.group_starts, axis=-1)
        # max over the output sets of each set clipped at its strength, (..., resolution); accumulated set by set
        # (max and min are exact, so this equals one reduction over a (..., sets, resolution) array, ~10x faster)
        agg = np.minimum(strength[..., 0, None], self.out_mf[0])
        for k in range(1, n_out):
            np.maximum(agg, np.minimum(strength[..., k, None], self.out_mf[k]), out=agg)
        # eq. 3.21, exact for the piecewise-linear aggregate (as scikit-fuzzy's centroid)
        m0, m1, z0, z1 = agg[..., :-1], agg[..., 1:], self.z0, self.z1
        area = (self.h * (m0 + m1) / 2).sum(axis=-1)
        moment = (self.h6 * (z0 * (2 * m0 + m1) + z1 * (m0 + 2 * m1))).sum(axis=-1)
        return np.where(area > 0, moment / np.where(area > 0, area, 1.0), 0.0)


def table3_rules() -> np.ndarray:
    """Rule grid indexed [ds/dt label, dμ/dt label] in LABELS5 order -> output label index."""
    grid = np.zeros((5, 5), np.int64)
    for i, s_lab in enumerate(LABELS5):
        for j, m_lab in enumerate(LABELS5):
            grid[i, j] = LABELS5.index(RULES_TABLE3[s_lab][TABLE3_COLUMNS.index(m_lab)])
    return grid


# Our membership ranges (docs/model.md): inputs saturate at ±R, output increments at ±R_T.
# Chosen by a grid search (torque rate 0.05–1, ranges 0.5–5, slip gain 50–500, restore rate
# 0.2–1) on thesis_low_speed, thesis_wear_low_speed and random scenarios 101–104 at 10 ms,
# maximising the mean reward; the benchmark's random seeds are disjoint from these.
FUZZY_CREEP_RATE_RANGE = 0.5       # 1/s
FUZZY_ADHESION_RATE_RANGE = 5.0    # 1/s
FUZZY_TORQUE_RATE = 0.2            # max |dT*/dt| in units of the env's max torque per second


FUZZY_THRESHOLD_BOUNDS = (0.01, 0.12)
FUZZY_THRESHOLD_RATE = 0.02        # max |d threshold / dt|, 1/s
FUZZY_SLIP_GAIN = 200.0            # torque reduction above the threshold, max torque per unit creep per s
FUZZY_RESTORE_RATE = 0.2           # torque recovery below the threshold, max torque per s


class Fuzzy(Controller):
    """``fuzzy``: Table-3 fuzzy torque-increment controller with a variable creep threshold,
    per axle (§3.3.2).

    The fuzzy increments accumulate into the command T* (eq. 3.18).  "Variable creep
    threshold" (the section's title; the text does not define it) is read as: a creep
    threshold that starts at the PI's 4 % and drifts (at most 0.02 /s) towards the creep
    where the adhesion peak is seen — up while creep and μ̂ rise together (left of the
    peak), down when creep rises and μ̂ falls (past the peak) — and above which T* is
    reduced at FUZZY_SLIP_GAIN · (s − threshold) · T_max per second, below which it ramps
    back towards the notch demand at FUZZY_RESTORE_RATE · T_max per second.  Without these
    terms any steady state (ds/dt = dμ/dt = 0), gross slip or a cut torque alike, is a fixed
    point of Table 3 and the controller never recovers.
    """

    name = "fuzzy"

    def __init__(self, env, creep_rate_range: float = FUZZY_CREEP_RATE_RANGE,
                 adhesion_rate_range: float = FUZZY_ADHESION_RATE_RANGE,
                 torque_rate: float = FUZZY_TORQUE_RATE, threshold: float = 0.04,
                 slip_gain: float = FUZZY_SLIP_GAIN, restore_rate: float = FUZZY_RESTORE_RATE,
                 gains: str = "designed", tau: float = CREEP_LOOP_TAU) -> None:
        super().__init__(env)
        self.gains = check_gains(self.name, gains)
        if (min(creep_rate_range, adhesion_rate_range, torque_rate, tau) <= 0 or not 0 < threshold < 1
                or slip_gain < 0 or restore_rate < 0):
            raise ValueError(f"fuzzy: ranges, torque_rate and tau must be > 0, 0 < threshold < 1, slip_gain and "
                             f"restore_rate >= 0; got creep_rate_range={creep_rate_range}, adhesion_rate_range="
                             f"{adhesion_rate_range}, torque_rate={torque_rate}, threshold={threshold}, slip_gain="
                             f"{slip_gain}, restore_rate={restore_rate}, tau={tau}")
        # designed: the rate inputs (finite differences, noise ∝ 1/dt) pass the design's measurement low-pass
        f_tau = 0.0 if gains == "thesis" else FILTER_FRACTION * loop_tau(tau, self.ctx.control_period)
        self.rate_filters = (LowPass(f_tau, self.ctx.control_period), LowPass(f_tau, self.ctx.control_period))
        self.engine = Mamdani([triangles(5, creep_rate_range), triangles(5, adhesion_rate_range)],
                              triangles(5, 1.0), table3_rules(), 1.0)
        self.step_torque = torque_rate * self.ctx.max_torque * self.ctx.control_period  # N·m per period at full output
        self.slip_step = slip_gain * self.ctx.max_torque * self.ctx.control_period       # N·m per unit creep per period
        self.restore_step = restore_rate * self.ctx.max_torque * self.ctx.control_period  # N·m per period
        self.rate_floor = (0.1 * creep_rate_range, 0.1 * adhesion_rate_range)
        self.threshold0 = threshold
        self.command = np.zeros((0, 6))

    def _allocate(self, b):
        self.command = np.full((b, 6), np.nan)
        self.threshold = np.full((b, 6), self.threshold0)
        for f in self.rate_filters:
            f.allocate((b, 6))

    def _reset(self, mask):
        self.command[mask] = np.nan  # start from the envelope at the first observation
        self.threshold[mask] = self.threshold0
        for f in self.rate_filters:
            f.reset(mask)

    def _control(self, x):
        env_torque = envelope_torque(self.ctx, x)
        self.command = np.where(np.isnan(self.command), env_torque, self.command)
        ds, dmu, s = self.rate_filters[0](x["creep_rate"]), self.rate_filters[1](x["adhesion_rate"]), x["creep"]
        climbing = (ds > self.rate_floor[0]) & (dmu > self.rate_floor[1])
        past_peak = (ds > self.rate_floor[0]) & (dmu < -self.rate_floor[1])
        drift = FUZZY_THRESHOLD_RATE * self.ctx.control_period
        th = np.where(climbing & (s > self.threshold), self.threshold + drift, self.threshold)
        th = np.where(past_peak & (s < th), th - drift, th)
        self.threshold = np.clip(th, *FUZZY_THRESHOLD_BOUNDS)
        over = s - self.threshold
        inc = (self.engine(ds, dmu) * self.step_torque
               + np.where(over > 0, -self.slip_step * over, self.restore_step))
        self.command = np.clip(self.command + inc, 0.0, env_torque)
        return self.command - env_torque


# fuzzy_smc: reference generator and sliding-mode tracker (our parameter choices).
SMC_SLOPE_RANGE = 5.0        # dμ/ds input range of the reference generator, -
SMC_REF_STEP = 0.2           # max |Δs_ref| per second, 1/s
SMC_REF_BOUNDS = (0.005, 0.08)
SMC_INITIAL_REF = 0.02
SMC_GAMMA = 5.0              # γ, 1/s (eq. 3.22)
SMC_DC = 20.0                # D_c, 1/s (eq. 3.23)
SMC_KS = 0.05                # K_s, 1/s (eq. 3.23)
SMC_BOUNDARY = 0.005         # boundary layer of sgn(S) → sat(S/φ), -
SMC_MIN_DS = 1e-4            # |s^k − s^(k−1)| below which dμ/ds is not updated


class FuzzySMC(Controller):
    """``fuzzy_smc``: fuzzy creep reference from dμ/ds and sliding-mode tracking (§3.3.3)."""

    name = "fuzzy_smc"

    def __init__(self, env, slope_range: float = SMC_SLOPE_RANGE, ref_step: float = SMC_REF_STEP,
                 gamma: float = SMC_GAMMA, dc: float | None = None, ks: float = SMC_KS,
                 boundary: float = SMC_BOUNDARY, gains: str = "designed", tau: float = CREEP_LOOP_TAU) -> None:
        super().__init__(env)
        self.gains = check_gains(self.name, gains)
        if gains == "designed" and dc is not None:
            raise ValueError("fuzzy_smc: dc is a fixed-rate parameter (gains='thesis'); the designed D_c follows "
                             "from tau (s)")
        dt = self.ctx.control_period
        # designed: the sampled surface decays by exp(−dt/τ) per period, S[k+1] = (1 − D_c dt) S[k]
        # (stable only for D_c dt < 2), and the boundary layer is at least the K_s step of one period
        if gains == "designed":
            dc = (1.0 - np.exp(-dt / loop_tau(tau, dt))) / dt
            boundary = max(boundary, ks * dt)
        dc = SMC_DC if dc is None else dc
        if min(slope_range, ref_step, gamma, boundary, tau) <= 0 or dc < 0 or ks < 0:
            raise ValueError(f"fuzzy_smc: ranges, γ, boundary and tau must be > 0, D_c and K_s >= 0; got "
                             f"slope_range={slope_range}, ref_step={ref_step}, gamma={gamma}, dc={dc}, ks={ks}, "
                             f"boundary={boundary}, tau={tau}")
        self.engine = Mamdani([triangles(4, slope_range)], triangles(4, 1.0), np.arange(4), 1.0)
        self.ref_step = ref_step * self.ctx.control_period
        self.gamma, self.dc, self.ks, self.phi = gamma, dc, ks, boundary
        self.mass = self.ctx.train_mass / 6  # one axle and 1/6 of the total dynamic mass (§3.3.3)

    def _allocate(self, b):
        z = np.zeros((b, 6))
        self.s_ref, self.d_ref, self.integral, self.prev_s, self.prev_mu, self.slope = (z.copy() for _ in range(6))

    def _reset(self, mask):
        self.s_ref[mask] = SMC_INITIAL_REF
        self.d_ref[mask] = 0.0
        self.integral[mask] = 0.0
        self.prev_s[mask] = np.nan
        self.prev_mu[mask] = np.nan
        self.slope[mask] = SMC_SLOPE_RANGE  # start by climbing the curve

    def _control(self, x):
        c = self.ctx
        s, mu = x["creep"], x["adhesion"]
        ds = s - self.prev_s
        ok = np.isfinite(ds) & (np.abs(ds) > SMC_MIN_DS)
        self.slope = np.where(ok, (mu - self.prev_mu) / np.where(ok, ds, 1.0), self.slope)  # eq. 3.20
        self.prev_s, self.prev_mu = s.copy(), mu.copy()
        delta = self.engine(self.slope) * self.ref_step                                   # eq. 3.19, 3.21
        new_ref = np.clip(self.s_ref + delta, *SMC_REF_BOUNDS)
        self.d_ref = (new_ref - self.s_ref) / c.control_period
        self.s_ref = new_ref
        e = self.s_ref - s
        self.integral += e * c.control_period
        surface = e + self.gamma * self.integral                                          # eq. 3.22
        v = np.maximum(axle_speed(x), 0.1)
        jv = c.inertia * v
        f_hat = mu * c.static_load                                                        # eq. 3.24
        torque = jv / c.wheel_radius * (self.d_ref + self.gamma * e
                                        + (c.wheel_radius ** 2 / jv + (s + 1) / (self.mass * v)) * f_hat
                                        + self.dc * surface + self.ks * np.clip(surface / self.phi, -1, 1))  # eq. 3.25
        env_torque = envelope_torque(c, x)
        # anti-windup: freeze the integral while the drive saturates
        sat = (torque > env_torque) | (torque < 0)
        self.integral -= np.where(sat, e * c.control_period, 0.0)
        return np.clip(torque, 0.0, env_torque) - env_torque
