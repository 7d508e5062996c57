"""Detailed traction drives: induction motors under averaged or switching DTC, and DC motors.

One motor per axle.  Each motor owns ``N_MOTOR_STATE`` floats of the state vector and advances
over one mechanical substep h with its shaft speed frozen (the mechanics sees the substep's mean
torque).  Parameters are packed into ``N_MOTOR_PARAMS`` floats (``pack_motor``).

Induction machine, stationary αβ frame, amplitude-invariant space vectors, flux linkages as state
(eq. 3.14–3.15 solved for the currents):
    dψs/dt = vs − Rs is,        dψr/dt = −Rr ir + j p ωm ψr
    is = (Lr ψs − Lm ψr) / D,   ir = (Ls ψr − Lm ψs) / D,   D = σ Ls Lr
    Te = 3/2 p Im(ψs* is) = 3/2 p Lm / (σ Ls Lr) |ψs| |ψr| sin(ρs − ρr)          (eq. 3.13)
Averaged DTC (kind 1; DTC-SVM with amplitude and angle control of the stator flux, the scheme of
Paper F's ref. [17]): once per substep (the control sample Ts = h) the controller reads ψs, ψr
(ideal estimator) and the last sample's mean torque T̄e, predicts ψs one sample ahead under the
voltage already commanded (one-sample computational delay), and commands the voltage that moves
ψs to its reference two samples ahead:
    ψs* = ψ* exp(j(ρr + 2 ωψr Ts + δ*)),   ψ* = min(ψrated, kv Vmax / |p ωm|)   (field weakening)
    δ* = asin(T* σ Ls Lr / (3/2 p Lm ψ* |ψr|)) + PI(T* − T̄e)                      (load angle)
    ωψr = p ωm + 2 Rr T* / (3 p |ψr|²)                                          (rotation + slip)
    v* = (ψs* − ψs,pred) / Ts + Rs is,   |v*| ≤ Vmax = Vdc / √3                (linear SVM limit)
The inverter current limit scales T* down where |is| exceeds it.
Switching DTC (kind 2): every ``switching_sample`` a two-level flux comparator and a three-level
torque comparator pick one of the inverter's eight vectors (2/3 Vdc at k·60°, or a zero vector
chosen to switch one leg) from the optimum switching table (Fig. 22) by the sector of ψs.
DC machine (kind 3), separately excited:  La dIa/dt = Va − Ra Ia − Km If ωm,  Lf dIf/dt = Vf − Rf If,
Te = Km If Ia; PI armature-current and field-current loops (sample h), field weakened ∝ 1/ω above
the base speed, armature current limited by |Ia| ≤ Imax and |Ia ωm| ≤ commutation limit.

Numerics: the electrical part is linear in the state for a frozen shaft speed, so every
electrical substep is the trapezoidal rule (implicit, A-stable, second order), solved in closed
form (2×2 complex for the induction machine, triangular for the DC machine).  Evaluated at the
midpoint state it closes the energy balance exactly: input = Δ(magnetic energy) + copper losses
+ shaft work (accumulated per motor in ``N_MOTOR_ENERGY`` slots).  Iron and inverter losses are
not modelled (docs/model.md §8).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .dc import _dc_drive
from .induction import SQRT3, _flux_reference, _im_averaged, _im_currents, _im_switching
# the slot constants are part of this package's API (layout, kernel and the references read them here)
from .slots import (DRIVE_DC, DRIVE_ENVELOPE, DRIVE_INDUCTION, DRIVE_INDUCTION_DTC, D_COMM,  # noqa: F401
                    D_DC_IMAX, D_DC_NSUB, D_DC_WBASE, D_FBAND, D_IFMIN, D_IFR, D_IMAX, D_KM, D_KP, D_KV, D_LA, D_LF,
                    D_LM, D_LR, D_LS, D_NSUB, D_P, D_PSI, D_RA, D_RF, D_RR, D_RS, D_TBAND, D_TI, D_VA, D_VDC, D_VF,
                    D_WCA, D_WCF, ME_COPPER, ME_INPUT, ME_SHAFT, M_CPSI, M_IA, M_IF, M_IF_INT, M_PRA, M_PRB, M_PSA,
                    M_PSB, M_VA, M_VB, N_MOTOR_ENERGY, N_MOTOR_PARAMS, N_MOTOR_STATE)


# -- packing and initial state ----------------------------------------------------------------------
def pack_motor(params) -> np.ndarray:
    """The packed motor parameters of ``params.drive`` (``params.ModelParams``), for its substep."""
    from ...params import DRIVE_KINDS

    drive, substep = params.drive, params.substep
    kind = DRIVE_KINDS.index(drive.kind)
    D = np.zeros(N_MOTOR_PARAMS)
    if kind in (DRIVE_INDUCTION, DRIVE_INDUCTION_DTC):
        m = drive.induction
        D[D_RS], D[D_RR] = m.stator_resistance, m.rotor_resistance
        D[D_LS], D[D_LR], D[D_LM] = m.stator_inductance, m.rotor_inductance, m.magnetising_inductance
        D[D_P], D[D_VDC], D[D_KV] = m.pole_pairs, m.dc_link_voltage, m.voltage_margin
        D[D_PSI] = m.voltage_margin * m.dc_link_voltage / SQRT3 / (m.pole_pairs * params.motor_speed(m.base_speed))
        D[D_KP], D[D_TI], D[D_IMAX] = m.torque_gain, m.torque_integral_time, m.current_limit
        if kind == DRIVE_INDUCTION:
            D[D_NSUB] = m.averaged_substeps
        else:
            n = substep / m.switching_sample
            if abs(n - round(n)) > 1e-9 or round(n) < 1:
                raise ValueError(f"InductionMotorParams.switching_sample={m.switching_sample!r} must divide "
                                 f"the substep {substep!r} s")
            D[D_NSUB] = round(n)
        D[D_FBAND] = m.flux_band
        D[D_TBAND] = m.torque_band * starting_motor_torque(params)
    elif kind == DRIVE_DC:
        m = drive.dc
        D[D_RA], D[D_LA], D[D_RF], D[D_LF], D[D_KM] = (m.armature_resistance, m.armature_inductance,
                                                      m.field_resistance, m.field_inductance, m.field_constant)
        D[D_IFR], D[D_IFMIN] = m.rated_field_current, m.min_field_fraction
        D[D_VA], D[D_VF], D[D_DC_WBASE] = m.armature_voltage, m.field_voltage, params.motor_speed(m.base_speed)
        D[D_DC_IMAX], D[D_COMM] = m.current_limit, m.commutation_limit
        D[D_WCA], D[D_WCF], D[D_DC_NSUB] = m.current_bandwidth, m.field_bandwidth, m.substeps
    return D


def starting_motor_torque(params) -> float:
    """Motor shaft torque at the starting tractive effort (one of six axles), N·m."""
    d = params.drive
    return d.starting_tractive_effort * params.loco.wheel_radius / 6.0 * d.gear_ratio


@njit(cache=True, error_model="numpy")
def motor_initial_state(kind, xm, wm, D):
    """A magnetised motor at zero torque and shaft speed ``wm`` (rad/s): the induction machine's
    fluxes at the flux reference rotating with the rotor (ir = 0), the DC field at its reference."""
    xm[:] = 0.0
    if kind == DRIVE_DC:
        i_f = D[D_IFR] * max(D[D_IFMIN], min(1.0, D[D_DC_WBASE] / max(abs(wm), 1e-9)))
        xm[M_IF] = i_f
        xm[M_IF_INT] = D[D_RF] * i_f
        return
    psi = _flux_reference(wm, D)
    i_s = psi / D[D_LS]
    xm[M_PSA] = psi
    xm[M_PRA] = D[D_LM] * i_s
    if kind == DRIVE_INDUCTION:
        v = complex(D[D_RS] * i_s, D[D_P] * wm * psi)
        xm[M_VA], xm[M_VB] = v.real, v.imag
    else:
        xm[M_CPSI] = 1.0


# -- dispatch -----------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def motor_substep(kind, xm, t_ref, wm, h, D, em):
    """Advance one motor by a mechanical substep h (s) at shaft speed ``wm`` (rad/s) towards the
    shaft-torque reference ``t_ref`` (N·m); returns the mean shaft torque over h, N·m."""
    if kind == DRIVE_INDUCTION:
        return _im_averaged(xm, t_ref, wm, h, D, em)
    if kind == DRIVE_INDUCTION_DTC:
        return _im_switching(xm, t_ref, wm, h, D, em)
    return _dc_drive(xm, t_ref, wm, h, D, em)


@njit(cache=True, error_model="numpy")
def motor_readings(kind, xm, D):
    """(current A, flux V·s, magnetic energy J) of one motor: |is|, |ψs| for the induction machine;
    I_a, K_m I_f for the DC machine."""
    if kind == DRIVE_DC:
        ia, i_f = xm[M_IA], xm[M_IF]
        return ia, D[D_KM] * i_f, 0.5 * D[D_LA] * ia * ia + 0.5 * D[D_LF] * i_f * i_f
    ps = complex(xm[M_PSA], xm[M_PSB])
    pr = complex(xm[M_PRA], xm[M_PRB])
    i_s, i_r = _im_currents(ps, pr, D)
    w = 0.75 * ((ps.real * i_s.real + ps.imag * i_s.imag) + (pr.real * i_r.real + pr.imag * i_r.imag))
    return abs(i_s), abs(ps), w


@njit(cache=True, error_model="numpy")
def run_motor(kind, xm, t_ref, wm, h, D, em, torque):
    """Bench test of one motor: ``len(torque)`` substeps at fixed speed ``wm`` (rad/s) with the
    torque reference ``t_ref[i]`` (N·m); writes the mean torque of each substep into ``torque``."""
    for i in range(torque.size):
        torque[i] = motor_substep(kind, xm, t_ref[i], wm, h, D, em)
