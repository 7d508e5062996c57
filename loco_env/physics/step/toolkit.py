"""The shared toolkit of the kernel's integrators (``physics/step/``; docs/model.md §6): every
integrator is a composition of these parts, so two integrators differ only in how they compose them.

  * flow Φ: ``_flow`` (x ← Φ x on the flexible DOFs, exact spring–damper flow), ``_tracked_flow``
    (the same with the dampers' work booked), ``_mech_energy``;
  * the impulse step B's parts: ``_drive_torques`` (envelope command, lag or motor substep),
    ``_bogie_contacts`` (normal loads, patches, friction segments, start slips), ``_stage_newton``
    (one implicit slip stage of a bogie, Newton with a Sherman–Morrison solve), ``_apply_impulses``
    (bogie surge and pitch, wheelset spins, work and wear), ``_resistance_and_grade``,
    ``_wheel_lift``;
  * reporting: ``_report_axle`` (the per-axle outputs of the last substep), ``_motor_report``
    (the motors' mean power and efficiency over the period);
  * the friction map's trigger coordinate ``_trigger_coordinate`` and the impulse scratch
    ``SCRATCH`` (``N_SCRATCH`` floats, zero-initialised: size every scratch array from it).
"""
from __future__ import annotations

import math

from numba import njit

from ..blocks import Blocks
from ..contact import polach_force
from ..drive import tractive_envelope
from ..layout import (AFTER_ENERGY, AFTER_MASS_LOSS, AFTER_MOTOR, AFTER_MOTOR_ENERGY, AFTER_PEAK_SPEED, AFTER_TORQUE,
                      E_CREEP, E_DAMPER, E_GRADE, E_LIFT, E_MOTOR, E_RESIST, OUT_BLEND, OUT_CREEP, OUT_ENVELOPE,
                      OUT_FORCE, OUT_MASS_LOSS_RATE, OUT_MOTOR_CURRENT, OUT_MOTOR_EFFICIENCY, OUT_MOTOR_FLUX,
                      OUT_MOTOR_POWER, OUT_MU0, OUT_NORMAL, OUT_POSITION, OUT_POWER_DENSITY, OUT_SEGMENT,
                      OUT_SEGMENT_HI, OUT_SEGMENT_LO, OUT_SLIP, OUT_TORQUE, OUT_WEAR_INDEX, P_AREA, P_CR, P_DRIVE,
                      P_F0, P_FADE, P_FB, P_GEAR, P_GRADE_LOCO, P_GRADE_TRAIN, P_H, P_HERTZ, P_IB, P_IW,
                      P_IXRES_LOCO, P_IXRES_TRAIN, P_KMILD, P_KR, P_KSEV, P_LBH, P_MBX, P_MOTOR, P_MW, P_N0,
                      P_OFFSET, P_PB, P_PHI, P_PMAX, P_QC, P_QREF, P_RHO, P_RL0, P_RW, P_STIFF, P_TAU, P_VFLOOR,
                      P_VMAX, P_VMIN, P_VRAMP)
from ..motors import (DRIVE_ENVELOPE, ME_INPUT, ME_SHAFT, N_MOTOR_ENERGY, N_MOTOR_PARAMS, N_MOTOR_STATE,
                      motor_readings, motor_substep)
from ..multibody import AXLE_STRIDE, BODY_X, BOGIE_STRIDE, BOGIE_THETA0, BOGIE_X0, SPIN0, WHEEL_Z0
from ..wear import mass_loss_rate

