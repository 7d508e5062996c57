"""Linear multibody part of the 21-DOF model: M, K, C, static loads, modes.

The equations of motion (docs/model.md §2) are written as spring–damper
elements whose deflection is a linear combination g·q of the generalised
coordinates, so K = Σ k g gᵀ and C = Σ c g gᵀ are symmetric by construction
(the printed Paper D Appendix B has sign slips that make K non-symmetric; the
element form below uses its geometry with one consistent sign convention).

Generalised coordinates (thesis eq. 3.1 order), x forward, z up, pitch θ
positive nose-up, wheel spin φ positive when rolling forward:
    0 x_c  1 z_c  2 θ_c  3 x_b1 4 z_b1 5 θ_b1 6 x_b2 7 z_b2 8 θ_b2
    9+2j z_w(j+1)   10+2j φ_w(j+1)   (j = 0…5)
    21 x_t (train, only with the spring coupler)

Elements (per bogie k, axle j of bogie k at lever l_j = +L2, 0, −L2):
    secondary longitudinal  δ = x_c + L_ch θ_c − x_bk
    secondary vertical      δ = z_c ± L1 θ_c − z_bk      (+ front bogie)
    primary vertical        δ = z_bk + l_j θ_bk − z_wj
    wheel–rail vertical     δ = z_wj
    coupler (optional)      δ = x_c + h_cp θ_c − x_t
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from threadpoolctl import threadpool_limits

from ..params import GRAVITY, ModelParams

N_AXLES = 6
# Index of each generalised coordinate (the order above); the kernel, the physics layer and
# the reference use these, never literal offsets.
BODY_X, BODY_Z, BODY_THETA = 0, 1, 2
BOGIE_X0, BOGIE_Z0, BOGIE_THETA0, BOGIE_STRIDE = 3, 4, 5, 3     # bogie k: BOGIE_X0 + BOGIE_STRIDE k, ...
WHEEL_Z0, SPIN0, AXLE_STRIDE = 9, 10, 2                          # axle j: WHEEL_Z0 + AXLE_STRIDE j, ...
BASE_DOF_NAMES: tuple[str, ...] = (
    "x_c", "z_c", "theta_c", "x_b1", "z_b1", "theta_b1", "x_b2", "z_b2", "theta_b2",
    *[n for j in range(1, 7) for n in (f"z_w{j}", f"phi_w{j}")],
)
SPIN_DOFS: tuple[int, ...] = tuple(SPIN0 + AXLE_STRIDE * j for j in range(N_AXLES))
WHEEL_Z_DOFS: tuple[int, ...] = tuple(WHEEL_Z0 + AXLE_STRIDE * j for j in range(N_AXLES))
BOGIE_X_DOFS: tuple[int, ...] = tuple(BOGIE_X0 + BOGIE_STRIDE * k for k in range(2))
BOGIE_Z_DOFS: tuple[int, ...] = tuple(BOGIE_Z0 + BOGIE_STRIDE * k for k in range(2))
BOGIE_THETA_DOFS: tuple[int, ...] = tuple(BOGIE_THETA0 + BOGIE_STRIDE * k for k in range(2))
TRAIN_DOF = 21
MODE_FAMILIES: dict[str, tuple[str, ...]] = {
    "body longitudinal": ("x_c", "x_t"), "body vertical": ("z_c",), "body pitch": ("theta_c",),
    "bogie longitudinal": ("x_b1", "x_b2"), "bogie vertical": ("z_b1", "z_b2"), "bogie pitch": ("theta_b1", "theta_b2"),
    "wheelset vertical": tuple(f"z_w{j}" for j in range(1, 7))}
"""Mode family → its coordinates; a mode belongs to the family holding the largest share of its kinetic
energy (``ModalResult.family``), as the thesis' modal tables name modes ("Bogie 1 pitching", ...)."""


def axle_levers(p: ModelParams) -> tuple[float, float, float]:
    """Longitudinal lever of axles 1–3 (and 4–6) from their bogie centre, m."""
    L2 = p.loco.axle_spacing
    return (L2, 0.0, -L2)


@dataclass(frozen=True)
class Matrices:
    """Mass (diagonal), stiffness and damping of all DOFs."""

    dof_names: tuple[str, ...]
    mass: np.ndarray  # (n,) kg or kg·m²
    K: np.ndarray  # (n, n)
    C: np.ndarray  # (n, n)

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def flex_dofs(self) -> np.ndarray:
        """All DOFs but the six wheel spins (those carry no spring: thesis A_modal)."""
        return np.array([i for i in range(self.n_dof) if i not in SPIN_DOFS], dtype=np.int64)


