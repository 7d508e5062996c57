"""Slots of the detailed drives' flat arrays: per-motor state, energy accumulators and packed
parameters (one vector, read per machine family), and the drive-kind codes."""
from ..blocks import Blocks, union_size

DRIVE_ENVELOPE, DRIVE_INDUCTION, DRIVE_INDUCTION_DTC, DRIVE_DC = range(4)

# Per-motor state slots.  Induction: flux linkages, torque-loop integral, commanded voltage
# (applied next sample), comparator outputs and inverter switch state (switching DTC).
INDUCTION_STATE = Blocks(("psa", 1, "V·s"), ("psb", 1, "V·s"), ("pra", 1, "V·s"), ("prb", 1, "V·s"),
                         ("int", 1, "torque-loop integral"), ("va", 1, "V"), ("vb", 1, "V"), ("sw", 1, "inverter state"))
(M_PSA, M_PSB, M_PRA, M_PRB, M_INT, M_VA, M_VB, M_SW) = INDUCTION_STATE.offsets()
M_CPSI, M_CT = M_INT, M_VA  # switching DTC reuses the averaged loop's slots for its comparators
M_TMEAN = M_SW  # averaged DTC: mean torque over the last sample (synchronously sampled currents)
M_TOFF = M_VB  # switching DTC: offset of the torque comparator's centre (mean-torque correction)
MEAN_TORQUE_TIME = 0.02  # s: time constant of the switching DTC's mean-torque correction
# DC: armature current, field current, armature and field PI integrals (same 8 slots).
DC_STATE = Blocks(("ia", 1, "A"), ("if", 1, "A"), ("ia_int", 1, "A·s"), ("if_int", 1, "A·s"))
(M_IA, M_IF, M_IA_INT, M_IF_INT) = DC_STATE.offsets()
N_MOTOR_STATE = union_size(INDUCTION_STATE, DC_STATE)
# Per-motor energy accumulators, J: electrical input, copper losses, shaft work.
MOTOR_ENERGY = Blocks(("input", 1, "J"), ("copper", 1, "J"), ("shaft", 1, "J"))
ME_INPUT, ME_COPPER, ME_SHAFT = MOTOR_ENERGY.offsets()
N_MOTOR_ENERGY = MOTOR_ENERGY.size

# Packed motor parameters.  Induction:
INDUCTION_PARAMS = Blocks(
    ("rs", 1, "Ω"), ("rr", 1, "Ω"), ("ls", 1, "H"), ("lr", 1, "H"), ("lm", 1, "H"), ("p", 1, "pole pairs"),
    ("vdc", 1, "V"), ("psi", 1, "V·s"), ("kv", 1, "-"), ("kp", 1, "-"), ("ti", 1, "s"), ("imax", 1, "A"),
    ("nsub", 1, "-"), ("fband", 1, "V·s"), ("tband", 1, "N·m"))
(D_RS, D_RR, D_LS, D_LR, D_LM, D_P, D_VDC, D_PSI, D_KV, D_KP, D_TI, D_IMAX, D_NSUB, D_FBAND,
 D_TBAND) = INDUCTION_PARAMS.offsets()
# DC (same vector, other meaning):
DC_PARAMS = Blocks(
    ("ra", 1, "Ω"), ("la", 1, "H"), ("rf", 1, "Ω"), ("lf", 1, "H"), ("km", 1, "H"), ("ifr", 1, "A"),
    ("ifmin", 1, "A"), ("va", 1, "V"), ("vf", 1, "V"), ("wbase", 1, "rad/s"), ("imax", 1, "A"),
    ("comm", 1, "-"), ("wca", 1, "rad/s"), ("wcf", 1, "rad/s"), ("nsub", 1, "-"))
(D_RA, D_LA, D_RF, D_LF, D_KM, D_IFR, D_IFMIN, D_VA, D_VF, D_DC_WBASE, D_DC_IMAX, D_COMM, D_WCA, D_WCF,
 D_DC_NSUB) = DC_PARAMS.offsets()
N_MOTOR_PARAMS = union_size(INDUCTION_PARAMS, DC_PARAMS)
