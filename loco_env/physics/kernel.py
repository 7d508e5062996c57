"""The simulator kernel: advance the coupled system by one control period.

Pure function of arrays (state and parameters in, new state and per-axle
outputs out), shared by the simulator, the batched env and the tests.

Method (docs/model.md §6): Strang splitting with substep h,
    Φ(h/2) · [B(h) · Φ(h)]^(n−1) · B(h) · Φ(h/2)
  * Φ: exact discretisation exp(A h) of the linear spring–damper flow of the
    15 (16) flexible DOFs — stable for any h, including the ~150 Hz wheel–rail
    vertical modes.
  * B: impulse step of the non-spring forces over h: motor torques, Polach
    creep forces, train resistance and grade, wheel-lift correction.  The
    creep forces are implicit: per bogie the three new slip velocities
    w_j = ω_j r − V_b solve
        w_j⁺ = w_j + h r T_j / I − h ρ L_bh ΣT / I_b − h (r²/I) F_j(w_j⁺) − h β Σ_k F_k(w_k⁺),
    β = 1/m_bx + L_bh²/I_b (L_bh: the rail-force lever, ``LocomotiveParams.rail_force_lever``;
    ρ: ``motor_reaction``), by Newton's method (diagonal + rank-one Jacobian,
    Sherman–Morrison), which removes the stiff spin/creep time scale (up to
    ~10⁴ s⁻¹ at 1 km/h).  Creep uses the bogie contact speed V_b frozen over h.
    That slip stage is implicit Euler (``integrator`` 'implicit_euler': first order).  With
    'trbdf2' it is TR-BDF2 (γ = 2 − √2; Bank et al. 1985, Hosea & Shampine 1996): a trapezoidal
    stage to t + γh, then a BDF2 stage to t + h, each solved by the same Newton iteration,
        w_γ = w + (γh/2)(f(w) + f(w_γ)),
        w⁺ = (w_γ − (1−γ)² w)/(γ(2−γ)) + h (1−γ)/(2−γ) f(w⁺),
    i.e. w⁺ = w + h f̄ with the mean force F̄ = (F(w) + F(w_γ))/(2(2−γ)) + (1−γ)/(2−γ) F(w⁺), which
    the bogie and spin impulses then apply (so they reproduce w⁺ exactly); wear integrates with
    the same weights.  Second order and L-stable: with the exact flow Φ around it, the whole
    Strang step is second order.  The second-order steps run B outside instead,
    B(h/2)·[Φ(h)·B(h)]^(n−1)·Φ(h)·B(h/2) (``_advance_b_outside``).
    'trbdf2_balanced' splits the same field differently: Φ moves each wheelset's spin with its
    bogie's contact speed (ω += ΔV_b/r, so the flow leaves every slip w = ωr − V_b unchanged) and
    B's slip equation takes the flow's acceleration a_k of V_b as a known forcing (ω̇ −= a_k/r;
    a_k = row_k·(q, v), ``multibody.contact_speed_rows``, moving within B with the bogie's damper
    terms).  The two fields still sum to the model's, but the stiff slip is no longer pulled off
    its slow manifold by every flow — the O(1)-stiff term of the splitting error (its commutator)
    is gone (balanced splitting: Speth, Green, MacNamara & Strang, SIAM J. Numer. Anal. 51, 2013).
Work accumulators use mid-step velocities, so the discrete energy balance closes (to O(h²) in
the balanced split, whose spin transport and slip forcing are booked as no work).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .contact import polach_force
from .wear import mass_loss_rate
from .drive import tractive_envelope
from .motors import DRIVE_ENVELOPE, ME_INPUT, ME_SHAFT, N_MOTOR_ENERGY, N_MOTOR_PARAMS, N_MOTOR_STATE, motor_readings, motor_substep
from .layout import (AFTER_ENERGY, AFTER_MASS_LOSS, AFTER_MOTOR, AFTER_MOTOR_ENERGY, OUT_MOTOR_CURRENT, OUT_MOTOR_FLUX,
                     OUT_MOTOR_EFFICIENCY, OUT_MOTOR_POWER, P_DRIVE, P_GEAR, P_MOTOR, AFTER_PEAK_SPEED, AFTER_TIME, AFTER_TORQUE, E_CREEP, E_DAMPER,
                     E_GRADE, E_LIFT, E_MOTOR, E_RESIST, OUT_CREEP, OUT_ENVELOPE, OUT_FORCE, OUT_MASS_LOSS_RATE,
                     OUT_MU0, OUT_NORMAL, OUT_POSITION, OUT_POWER_DENSITY, OUT_SEGMENT, OUT_SLIP, OUT_TORQUE,
                     OUT_WEAR_INDEX, P_AREA, P_CR, P_ENERGY, P_F0, P_FADE, P_FB, P_GRADE_LOCO, P_GRADE_TRAIN, P_H,
                     P_HERTZ, P_IB, P_IW, P_IXRES_LOCO, P_IXRES_TRAIN, P_KMILD, P_KR, P_KSEV, P_LBH, P_MBX, P_MW,
                     P_N0, P_N_DOF, P_OFFSET, P_PB, P_PHI, P_PMAX, P_INTEGRATOR, P_QC, P_QREF, P_RHO, P_RL0, P_RW, P_STIFF, P_TAU,
                     P_VFLOOR, P_VMAX, P_VMIN, P_VRAMP)
from .blocks import Blocks
from .multibody import AXLE_STRIDE, BODY_X, BOGIE_STRIDE, BOGIE_THETA0, BOGIE_X0, SPIN0, WHEEL_Z0

NEWTON_ITERATIONS = 4  # at most; fewer once an iteration moves no slip (same result, bit for bit)
TRBDF2_NEWTON_ITERATIONS = 3  # at most, per TR-BDF2 stage (each starts near its root: the step start, the extrapolated stage)
TRBDF2_GAMMA = 2.0 - math.sqrt(2.0)  # the stage fraction that makes TR-BDF2 L-stable with one Jacobian form
# Scratch of one impulse step: per-bogie vectors of 3 (floats), segment indices (ints).
SCRATCH = Blocks(("w0", 3, "m/s"), ("wn", 3, "m/s"), ("fz", 3, "N"), ("dz", 3, "N·s/m"), ("yy", 3, "m/s"),
                 ("qw", 3, "N"), ("nl", 3, "N"), ("st", 3, "contact stiffness"), ("ar", 3, "mm²"), ("lam", 3, "-"),
                 ("tenv", 6, "N·m: envelope torques"), ("cc", 3, "m/s: a stage's known part"),
                 ("wg", 3, "m/s: TR-BDF2 stage slip"), ("f0", 3, "N"), ("fg", 3, "N"), ("fb", 3, "N: mean force"),
                 ("rt", 3, "kg/s: mean wear rate"), ("acc", 2, "m/s²: the flow's contact acceleration per bogie"),
                 ("dacc", 4, "1/s, m/s: its derivatives by bogie k's ẋ_b, θ̇_b"))
(S_W0, S_WN, S_FZ, S_DZ, S_YY, S_QW, S_NL, S_ST, S_AR, S_LAM, S_TENV, S_CC, S_WG, S_F0, S_FG, S_FB,
 S_RT, S_ACC, S_DACC) = SCRATCH.offsets()
N_SCRATCH = SCRATCH.size


@njit(cache=True, inline="always", error_model="numpy")
def _segment(pos, fpos, ftrans):
    """(segment lo, segment hi, blend weight of hi) at ``pos`` (the friction map's trigger coordinate)."""
    k = fpos.size
    i = 0
    while i + 1 < k and fpos[i + 1] <= pos:
        i += 1
    half = 0.5 * ftrans
    if half > 0.0:
        if i + 1 < k and pos > fpos[i + 1] - half:
            return i, i + 1, (pos - (fpos[i + 1] - half)) / ftrans
        if i > 0 and pos < fpos[i] + half:
            return i - 1, i, (pos - (fpos[i] - half)) / ftrans
    return i, i, 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _axle_force(w, ve, q_wheel, stiff, fpar, ilo, ihi, lam):
    """Creep force of one axle (two wheels), N, and dF/dw at fixed speed, N·s/m."""
    s = w / ve
    wa = abs(w)
    f, dfs, dfm = polach_force(s, wa, q_wheel, fpar[ilo, 0], fpar[ilo, 1], fpar[ilo, 2], fpar[ilo, 3],
                               fpar[ilo, 4], stiff)
    d = dfs / ve + dfm
    if lam > 0.0:
        f2, dfs2, dfm2 = polach_force(s, wa, q_wheel, fpar[ihi, 0], fpar[ihi, 1], fpar[ihi, 2], fpar[ihi, 3],
                                      fpar[ihi, 4], stiff)
        f = (1.0 - lam) * f + lam * f2
        d = (1.0 - lam) * d + lam * (dfs2 / ve + dfm2)
    return 2.0 * f, 2.0 * d


@njit(cache=True, inline="always", error_model="numpy")
def _normal_load(x, n, j, P):
    """Linear wheel–rail normal load of axle j (may be negative = lift), N."""
    iz = WHEEL_Z0 + AXLE_STRIDE * j
    return P[P_N0 + j] - P[P_KR] * x[iz] - P[P_CR] * x[n + iz]


@njit(cache=True, inline="always", error_model="numpy")
def _patch(q_wheel, P):
    """(stiffness π G a b c11 / 4 in N, contact area π a b in mm²) at wheel load q_wheel."""
    if P[P_HERTZ] > 0.0:
        sc = (max(q_wheel, 0.0) / P[P_QREF]) ** (2.0 / 3.0)
        return P[P_STIFF] * sc, P[P_AREA] * sc
    return P[P_STIFF], P[P_AREA]


@njit(cache=True, error_model="numpy")
def _mech_energy(x, n, mats, mdiag, iflex):
    """½ v·M v + ½ qᵀ K q over the flexible DOFs, J."""
    nf = iflex.size
    e = 0.0
    for a in range(nf):
        ia = iflex[a]
        e += 0.5 * mdiag[ia] * x[n + ia] ** 2
        row = 0.0
        for b in range(nf):
            row += mats[2, a, b] * x[iflex[b]]
        e += 0.5 * x[ia] * row
    return e


@njit(cache=True, error_model="numpy")
def _flow(x, n, phi, iflex, buf):
    """x ← Φ x on the flexible DOFs (exact spring–damper flow)."""
    nf = iflex.size
    for a in range(nf):
        buf[a] = x[iflex[a]]
        buf[nf + a] = x[n + iflex[a]]
    for a in range(2 * nf):
        acc = 0.0
        for b in range(2 * nf):
            acc += phi[a, b] * buf[b]
        if a < nf:
            x[iflex[a]] = acc
        else:
            x[n + iflex[a - nf]] = acc


@njit(cache=True, inline="always", error_model="numpy")
def _envelope_command(omega, comp, notch, P, phi):
    """(envelope torque, commanded torque clip(envelope + comp) within [min(env, 0), max(env, 0)]) of one
    axle at spin ω (rad/s), N·m at the axle."""
    rw = P[P_RW]
    env = tractive_envelope(omega * rw, notch, P[P_F0], P[P_PMAX], P[P_VMAX], P[P_FADE], P[P_FB], P[P_PB],
                            P[P_VRAMP], P[P_VFLOOR], phi) * rw / 6.0
    return env, min(max(env + comp, min(env, 0.0)), max(env, 0.0))


@njit(cache=True, error_model="numpy")
def _drive_torques(x, n, comp, notch, P, tq, tenv):
    """Axle torques of this substep from the command clip(envelope + compensation): a first-order
    lag (τ = 0: the command itself) for the 'envelope' drive, else the mean torque of each motor
    over the substep (``motors.motor_substep``) tracking the command."""
    h = P[P_H]
    rw = P[P_RW]
    phi = P[P_PHI:P_PHI + 9]
    kind = int(P[P_DRIVE])
    alpha = 1.0 if P[P_TAU] <= 0.0 else 1.0 - math.exp(-h / P[P_TAU])
    gear = P[P_GEAR]
    D = P[P_MOTOR:P_MOTOR + N_MOTOR_PARAMS]
    for j in range(6):
        omega = x[n + SPIN0 + AXLE_STRIDE * j]
        env = tractive_envelope(omega * rw, notch, P[P_F0], P[P_PMAX], P[P_VMAX], P[P_FADE], P[P_FB], P[P_PB],
                                P[P_VRAMP], P[P_VFLOOR], phi) * rw / 6.0
        tenv[j] = env
        lo = min(env, 0.0)
        hi = max(env, 0.0)
        cmd = min(max(env + comp[j], lo), hi)
        if kind == DRIVE_ENVELOPE:
            tq[j] += alpha * (cmd - tq[j])
            continue
        m0 = 2 * n + AFTER_MOTOR + N_MOTOR_STATE * j
        e0 = 2 * n + AFTER_MOTOR_ENERGY + N_MOTOR_ENERGY * j
        em = x[e0:e0 + N_MOTOR_ENERGY]
        # motor side: ω_m = ω_axle / R_g, T_m = T_axle R_g (R_g = axle-to-rotor ratio, eq. 3.17)
        tq[j] = motor_substep(kind, x[m0:m0 + N_MOTOR_STATE], cmd * gear, omega / gear, h, D, em) / gear


@njit(cache=True, inline="always", error_model="numpy")
def _resistance_and_grade(x, n, P, mdiag, h, energy):
    """Davis train resistance and grade force, on the locomotive and on the train DOF."""
    for grp in range(2):
        ix = int(P[P_IXRES_LOCO]) if grp == 0 else int(P[P_IXRES_TRAIN])
        c0 = P[P_RL0 + 3 * grp]
        c1 = P[P_RL0 + 3 * grp + 1]
        c2 = P[P_RL0 + 3 * grp + 2]
        g = P[P_GRADE_LOCO] if grp == 0 else P[P_GRADE_TRAIN]
        v = x[n + ix]
        res = (c0 + c1 * abs(v) + c2 * v * v) * math.tanh(v / 0.05)
        x[n + ix] -= h * (res + g) / mdiag[ix]
        vm = 0.5 * (v + x[n + ix])
        energy[E_RESIST] += res * h * vm
        energy[E_GRADE] -= g * h * vm


@njit(cache=True, inline="always", error_model="numpy")
def _wheel_lift(x, n, P, h, energy):
    """Wheel lift: remove the tensile part of the linear contact spring."""
    for j in range(6):
        nlj = _normal_load(x, n, j, P)
        if nlj < 0.0:
            iz = n + WHEEL_Z0 + AXLE_STRIDE * j
            v = x[iz]
            x[iz] += h * (-nlj) / P[P_MW]
            energy[E_LIFT] += -nlj * h * 0.5 * (v + x[iz])


@njit(cache=True, inline="always", error_model="numpy")
def _bogie_contacts(x, n, k, P, fpos, ftrans, ftrig, coord, vb, out, sc, isc):
    """Contact stage of bogie k into the scratch blocks of ``sc``/``isc``: each axle's normal load
    (nl), wheel load (qw), patch (st, ar), friction segment (isc, lam) and the slip velocity
    w0 = ω r − V_b at the start of the step (also Newton's start wn)."""
    rw = P[P_RW]
    ixb = BOGIE_X0 + BOGIE_STRIDE * k
    for i in range(3):
        j = 3 * k + i
        nl = _normal_load(x, n, j, P)
        sc[S_NL + i] = nl
        qw = 0.5 * max(nl, 0.0)
        sc[S_QW + i] = qw
        sc[S_ST + i], sc[S_AR + i] = _patch(qw, P)
        pos = x[ixb] - P[P_OFFSET + j]
        out[OUT_POSITION, j] = pos
        isc[i], isc[3 + i], sc[S_LAM + i] = _segment(pos if ftrig == 0 else coord, fpos, ftrans)
        w0 = x[n + SPIN0 + AXLE_STRIDE * j] * rw - vb
        sc[S_W0 + i] = w0
        sc[S_WN + i] = w0


@njit(cache=True, inline="always", error_model="numpy")
def _report_axle(x, n, j, P, out, f, nl, w_new, ve, area, scale, torque, envelope, fpar, ilo, ihi, lam):
    """Reporting: axle j's contact quantities at the end of the step into ``out`` (the wear integral
    uses the mid-step slip; these are end-of-step values)."""
    out[OUT_CREEP, j] = w_new / ve
    out[OUT_FORCE, j] = f
    out[OUT_NORMAL, j] = max(nl, 0.0)
    out[OUT_SLIP, j] = w_new
    pw_end = abs(0.5 * f * w_new)
    out[OUT_POWER_DENSITY, j] = pw_end / area
    out[OUT_WEAR_INDEX, j] = pw_end / ve / area
    out[OUT_MASS_LOSS_RATE, j] = 2.0 * mass_loss_rate(pw_end, area, P[P_QC], P[P_KMILD], P[P_KSEV], scale)
    out[OUT_TORQUE, j] = torque
    out[OUT_ENVELOPE, j] = envelope
    out[OUT_MU0, j] = (1.0 - lam) * fpar[ilo, 2] + lam * fpar[ihi, 2]
    out[OUT_SEGMENT, j] = ilo if lam < 0.5 else ihi
    kind = int(P[P_DRIVE])
    if kind:
        m0 = 2 * n + AFTER_MOTOR + N_MOTOR_STATE * j
        cur, flux, _ = motor_readings(kind, x[m0:m0 + N_MOTOR_STATE], P[P_MOTOR:P_MOTOR + N_MOTOR_PARAMS])
        out[OUT_MOTOR_CURRENT, j] = cur
        out[OUT_MOTOR_FLUX, j] = flux
    else:
        out[OUT_MOTOR_CURRENT, j] = 0.0
        out[OUT_MOTOR_FLUX, j] = 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _stage_newton(sc, isc, fpar, a_spin, beta, ve, iterations):
    """Solve w = c − a F(w) − β ΣF(w) for one bogie's three slips (a = s r²/I, β = s (1/m_b + L²/I_b),
    s the stage's step) by at most ``iterations`` Newton steps, in place on the scratch blocks of
    ``sc``: from wn, with c in cc, the wheel loads, stiffnesses and segment weights in qw, st, lam
    (segments in ``isc``); leaves F(w), dF/dw in fz, dz.  J = diag(1 + a d_i) + β 1 dᵀ, solved by
    Sherman–Morrison.  A step that moves no slip has reached the fixed point (every later one would
    repeat it exactly): stop there.  Indexed by offset, not handed slices: array arguments of an
    inlined helper cost reference counting in the hot loop."""
    for it in range(iterations):
        sum_f = 0.0
        for i in range(3):
            sc[S_FZ + i], sc[S_DZ + i] = _axle_force(sc[S_WN + i], ve, sc[S_QW + i], sc[S_ST + i], fpar, isc[i],
                                                     isc[3 + i], sc[S_LAM + i])
            sum_f += sc[S_FZ + i]
        d_y = 0.0
        d_z = 0.0
        for i in range(3):
            dd = max(1.0 + a_spin * sc[S_DZ + i], 1e-6)
            sc[S_YY + i] = -(sc[S_WN + i] - (sc[S_CC + i] - a_spin * sc[S_FZ + i] - beta * sum_f)) / dd
            d_y += sc[S_DZ + i] * sc[S_YY + i]
            d_z += sc[S_DZ + i] * beta / dd
        corr = d_y / (1.0 + d_z)
        moved = False
        for i in range(3):
            w_next = sc[S_WN + i] + (sc[S_YY + i] - beta / max(1.0 + a_spin * sc[S_DZ + i], 1e-6) * corr)
            moved |= w_next != sc[S_WN + i]
            sc[S_WN + i] = w_next
        if not moved:
            return
    for i in range(3):
        sc[S_FZ + i], sc[S_DZ + i] = _axle_force(sc[S_WN + i], ve, sc[S_QW + i], sc[S_ST + i], fpar, isc[i], isc[3 + i],
                                                 sc[S_LAM + i])


@njit(cache=True, inline="always", error_model="numpy")
def _wheel_wear_rate(f, w, area, P, scale):
    """Mass-loss rate of one axle (two wheels) at axle force f (N) and slip w (m/s), kg/s."""
    return 2.0 * mass_loss_rate(abs(0.5 * f * w), area, P[P_QC], P[P_KMILD], P[P_KSEV], scale)


@njit(cache=True, inline="always", error_model="numpy")
def _contact_speed(x, n, k, P):
    """Bogie k's contact speed V_b = ẋ_b + L θ̇_b, m/s."""
    return x[n + BOGIE_X0 + BOGIE_STRIDE * k] + P[P_LBH] * x[n + BOGIE_THETA0 + BOGIE_STRIDE * k]


@njit(cache=True, inline="always", error_model="numpy")
def _trbdf2_slips(x, n, k, comp, notch, P, fpar, sc, isc, midpoint_torque):
    """TR-BDF2 slip stage of bogie k over h (module docstring), on the scratch blocks of ``sc``: end
    slips in wn, end forces F(w⁺) in fz, the mean force F̄ in fb and the mean wear rate in rt; with
    ``midpoint_torque`` (the envelope drive without lag) the axle torques of the substep in the
    state's torque block (and their envelopes in tenv).  The creep's speed V_b moves with the bogie's
    impulse, dV_b/dt = b ΣF + ρ L ΣT / I_b (b = 1/m_b + L²/I_b); each stage takes it at its own time
    from the forces already known (an O(h²) predictor, enough for second order).  Blocks acc, dacc:
    acc[k] (m/s²), the linear flow's acceleration a of V_b at the step's start, which the slips take
    as a forcing in the balanced split (else 0); within the step it moves with the bogie's own
    impulse through its damper terms, a = acc + dacc_x Δẋ_b + dacc_t Δθ̇_b (the same predictor).
    Returns the stage-weighted mean of that forcing over h (m/s²), which the spin impulse applies."""
    h = P[P_H]
    rw = P[P_RW]
    g = TRBDF2_GAMMA
    it0 = 2 * n + AFTER_TORQUE
    vb = _contact_speed(x, n, k, P)
    acc = sc[S_ACC + k]
    dacc_x = sc[S_DACC + 2 * k]
    dacc_t = sc[S_DACC + 2 * k + 1]
    a1 = rw * rw / P[P_IW]
    b1 = 1.0 / P[P_MBX] + P[P_LBH] * P[P_LBH] / P[P_IB]
    sum_t = x[it0 + 3 * k] + x[it0 + 3 * k + 1] + x[it0 + 3 * k + 2]
    reaction = P[P_RHO] * P[P_LBH] * sum_t / P[P_IB]
    vmin = P[P_VMIN]
    ve = max(abs(vb), vmin)
    sum_f0 = 0.0
    for i in range(3):
        sc[S_F0 + i], sc[S_DZ + i] = _axle_force(sc[S_W0 + i], ve, sc[S_QW + i], sc[S_ST + i], fpar, isc[i],
                                                 isc[3 + i], sc[S_LAM + i])
        sum_f0 += sc[S_F0 + i]
    if midpoint_torque:
        # the envelope drive at the substep's mid spin ω + (h/2)(T − r F)/I (an O(h²) predictor): the
        # envelope falls with the wheel's speed (constant power), so a start-of-step torque is first order
        sum_t = 0.0
        for i in range(3):
            j = 3 * k + i
            om = x[n + SPIN0 + AXLE_STRIDE * j]
            om_mid = om + 0.5 * h * (x[it0 + j] - rw * sc[S_F0 + i]) / P[P_IW] - 0.5 * h * acc / rw
            sc[S_TENV + j], x[it0 + j] = _envelope_command(om_mid, comp[j], notch, P, P[P_PHI:P_PHI + 9])
            sum_t += x[it0 + j]
        reaction = P[P_RHO] * P[P_LBH] * sum_t / P[P_IB]
    ve = max(abs(vb + g * h * (b1 * sum_f0 + reaction)), vmin)
    s1 = 0.5 * g * h
    acc_g = acc + g * h * (dacc_x * sum_f0 / P[P_MBX] + dacc_t * (P[P_LBH] * sum_f0 + P[P_RHO] * sum_t) / P[P_IB])
    for i in range(3):
        drive = rw * x[it0 + 3 * k + i] / P[P_IW] - P[P_RHO] * P[P_LBH] * sum_t / P[P_IB]  # r T/I − ρ L ΣT/I_b
        sc[S_CC + i] = (sc[S_W0 + i] + g * h * drive - s1 * (a1 * sc[S_F0 + i] + b1 * sum_f0)
                        - s1 * (acc + acc_g))
        sc[S_WN + i] = sc[S_W0 + i]
    _stage_newton(sc, isc, fpar, s1 * a1, s1 * b1, ve, TRBDF2_NEWTON_ITERATIONS)
    d = (1.0 - g) / (2.0 - g)
    s2 = d * h
    sum_fg = sc[S_FZ] + sc[S_FZ + 1] + sc[S_FZ + 2]
    ve = max(abs(vb + h * (b1 * sum_fg + reaction)), vmin)
    acc_1 = acc + h * (dacc_x * sum_fg / P[P_MBX] + dacc_t * (P[P_LBH] * sum_fg + P[P_RHO] * sum_t) / P[P_IB])
    for i in range(3):
        j = 3 * k + i
        drive = rw * x[it0 + j] / P[P_IW] - P[P_RHO] * P[P_LBH] * sum_t / P[P_IB]
        w0 = sc[S_W0 + i]
        wg = sc[S_WG + i] = sc[S_WN + i]
        sc[S_FG + i] = sc[S_FZ + i]
        sc[S_CC + i] = (wg - (1.0 - g) * (1.0 - g) * w0) / (g * (2.0 - g)) + s2 * drive - s2 * acc_1
        sc[S_WN + i] = w0 + (wg - w0) / g  # linear extrapolation of the first stage
    _stage_newton(sc, isc, fpar, s2 * a1, s2 * b1, ve, TRBDF2_NEWTON_ITERATIONS)
    bw = 0.5 / (2.0 - g)
    for i in range(3):
        sc[S_FB + i] = bw * (sc[S_F0 + i] + sc[S_FG + i]) + d * sc[S_FZ + i]
        lam = sc[S_LAM + i]
        scale = (1.0 - lam) * fpar[isc[i], 5] + lam * fpar[isc[3 + i], 5]
        ar = sc[S_AR + i]
        sc[S_RT + i] = (bw * (_wheel_wear_rate(sc[S_F0 + i], sc[S_W0 + i], ar, P, scale)
                              + _wheel_wear_rate(sc[S_FG + i], sc[S_WG + i], ar, P, scale))
                        + d * _wheel_wear_rate(sc[S_FZ + i], sc[S_WN + i], ar, P, scale))
    return bw * (acc + acc_g) + d * acc_1


@njit(cache=True, inline="always", error_model="numpy")
def _apply_impulses(x, n, k, P, h, sc, isc, fpar, out, fi0, sum_t, acc, mean_rate, report, ve):
    """Bogie k's impulses over h from the axle forces sc[fi0:fi0 + 3] (N): bogie surge and pitch,
    wheelset spins; motor and creep work at mid-step velocities; wear from the scratch block rt
    (``mean_rate``) or from |F w_mid|; ``acc`` (m/s²) the balanced split's forcing of the slips,
    applied to the spins as −acc/r; with ``report`` the end-of-step quantities (force: block fz) to
    ``out``.  Reads its vectors from the scratch ``sc``/``isc`` and the state ``x`` by offset: array
    arguments of an inlined helper cost reference counting in the hot loop."""
    rw = P[P_RW]
    iw = P[P_IW]
    ib = P[P_IB]
    lbh = P[P_LBH]
    rho = P[P_RHO]
    ixb = BOGIE_X0 + BOGIE_STRIDE * k
    itb = BOGIE_THETA0 + BOGIE_STRIDE * k
    ie = 2 * n + AFTER_ENERGY
    sum_f = sc[fi0] + sc[fi0 + 1] + sc[fi0 + 2]
    td_old = x[n + itb]
    x[n + ixb] += h * sum_f / P[P_MBX]
    x[n + itb] += h * (lbh * sum_f + rho * sum_t) / ib
    vb_new = _contact_speed(x, n, k, P)
    for i in range(3):
        j = 3 * k + i
        isp = n + SPIN0 + AXLE_STRIDE * j
        tqj = x[2 * n + AFTER_TORQUE + j]
        fi = sc[fi0 + i]
        om_old = x[isp]
        x[isp] += h * (tqj - rw * fi) / iw - h * acc / rw
        w_new = x[isp] * rw - vb_new
        w_mid = 0.5 * (sc[S_W0 + i] + w_new)
        x[ie + E_MOTOR] += tqj * h * 0.5 * (om_old + x[isp] + rho * (td_old + x[n + itb]))
        x[ie + E_CREEP] += fi * h * w_mid
        # Wear per wheel: frictional power |F w|, density over pi a b.
        lam = sc[S_LAM + i]
        scale = (1.0 - lam) * fpar[isc[i], 5] + lam * fpar[isc[3 + i], 5]
        rate = sc[S_RT + i] if mean_rate else _wheel_wear_rate(fi, w_mid, sc[S_AR + i], P, scale)
        x[2 * n + AFTER_MASS_LOSS + j] += rate * h
        if report:  # the creep at the step's end speed where the step is second order (mean_rate)
            _report_axle(x, n, j, P, out, sc[S_FZ + i], sc[S_NL + i], w_new,
                         max(abs(vb_new), P[P_VMIN]) if mean_rate else ve, sc[S_AR + i], scale, tqj,
                         sc[S_TENV + j], fpar, isc[i], isc[3 + i], lam)


@njit(cache=True, error_model="numpy")
def _impulse(x, n, comp, notch, P, mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out, report):
    """Impulse step B(h): drive, implicit creep, resistance, grade, wheel lift.

    The friction segment under axle j is looked up at its track position when ``ftrig`` is 0
    (``track.TRIGGERS``), else at ``coord`` for all axles at once (time, s, or peak body speed, m/s).
    ``sc`` (N_SCRATCH,) and ``isc`` (6,) are scratch; with ``report`` the per-axle contact
    quantities of this step go to ``out`` (N_OUT, 6) (the kernel reports the last substep's).
    """
    h = P[P_H]
    rw = P[P_RW]
    iw = P[P_IW]
    ib = P[P_IB]
    lbh = P[P_LBH]
    rho = P[P_RHO]
    mbx = P[P_MBX]
    beta = h * (1.0 / mbx + lbh * lbh / ib)
    a_spin = h * rw * rw / iw
    tq = x[2 * n + AFTER_TORQUE:2 * n + AFTER_TORQUE + 6]
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    _drive_torques(x, n, comp, notch, P, tq, sc[S_TENV:S_TENV + 6])
    for k in range(2):
        vb = _contact_speed(x, n, k, P)
        ve = max(abs(vb), P[P_VMIN])
        sum_t = tq[3 * k] + tq[3 * k + 1] + tq[3 * k + 2]
        _bogie_contacts(x, n, k, P, fpos, ftrans, ftrig, coord, vb, out, sc, isc)
        # implicit Euler: w⁺ = w + h r T/I − h ρ L ΣT/I_b − h (r²/I) F(w⁺) − h β ΣF(w⁺)
        for i in range(3):
            sc[S_CC + i] = sc[S_W0 + i] + h * rw * tq[3 * k + i] / iw - h * rho * lbh * sum_t / ib
        _stage_newton(sc, isc, fpar, a_spin, beta, ve, NEWTON_ITERATIONS)
        _apply_impulses(x, n, k, P, h, sc, isc, fpar, out, S_FZ, sum_t, 0.0, False, report, ve)
    _resistance_and_grade(x, n, P, mdiag, h, energy)
    _wheel_lift(x, n, P, h, energy)

@njit(cache=True, error_model="numpy")
def _impulse_trbdf2(x, n, comp, notch, P, mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out, report):
    """Impulse step B(h) with the TR-BDF2 slip stage (``integrator`` 'trbdf2' and 'trbdf2_balanced';
    ``_impulse`` is the implicit-Euler one): the same contact, Newton and impulse helpers around
    the two-stage slip solve ``_trbdf2_slips``.

    The friction segment under axle j is looked up at its track position when ``ftrig`` is 0
    (``track.TRIGGERS``), else at ``coord`` for all axles at once (time, s, or peak body speed, m/s).
    ``sc`` (N_SCRATCH,) and ``isc`` (6,) are scratch; with ``report`` the per-axle contact
    quantities of this step go to ``out`` (N_OUT, 6) (the kernel reports the last substep's).
    """
    h = P[P_H]
    tq = x[2 * n + AFTER_TORQUE:2 * n + AFTER_TORQUE + 6]
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    _drive_torques(x, n, comp, notch, P, tq, sc[S_TENV:S_TENV + 6])
    midpoint_torque = int(P[P_DRIVE]) == DRIVE_ENVELOPE and P[P_TAU] <= 0.0
    for k in range(2):
        vb = _contact_speed(x, n, k, P)
        ve = max(abs(vb), P[P_VMIN])
        _bogie_contacts(x, n, k, P, fpos, ftrans, ftrig, coord, vb, out, sc, isc)
        acc = _trbdf2_slips(x, n, k, comp, notch, P, fpar, sc, isc, midpoint_torque)
        sum_t = tq[3 * k] + tq[3 * k + 1] + tq[3 * k + 2]
        # the impulses of the stages' mean force F̄; wear from the stages' mean rate
        _apply_impulses(x, n, k, P, h, sc, isc, fpar, out, S_FB, sum_t, acc, True, report, ve)
    _resistance_and_grade(x, n, P, mdiag, h, energy)
    _wheel_lift(x, n, P, h, energy)


@njit(cache=True, inline="always", error_model="numpy")
def _trigger_coordinate(x, n, ftrig, t):
    """All-axle friction trigger coordinate: time t (s) or the peak car-body speed (m/s), which is
    latched here (a speed-triggered change fires the first time the body reaches its speed)."""
    if ftrig == 2:
        i = 2 * n + AFTER_PEAK_SPEED
        x[i] = max(x[i], x[n + BODY_X])
        return x[i]
    return t


@njit(cache=True, inline="always", error_model="numpy")
def _flex_dot(x, n, row, iflex):
    """row · (q, v) over the flexible DOFs."""
    nf = iflex.size
    acc = 0.0
    for a in range(nf):
        acc += row[a] * x[iflex[a]] + row[nf + a] * x[n + iflex[a]]
    return acc


@njit(cache=True, error_model="numpy")
def _advance_b_outside(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out, buf, sc, isc, track):
    """One control period of the second-order step with the stiff slip stage outside:
        B(h/2) · [Φ(h) · B(h)]^(n−1) · Φ(h) · B(h/2)
    (B: ``_impulse_trbdf2``; 'trbdf2_balanced' adds the spin transport after each Φ and B's forcing
    by the flow's contact acceleration, module docstring).  The creep relaxes within a fraction of a
    substep, so its state must end on its slow manifold: with the flow last, Φ(h/2)'s spring
    impulse on the bogie moves the slip off it by O(h), a first-order error in the reported creep
    and force (order reduction of splitting with a stiff part; measured on dry rail at 10 km/h,
    notch 8: 6 % axle-force error at 2.5 ms with Φ outside, python -m loco_env.tools.order)."""
    P = model.P
    mats = model.mats
    mdiag = model.mdiag
    iflex = model.iflex
    n = int(P[P_N_DOF])
    h = P[P_H]
    half = P.copy()
    half[P_H] = 0.5 * h
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    t0 = x[2 * n + AFTER_TIME]
    balanced = P[P_INTEGRATOR] > 1.5
    for k in range(2):
        sc[S_ACC + k] = 0.0
        sc[S_DACC + 2 * k] = mats[3, 2 + k, 0] if balanced else 0.0
        sc[S_DACC + 2 * k + 1] = mats[3, 2 + k, 1] if balanced else 0.0
    for it in range(n_sub + 1):
        if it > 0:
            e0 = _mech_energy(x, n, mats, mdiag, iflex) if track else 0.0
            if balanced:
                for k in range(2):
                    sc[S_ACC + k] = _contact_speed(x, n, k, P)
            _flow(x, n, mats[0], iflex, buf)
            if track:
                energy[E_DAMPER] += e0 - _mech_energy(x, n, mats, mdiag, iflex)
            if balanced:  # the flow carries the spins with their bogie: it leaves the slips to B
                for k in range(2):
                    dv = (_contact_speed(x, n, k, P) - sc[S_ACC + k]) / P[P_RW]
                    for i in range(3):
                        x[n + SPIN0 + AXLE_STRIDE * (3 * k + i)] += dv
        if balanced:  # B's forcing: the flow's acceleration of each contact speed at B's start
            for k in range(2):
                sc[S_ACC + k] = _flex_dot(x, n, mats[3, k], iflex)
        coord = _trigger_coordinate(x, n, ftrig, t0 + max(it * h - 0.5 * h, 0.0))
        Q = half if it == 0 or it == n_sub else P
        _impulse_trbdf2(x, n, comp, notch, Q, mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out, it == n_sub)
    x[2 * n + AFTER_TIME] += n_sub * h


@njit(cache=True, error_model="numpy")
def advance_row(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out):
    """Advance one copy's state ``x`` in place by ``n_sub`` substeps of P[P_H] (one control period).

    comp: per-axle torque compensation, N·m; notch: integer −8…8; model: ``layout.Model``;
    fpos (K,), fpar (K, 6), ftrans, ftrig: this copy's row of the ``layout.Track``.
    Writes the per-axle quantities of the last substep into ``out`` (N_OUT, 6).
    """
    P = model.P
    mats = model.mats
    mdiag = model.mdiag
    iflex = model.iflex
    n = int(P[P_N_DOF])
    buf = np.empty(2 * iflex.size)
    sc = np.empty(N_SCRATCH)
    isc = np.empty(6, np.int64)
    energy = x[2 * n + AFTER_ENERGY:2 * n + AFTER_ENERGY + 6]
    track = P[P_ENERGY] > 0.0
    e0 = _mech_energy(x, n, mats, mdiag, iflex) if track else 0.0
    kind = int(P[P_DRIVE])
    me = x[2 * n + AFTER_MOTOR_ENERGY:2 * n + AFTER_MOTOR_ENERGY + 6 * N_MOTOR_ENERGY]
    me0 = me.copy() if kind else me[:0]
    if P[P_INTEGRATOR] > 0.0:
        _advance_b_outside(x, comp, notch, n_sub, model, fpos, fpar, ftrans, ftrig, out, buf, sc, isc, track)
        if kind:
            _motor_report(me, me0, n_sub * P[P_H], out)
        return
    _flow(x, n, mats[1], iflex, buf)
    for it in range(n_sub):
        if track:
            e1 = _mech_energy(x, n, mats, mdiag, iflex)
            energy[E_DAMPER] += e0 - e1
        coord = _trigger_coordinate(x, n, ftrig, x[2 * n + AFTER_TIME] + it * P[P_H])
        _impulse(x, n, comp, notch, P, mdiag, fpos, fpar, ftrans, ftrig, coord, sc, isc, out, it == n_sub - 1)
        if track:
            e0 = _mech_energy(x, n, mats, mdiag, iflex)
        _flow(x, n, mats[1] if it == n_sub - 1 else mats[0], iflex, buf)
    if track:
        energy[E_DAMPER] += e0 - _mech_energy(x, n, mats, mdiag, iflex)
    x[2 * n + AFTER_TIME] += n_sub * P[P_H]
    if kind:
        _motor_report(me, me0, n_sub * P[P_H], out)


@njit(cache=True, error_model="numpy")
def _motor_report(me, me0, period, out):
    """Mean electrical input power (W) of each motor over the period, and its efficiency: shaft /
    electrical work when motoring, electrical / shaft when generating (0 when either is ~0)."""
    for j in range(6):
        k = N_MOTOR_ENERGY * j
        w_in = me[k + ME_INPUT] - me0[k + ME_INPUT]
        w_shaft = me[k + ME_SHAFT] - me0[k + ME_SHAFT]
        out[OUT_MOTOR_POWER, j] = w_in / period
        eff = 0.0
        if abs(w_in) > 1e-9 * period and abs(w_shaft) > 1e-9 * period and w_in * w_shaft > 0.0:
            eff = w_shaft / w_in if w_in > 0.0 else w_in / w_shaft
        out[OUT_MOTOR_EFFICIENCY, j] = eff


@njit(cache=True, error_model="numpy")
def advance(X, comp, notch, n_sub, model, track, out):
    """Advance every row of X (B, state) in place, one after the other.

    comp (B, 6) N·m, notch (B,) int, track: ``layout.Track`` of B rows, out (B, N_OUT, 6).
    """
    for b in range(X.shape[0]):
        advance_row(X[b], comp[b], notch[b], n_sub, model, track.pos[b], track.par[b], track.trans[b],
                    track.trigger[b], out[b])


@njit(cache=True, parallel=True, error_model="numpy")
def advance_parallel(X, comp, notch, n_sub, model, track, out):
    """``advance`` in parallel over rows (same arithmetic, bit-identical results)."""
    for b in prange(X.shape[0]):
        advance_row(X[b], comp[b], notch[b], n_sub, model, track.pos[b], track.par[b], track.trans[b],
                    track.trigger[b], out[b])


@njit(cache=True, error_model="numpy")
def _report_at(x, n, comp, notch, model, fpos, fpar, ftrans, ftrig, out):
    """Per-axle outputs at state ``x`` without moving it (an impulse of negligible length on a copy)."""
    y = x.copy()
    Q = model.P.copy()
    Q[P_H] = 1e-12
    coord = _trigger_coordinate(y, n, ftrig, y[2 * n + AFTER_TIME])
    _impulse(y, n, comp, notch, Q, model.mdiag, fpos, fpar, ftrans, ftrig, coord, np.empty(N_SCRATCH),
             np.empty(6, np.int64), out, True)


@njit(cache=True, error_model="numpy")
def observe_row(x, notch, model, fpos, fpar, ftrans, ftrig, out):
    """Per-axle outputs at state ``x`` without moving it (an impulse of negligible length)."""
    _report_at(x, int(model.P[P_N_DOF]), np.zeros(6), notch, model, fpos, fpar, ftrans, ftrig, out)