def assemble(p: ModelParams) -> Matrices:
    """Assemble M, K, C (thesis eq. 3.3–3.4, Paper D App. B) for parameters ``p``."""
    lo, tr = p.loco, p.train
    spring = tr.coupler == "spring"
    names = BASE_DOF_NAMES + (("x_t",) if spring else ())
    n = len(names)
    mass = np.empty(n)
    mass[BODY_X] = lo.body_mass + (0.0 if spring else tr.mass)  # rigid coupler: train moves with x_c
    mass[BODY_Z], mass[BODY_THETA] = lo.body_mass, lo.body_pitch_inertia
    for k in range(2):
        mass[BOGIE_X_DOFS[k]] = lo.bogie_mass + 3 * lo.wheelset_mass  # wheelsets ride longitudinally with the bogie
        mass[BOGIE_Z_DOFS[k]] = lo.bogie_mass
        mass[BOGIE_THETA_DOFS[k]] = lo.bogie_pitch_inertia
    for j in range(N_AXLES):
        mass[WHEEL_Z_DOFS[j]] = lo.wheelset_mass
        mass[SPIN_DOFS[j]] = lo.axle_inertia
    if spring:
        mass[TRAIN_DOF] = tr.mass

    K = np.zeros((n, n))
    C = np.zeros((n, n))

    def element(g: dict[int, float], k: float, c: float) -> None:
        idx = np.array(list(g))
        val = np.array(list(g.values()))
        K[np.ix_(idx, idx)] += k * np.outer(val, val)
        C[np.ix_(idx, idx)] += c * np.outer(val, val)

    L1, Lch = lo.half_bogie_distance, lo.body_pivot_drop
    for k, side in enumerate((1.0, -1.0)):
        xb, zb, tb = BOGIE_X_DOFS[k], BOGIE_Z_DOFS[k], BOGIE_THETA_DOFS[k]
        element({BODY_X: 1.0, BODY_THETA: Lch, xb: -1.0}, lo.secondary_longitudinal_stiffness,
                lo.secondary_longitudinal_damping)
        element({BODY_Z: 1.0, BODY_THETA: side * L1, zb: -1.0}, lo.secondary_vertical_stiffness, lo.secondary_vertical_damping)
        for i, lever in enumerate(axle_levers(p)):
            zw = WHEEL_Z_DOFS[3 * k + i]
            element({zb: 1.0, tb: lever, zw: -1.0}, lo.primary_stiffness, lo.primary_damping)
            element({zw: 1.0}, lo.contact_stiffness, lo.contact_damping)
    if spring:
        element({BODY_X: 1.0, BODY_THETA: tr.coupler_drop, TRAIN_DOF: -1.0}, tr.coupler_stiffness, tr.coupler_damping)
    return Matrices(names, mass, K, C)


def input_matrix(p: ModelParams, m: Matrices | None = None) -> np.ndarray:
    """B_m of ẋ = A x + B_m u (Paper D App. A) for u = the six axle creep forces, N.

    State x = [q, q̇] of all DOFs.  A force F_j accelerates bogie k's x (1/m_bx),
    pitches it with the rail-force lever (``LocomotiveParams.rail_force_lever``: L_bh as in App. A,
    or r_w + L_bh for the 'app_b' form) and decelerates wheel spin j (−r_w/I_w).
    App. A prints 1/M_b where its App. B has m_b + 3 m_w; we use the latter.
    """
    m = m or assemble(p)
    n = m.n_dof
    B = np.zeros((2 * n, N_AXLES))
    for j in range(N_AXLES):
        k = j // 3
        B[n + BOGIE_X_DOFS[k], j] = 1.0 / m.mass[BOGIE_X_DOFS[k]]
        B[n + BOGIE_THETA_DOFS[k], j] = p.loco.rail_force_lever / m.mass[BOGIE_THETA_DOFS[k]]
        B[n + SPIN_DOFS[j], j] = -p.loco.wheel_radius / m.mass[SPIN_DOFS[j]]
    return B