# Scratch of one impulse step: per-bogie vectors of 3 (floats), segment indices (ints).
SCRATCH = Blocks(("w0", 3, "m/s"), ("wn", 3, "m/s"), ("fz", 3, "N"), ("dz", 3, "N·s/m"), ("yy", 3, "m/s"),
                 ("qw", 3, "N"), ("nl", 3, "N"), ("st", 3, "contact stiffness"), ("ar", 3, "mm²"), ("lam", 3, "-"),
                 ("tenv", 6, "N·m: envelope torques"), ("cc", 3, "m/s: a stage's known part"),
                 ("wg", 3, "m/s: TR-BDF2 stage slip"), ("f0", 3, "N"), ("fg", 3, "N"), ("fb", 3, "N: mean force"),
                 ("rt", 3, "kg/s: mean wear rate"), ("acc", 2, "m/s²: the flow's contact acceleration per bogie"),
                 ("dacc", 4, "1/s, m/s: its derivatives by bogie k's ẋ_b, θ̇_b"),
                 ("dpos", 2, "m: shift of each bogie's axle positions where the map is read (located events; else 0)"),
                 ("ev", 16, "s: the located friction events of an impulse, from the state's time"))
(S_W0, S_WN, S_FZ, S_DZ, S_YY, S_QW, S_NL, S_ST, S_AR, S_LAM, S_TENV, S_CC, S_WG, S_F0, S_FG, S_FB,
 S_RT, S_ACC, S_DACC, S_DPOS, S_EV) = SCRATCH.offsets()
N_SCRATCH = SCRATCH.size
MAX_EVENTS = SCRATCH.size - S_EV  # the last block: room for this many events per impulse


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
def _tracked_flow(x, n, phi, model, buf, energy, track):
    """x ← Φ x (``_flow`` with ``phi``, a slice of ``model.mats``: Φ(h) or Φ(h/2)); with ``track`` the
    mechanical energy the flow removes (the dampers' work) is added to ``energy[E_DAMPER]``."""
    e0 = _mech_energy(x, n, model.mats, model.mdiag, model.iflex) if track else 0.0
    _flow(x, n, phi, model.iflex, buf)
    if track:
        energy[E_DAMPER] += e0 - _mech_energy(x, n, model.mats, model.mdiag, model.iflex)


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
def _resistance(x, n, P, grp):
    """(DOF, Davis resistance N, grade force N) of group ``grp`` (0: locomotive, 1: train)."""
    ix = int(P[P_IXRES_LOCO]) if grp == 0 else int(P[P_IXRES_TRAIN])
    c0 = P[P_RL0 + 3 * grp]
    c1 = P[P_RL0 + 3 * grp + 1]
    c2 = P[P_RL0 + 3 * grp + 2]
    v = x[n + ix]
    return ix, (c0 + c1 * abs(v) + c2 * v * v) * math.tanh(v / 0.05), P[P_GRADE_LOCO] if grp == 0 else P[P_GRADE_TRAIN]


@njit(cache=True, inline="always", error_model="numpy")
def _resistance_and_grade(x, n, P, mdiag, h, energy):
    """Davis train resistance and grade force, on the locomotive and on the train DOF."""
    for grp in range(2):
        ix, res, g = _resistance(x, n, P, grp)
        v = x[n + ix]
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
    w0 = ω r − V_b at the start of the step (also Newton's start wn).  A position trigger reads the
    map at each axle's position shifted by the scratch block dpos (0 but for located events)."""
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
        isc[i], isc[3 + i], sc[S_LAM + i] = _segment(pos + sc[S_DPOS + k] if ftrig == 0 else coord, fpos, ftrans)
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
    out[OUT_SEGMENT_LO, j] = ilo
    out[OUT_SEGMENT_HI, j] = ihi
    out[OUT_BLEND, j] = lam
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


@njit(cache=True, inline="always", error_model="numpy")
def _trigger_coordinate(x, n, ftrig, t):
    """All-axle friction trigger coordinate: time t (s) or the peak car-body speed (m/s), which is
    latched here (a speed-triggered change fires the first time the body reaches its speed)."""
    if ftrig == 2:
        i = 2 * n + AFTER_PEAK_SPEED
        x[i] = max(x[i], x[n + BODY_X])
        return x[i]
    return t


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
