"""The task's compiled step: kernel, sensors, observation, reward terms and info for B copies.

One numba call per env step (``task_step`` serial, ``task_step_parallel`` over copies) composes,
for every copy: advance (``physics/step.advance_row``) → measure (``loco_env.sensors.measure``)
→ observe (features, latency buffer, scaling) → reward (``loco_env.reward.reward_terms``) → one
row of the info block.  ``task_reset_copy`` starts copy i's sensors, buffer, observation and
info after a physics reset.  The golden trajectories (tests/golden, recorded from the NumPy
implementation this replaced) pin the result.

Radar noise is read from a per-copy block of standard normals drawn ahead from the copy's
``numpy.random.Generator`` (``task.py`` keeps the Generator's stream exactly where drawing one
at a time would leave it), so the trajectory is that of ``rng.normal(0, σ)`` per period.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .physics.drive import tractive_envelope
from .physics.step import advance_row
from .physics.blocks import Blocks
from .physics.layout import (AFTER_MASS_LOSS, AFTER_TIME, AFTER_TORQUE, N_OUT, OUT_ENVELOPE, OUT_FORCE, OUT_MU0,
                             OUT_POWER_DENSITY, P_F0, P_FADE, P_FB, P_N0, P_N_DOF, P_PB, P_PHI, P_PMAX, P_VFLOOR,
                             P_VMAX, P_VRAMP)
from .physics.multibody import BODY_THETA, BODY_X, BOGIE_THETA_DOFS
from .reward import reward_terms
from .sensors import SP_AREA, SP_CONTROL_PERIOD, measure

# Per-axle observation feature codes (task.py names them).
(F_CREEP, F_CREEP_RATE, F_ADHESION, F_ADHESION_RATE, F_TORQUE_RATIO, F_PREVIOUS_ACTION, F_POWER_DENSITY,
 F_TRUE_MU0) = range(8)
# Info block of one copy: the kernel's output rows, per-axle bookkeeping, then the per-copy scalars
# (kind "state": the env's info key of that name; "term": a reward term, kept from the final step
# at an autoreset: reward.REWARD_OUTPUTS, which hold every term of reward.REWARD_TERMS, and the
# envelope force).  task.py, env.py and sb3.py take their info keys from this table.
INFO = Blocks(
    ("axle_outputs", 6 * N_OUT, "layout.OUTPUTS rows × 6 axles"), ("mass_loss", 6, "kg"), ("bogie_pitch", 2, "rad"),
    ("total_mass_loss", 1, "kg", "state"), ("total_tractive_force", 1, "N", "state"), ("speed", 1, "m/s", "state"),
    ("position", 1, "m", "state"), ("time", 1, "s", "state"), ("notch", 1, "-"), ("body_pitch", 1, "rad", "state"),
    ("reward_traction", 1, "-", "term"), ("reward_wear", 1, "-", "term"), ("wear", 1, "-", "term"),
    ("cost", 1, "-", "term"), ("envelope_force", 1, "N", "term"), ("wear_base", 1, "-", "term"),
    ("wear_excess", 1, "-", "term"))
(I_OUT, I_MASS_LOSS, I_BOGIE_PITCH, I_TOTAL_MASS_LOSS, I_TOTAL_FORCE, I_SPEED, I_POSITION, I_TIME, I_NOTCH,
 I_BODY_PITCH, I_REWARD_TRACTION, I_REWARD_WEAR, I_WEAR, I_COST, I_ENVELOPE_FORCE, I_WEAR_BASE,
 I_WEAR_EXCESS) = INFO.offsets()
N_INFO = INFO.size


@njit(cache=True)
def _features(i, x, n, out, notch, ss, sp, q_static, prev_action, codes, max_torque, raw):
    """Physical value of every observation entry of copy i, before scaling (into ``raw``)."""
    dt = sp[SP_CONTROL_PERIOD]
    c = 0
    for f in codes:
        for j in range(6):
            if f == F_CREEP:
                v = ss.creep[i, j]
            elif f == F_CREEP_RATE:
                v = (ss.creep[i, j] - ss.prev_creep[i, j]) / dt
            elif f == F_ADHESION:
                v = ss.mu[i, j]
            elif f == F_ADHESION_RATE:
                v = (ss.mu[i, j] - ss.prev_mu[i, j]) / dt
            elif f == F_TORQUE_RATIO:
                v = x[2 * n + AFTER_TORQUE + j] / max_torque
            elif f == F_PREVIOUS_ACTION:
                v = prev_action[i, j]
            elif f == F_POWER_DENSITY:
                slip = ss.v_wheel[i, j] - ss.radar[i, j // 3]
                v = abs(0.5 * ss.mu[i, j] * q_static[j] * slip) / sp[SP_AREA]
            else:
                v = out[OUT_MU0, j]
            raw[c] = v
            c += 1
    raw[c] = (ss.radar[i, 0] + ss.radar[i, 1]) / 2.0
    env = 0.0
    for j in range(6):
        env += out[OUT_ENVELOPE, j]
    raw[c + 1] = env / 6.0 / max_torque
    raw[c + 2] = float(notch)


@njit(cache=True)
def _observation(raw, prev_action_row, pa_col, scales, obs):
    """clip(raw / scale, ±5) as float32; the previous action is never delayed."""
    for c in range(raw.size):
        v = raw[c]
        if pa_col >= 0 and pa_col <= c < pa_col + 6:
            v = prev_action_row[c - pa_col]
        obs[c] = np.float32(min(max(v / scales[c], -5.0), 5.0))


@njit(cache=True)
def _reward_info(x, n, out, notch, P, rp, info):
    """Info row of one copy (kernel outputs, bookkeeping, reward terms); returns the scalar reward."""
    for r in range(N_OUT):
        for j in range(6):
            info[I_OUT + 6 * r + j] = out[r, j]
    total_ml = 0.0
    total_f = 0.0
    for j in range(6):
        ml = x[2 * n + AFTER_MASS_LOSS + j]
        info[I_MASS_LOSS + j] = ml
        total_ml += ml
        total_f += out[OUT_FORCE, j]
    info[I_BOGIE_PITCH] = x[BOGIE_THETA_DOFS[0]]
    info[I_BOGIE_PITCH + 1] = x[BOGIE_THETA_DOFS[1]]
    speed = x[n + BODY_X]
    info[I_TOTAL_MASS_LOSS] = total_ml
    info[I_TOTAL_FORCE] = total_f
    info[I_SPEED] = speed
    info[I_POSITION] = x[BODY_X]
    info[I_TIME] = x[2 * n + AFTER_TIME]
    info[I_NOTCH] = notch
    info[I_BODY_PITCH] = x[BODY_THETA]
    f_env = tractive_envelope(speed, notch, P[P_F0], P[P_PMAX], P[P_VMAX], P[P_FADE], P[P_FB], P[P_PB],
                              P[P_VRAMP], P[P_VFLOOR], P[P_PHI:P_PHI + 9])
    traction, wear, reward_wear, cost, wear_base, wear_excess = reward_terms(out[OUT_FORCE], out[OUT_POWER_DENSITY],
                                                                             f_env, rp)
    info[I_REWARD_TRACTION] = traction
    info[I_REWARD_WEAR] = reward_wear
    info[I_WEAR] = wear
    info[I_COST] = cost
    info[I_ENVELOPE_FORCE] = f_env
    info[I_WEAR_BASE] = wear_base
    info[I_WEAR_EXCESS] = wear_excess
    return traction + reward_wear


@njit(cache=True)
def _copy_step(i, act, active, n_sub, model, track, X, out, notch, comp, ss, sp, rp, codes, scales, pa_col, hist,
               head, prev_action, max_torque, obs, info, reward):
    x = X[i]
    n = int(model.P[P_N_DOF])
    for j in range(6):
        comp[i, j] = act[i, j] * max_torque
    advance_row(x, comp[i], notch[i], n_sub, model, track.pos[i], track.par[i], track.trans[i], track.trigger[i],
                out[i])
    q_static = model.P[P_N0:P_N0 + 6]
    for j in range(6):
        ss.prev_creep[i, j] = ss.creep[i, j]
        ss.prev_mu[i, j] = ss.mu[i, j]
        prev_action[i, j] = act[i, j]
    if active[i]:
        measure(i, False, x, n, ss, sp, q_static)
    _features(i, x, n, out[i], notch[i], ss, sp, q_static, prev_action, codes, max_torque, hist[head, i])
    oldest = (head + 1) % hist.shape[0]
    _observation(hist[oldest, i], prev_action[i], pa_col, scales, obs[i])
    reward[i] = _reward_info(x, n, out[i], notch[i], model.P, rp, info[i])


@njit(cache=True)
def _clip_actions(actions, act):
    """act ← clip(actions, ±1); returns False (and leaves the state alone) on NaN or inf."""
    for i in range(actions.shape[0]):
        for j in range(6):
            if not math.isfinite(actions[i, j]):
                return False
    for i in range(actions.shape[0]):
        for j in range(6):
            act[i, j] = min(max(actions[i, j], -1.0), 1.0)
    return True


@njit(cache=True)
def task_step(actions, act, active, n_sub, model, track, X, out, notch, comp, ss, sp, rp, codes, scales, pa_col,
              hist, head, prev_action, max_torque, obs, info, reward):
    """One control period of every copy; returns −1 on non-finite actions (nothing moved), else
    the number of copies whose block of radar-noise normals needs refilling."""
    if not _clip_actions(actions, act):
        return -1
    for i in range(X.shape[0]):
        _copy_step(i, act, active, n_sub, model, track, X, out, notch, comp, ss, sp, rp, codes, scales, pa_col,
                   hist, head, prev_action, max_torque, obs, info, reward)
    return np.sum(ss.z_used + 2 > ss.z.shape[1])


@njit(cache=True, parallel=True)
def task_step_parallel(actions, act, active, n_sub, model, track, X, out, notch, comp, ss, sp, rp, codes, scales,
                       pa_col, hist, head, prev_action, max_torque, obs, info, reward):
    """``task_step`` in parallel over copies (same arithmetic, bit-identical results)."""
    if not _clip_actions(actions, act):
        return -1
    for i in prange(X.shape[0]):
        _copy_step(i, act, active, n_sub, model, track, X, out, notch, comp, ss, sp, rp, codes, scales, pa_col,
                   hist, head, prev_action, max_torque, obs, info, reward)
    return np.sum(ss.z_used + 2 > ss.z.shape[1])


@njit(cache=True)
def task_reset_copy(i, model, X, out, notch, ss, sp, rp, codes, scales, pa_col, hist, prev_action, max_torque, obs,
                    info):
    """Copy i after a physics reset: sensors from rest, every latency slot, observation, info row."""
    x = X[i]
    n = int(model.P[P_N_DOF])
    q_static = model.P[P_N0:P_N0 + 6]
    for j in range(6):
        ss.accel[i, j] = 0.0
        prev_action[i, j] = 0.0
    measure(i, True, x, n, ss, sp, q_static)
    for j in range(6):
        ss.prev_creep[i, j] = ss.creep[i, j]
        ss.prev_mu[i, j] = ss.mu[i, j]
    _features(i, x, n, out[i], notch[i], ss, sp, q_static, prev_action, codes, max_torque, hist[0, i])
    for s in range(1, hist.shape[0]):
        hist[s, i] = hist[0, i]
    _observation(hist[0, i], prev_action[i], pa_col, scales, obs[i])
    return _reward_info(x, n, out[i], notch[i], model.P, rp, info[i])