def static_wheel_loads(p: ModelParams, m: Matrices | None = None) -> np.ndarray:
    """Static normal load of each axle, N, from gravity on the assembled K.

    Solves K z = f_g on the vertical/pitch DOFs (longitudinal DOFs held) and
    returns the compression k_r·(−z_w) of each wheel–rail spring.
    """
    m = m or assemble(p)
    lo = p.loco
    vert = [1, 2, 4, 5, 7, 8, *WHEEL_Z_DOFS]
    f = np.zeros(m.n_dof)
    f[1] = -lo.body_mass * GRAVITY
    f[4] = f[7] = -lo.bogie_mass * GRAVITY
    f[list(WHEEL_Z_DOFS)] = -lo.wheelset_mass * GRAVITY
    with threadpool_limits(limits=1, user_api="blas"):  # bit for bit whatever the BLAS threads (transition_matrices)
        z = np.linalg.solve(m.K[np.ix_(vert, vert)], f[vert])
    z_full = np.zeros(m.n_dof)
    z_full[vert] = z
    return -lo.contact_stiffness * z_full[list(WHEEL_Z_DOFS)]


def quasi_static_axle_loads(p: ModelParams, axle_forces, acceleration: float = 0.0,
                            static_loads: np.ndarray | None = None) -> np.ndarray:
    """Axle normal loads, N (…, 6), under steady tractive forces ``axle_forces`` (N, …, 6) at a
    constant ``acceleration`` (m/s²) of the whole train: the static loads plus the weight transfer
    (docs/model.md §2a).  Per bogie k with rail forces ΣF_k:

        bogie pitch moment  M_k = (L_r + ρ r_w) ΣF_k + ρ 3 I_w a / r_w      (rail force + motor reaction;
                                                                         L_r = L_bh, or r_w + L_bh for 'app_b')
        pivot force         P_k = ΣF_k − (m_b + 3 m_w) a                   (acts L_ch below the body centre)
        body pitch moment   M_c = L_ch (P_1 + P_2) − h_cp D                (D: drawbar force, spring coupler only)
        ΔN_j = −l_j M_k / (2 L2²) ∓ M_c / (6 L1)     (l_j = +L2, 0, −L2; − front bogie, + rear)

    exact for the model's linear statics (three equal primary/contact chains under a rigid bogie,
    equal secondary springs at ±L1); the wheelset spin inertia's torque is the ρ 3 I_w a / r_w term.
    ``static_loads`` (6,) N: pass ``static_wheel_loads(p)`` when calling repeatedly (it assembles K)."""
    lo, tr = p.loco, p.train
    f = np.asarray(axle_forces, dtype=float)
    rho = lo.motor_reaction
    L1, L2 = lo.half_bogie_distance, lo.axle_spacing
    levers = np.array(axle_levers(p) * 2)
    n0 = static_wheel_loads(p) if static_loads is None else np.asarray(static_loads, dtype=float)
    out = np.broadcast_to(n0, f.shape).copy()
    pivot = np.zeros(f.shape[:-1])
    for k in range(2):
        fk = f[..., 3 * k:3 * k + 3].sum(axis=-1)
        m_k = (lo.rail_force_lever + rho * lo.wheel_radius) * fk + rho * 3 * lo.axle_inertia * acceleration / lo.wheel_radius
        out[..., 3 * k:3 * k + 3] -= levers[3 * k:3 * k + 3] * m_k[..., None] / (2 * L2 ** 2)
        pivot = pivot + fk - (lo.bogie_mass + 3 * lo.wheelset_mass) * acceleration
    m_c = lo.body_pivot_drop * pivot
    if tr.coupler == "spring":
        m_c = m_c - tr.coupler_drop * (f.sum(axis=-1) - lo.total_mass * acceleration)
    out[..., :3] -= (m_c / (6 * L1))[..., None]
    out[..., 3:] += (m_c / (6 * L1))[..., None]
    return out


def state_matrix(m: Matrices) -> np.ndarray:
    """A of ẋ = A x on the flexible DOFs (spins removed): thesis A_modal."""
    f = m.flex_dofs
    n = f.size
    minv = 1.0 / m.mass[f]
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -minv[:, None] * m.K[np.ix_(f, f)]
    A[n:, n:] = -minv[:, None] * m.C[np.ix_(f, f)]
    return A


def contact_speed_rows(m: Matrices, lever: float) -> np.ndarray:
    """(4, 2nf): row k (0, 1) maps the flexible state (q, v) to the linear flow's acceleration of bogie
    k's contact speed V_b = ẋ_b + L θ̇_b (L = ``lever``, m), m/s²: rows of A (``state_matrix``); row
    2 + k starts with that acceleration's derivatives by the bogie's own ẋ_b (1/s) and θ̇_b (m/s)."""
    A = state_matrix(m)
    f = list(m.flex_dofs)
    n = len(f)
    rows = np.zeros((4, 2 * n))
    for k in range(2):
        ix, it = n + f.index(BOGIE_X0 + BOGIE_STRIDE * k), n + f.index(BOGIE_THETA0 + BOGIE_STRIDE * k)
        rows[k] = A[ix] + lever * A[it]
        rows[2 + k, :2] = rows[k, ix], rows[k, it]
    return rows


