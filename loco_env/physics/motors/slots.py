"""Slots of the detailed drives' flat arrays: per-motor state, energy accumulators and packed
parameters (one vector, read per machine family), and the drive-kind codes."""
DRIVE_ENVELOPE, DRIVE_INDUCTION, DRIVE_INDUCTION_DTC, DRIVE_DC = range(4)

# Per-motor state slots.  Induction: flux linkages, torque-loop integral, commanded voltage
# (applied next sample), comparator outputs and inverter switch state (switching DTC).
(M_PSA, M_PSB, M_PRA, M_PRB, M_INT, M_VA, M_VB, M_SW) = range(8)
M_CPSI, M_CT = M_INT, M_VA  # switching DTC reuses the averaged loop's slots for its comparators
M_TMEAN = M_SW  # averaged DTC: mean torque over the last sample (synchronously sampled currents)
M_TOFF = M_VB  # switching DTC: offset of the torque comparator's centre (mean-torque correction)
MEAN_TORQUE_TIME = 0.02  # s: time constant of the switching DTC's mean-torque correction
# DC: armature current, field current, armature and field PI integrals (same 8 slots).
(M_IA, M_IF, M_IA_INT, M_IF_INT) = range(4)
N_MOTOR_STATE = 8
# Per-motor energy accumulators, J: electrical input, copper losses, shaft work.
ME_INPUT, ME_COPPER, ME_SHAFT = range(3)
N_MOTOR_ENERGY = 3

# Packed motor parameters.  Induction:
(D_RS, D_RR, D_LS, D_LR, D_LM, D_P, D_VDC, D_PSI, D_KV, D_KP, D_TI, D_IMAX, D_NSUB, D_FBAND,
 D_TBAND) = range(15)
# DC (same vector, other meaning):
(D_RA, D_LA, D_RF, D_LF, D_KM, D_IFR, D_IFMIN, D_VA, D_VF, D_DC_WBASE, D_DC_IMAX, D_COMM, D_WCA, D_WCF,
 D_DC_NSUB) = range(15)
N_MOTOR_PARAMS = 15