def body_acceleration_row(m: Matrices) -> np.ndarray:
    """(2nf,): maps the flexible state (q, v) to the linear flow's acceleration of the car body's
    surge, m/s² (a row of A, ``state_matrix``): the speed trigger's rate (``step/events.py``)."""
    return state_matrix(m)[len(m.flex_dofs) + list(m.flex_dofs).index(BODY_X)]


def transition_matrices(m: Matrices, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation Φ(h) = exp(A h) and Φ(h/2) of the spring–damper flow.

    On one BLAS thread: expm's matrix products split their sums by the BLAS thread count, so Φ's last
    bits (and every trajectory after them) would change with OMP_NUM_THREADS or the number of cores."""
    A = state_matrix(m)
    with threadpool_limits(limits=1, user_api="blas"):
        return scipy.linalg.expm(A * h), scipy.linalg.expm(A * (0.5 * h))


@dataclass(frozen=True)
class ModalResult:
    """Eigen-analysis of A_modal (thesis §3.2.1).

    Oscillatory modes (conjugate pairs merged, sorted by frequency) and the
    number of rigid-body modes (a pair of zero eigenvalues each).
    """

    eigenvalues: np.ndarray  # complex, Im > 0, 1/s
    frequency_hz: np.ndarray  # damped frequency Im λ / 2π
    damping_ratio: np.ndarray  # −Re λ / |λ|
    decay_rate: np.ndarray  # −Re λ, 1/s
    mode_shapes: np.ndarray  # (n_flex_dof, n_modes) displacement part, max-abs normalised
    dof_names: tuple[str, ...]
    real_eigenvalues: np.ndarray  # non-oscillatory eigenvalues, 1/s (zeros = rigid-body motion)
    rigid_body_modes: int
    masses: np.ndarray  # (n_flex_dof,) mass or inertia of each coordinate, kg or kg·m²

    def family(self, mode: int) -> str:
        """The ``MODE_FAMILIES`` name of ``mode``: the family holding the largest share of its kinetic
        energy Σ m_i |φ_i|² (units-free, unlike the largest amplitude, which mixes m and rad)."""
        energy = self.masses * np.abs(self.mode_shapes[:, mode]) ** 2
        shares = {name: sum(float(energy[i]) for i, d in enumerate(self.dof_names) if d in dofs)
                  for name, dofs in MODE_FAMILIES.items()}
        return max(shares, key=shares.get)

    def families(self) -> dict[str, list[complex]]:
        """Family → the eigenvalues (Im > 0, 1/s) of its modes, in frequency order."""
        out: dict[str, list[complex]] = {}
        for k in range(self.eigenvalues.size):
            out.setdefault(self.family(k), []).append(complex(self.eigenvalues[k]))
        return out

    def dominant_dofs(self, mode: int, k: int = 3) -> list[str]:
        """Names of the k DOFs with the largest amplitude in ``mode``."""
        order = np.argsort(np.abs(self.mode_shapes[:, mode]))[::-1][:k]
        return [self.dof_names[i] for i in order]


def modal_analysis(p: ModelParams | None = None) -> ModalResult:
    """Eigenvalues, damped frequencies, damping ratios and mode shapes of A_modal."""
    p = p or ModelParams()
    m = assemble(p)
    A = state_matrix(m)
    lam, vec = np.linalg.eig(A)
    n = m.flex_dofs.size
    scale = np.max(np.abs(lam))
    osc = lam.imag > 1e-9 * scale
    real = np.abs(lam.imag) <= 1e-9 * scale
    lam_r = np.sort(lam[real].real)
    rigid = int(np.sum(np.abs(lam_r) < 1e-8 * scale)) // 2
    lam, vec = lam[osc], vec[:n, osc]
    order = np.argsort(lam.imag)
    lam, vec = lam[order], vec[:, order]
    shapes = vec / np.max(np.abs(vec), axis=0, keepdims=True)
    return ModalResult(lam, lam.imag / (2 * np.pi), -lam.real / np.abs(lam), -lam.real, shapes,
                       tuple(m.dof_names[i] for i in m.flex_dofs), lam_r, rigid, m.mass[m.flex_dofs])
