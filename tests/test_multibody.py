import numpy as np
import pytest
import scipy.linalg

import loco_env as le
from loco_env.physics.multibody import assemble, state_matrix, static_wheel_loads, transition_matrices


@pytest.mark.parametrize("coupler", ["rigid", "spring"])
def test_matrices_symmetric_and_semidefinite(coupler):
    m = assemble(le.ModelParams(train=le.TrainParams(coupler=coupler, coupler_drop=0.5)))
    assert m.n_dof == (21 if coupler == "rigid" else 22)
    np.testing.assert_array_equal(m.K, m.K.T)
    np.testing.assert_array_equal(m.C, m.C.T)
    assert np.linalg.eigvalsh(m.K).min() > -1e-6 * np.abs(m.K).max()
    assert np.all(m.mass > 0)


def test_static_loads_sum_to_weight_and_are_symmetric():
    p = le.ModelParams()
    loads = static_wheel_loads(p)
    assert loads.sum() == pytest.approx(p.loco.weight, rel=1e-12)
    np.testing.assert_allclose(loads, p.loco.weight / 6, rtol=1e-9)


def test_static_loads_follow_an_asymmetric_mass():
    # a heavier body moves no load between bogies (symmetric geometry) but all of it to the rail
    p = le.ModelParams(loco=le.LocomotiveParams(total_mass=150_000.0))
    assert static_wheel_loads(p).sum() == pytest.approx(150_000 * 9.81)


def test_modal_analysis_stable_with_one_rigid_body_mode():
    r = le.modal_analysis()
    assert r.rigid_body_modes == 1
    assert np.all(r.decay_rate > 0)
    assert np.all((r.damping_ratio > 0) & (r.damping_ratio < 1))
    assert len(r.frequency_hz) == 14  # 15 flexible DOFs minus the rigid longitudinal motion
    # the six highest modes are the wheelset vertical family (thesis Table 5 modes 7–12)
    for i in range(8, 14):
        assert r.dominant_dofs(i, 1)[0].startswith("z_w")
    assert np.all(r.frequency_hz[8:] > 100)
    # body pitch lies near Paper C/D's 1.8 Hz
    pitch = [i for i in range(14) if r.dominant_dofs(i, 1)[0] == "theta_c"]
    assert len(pitch) == 1 and r.frequency_hz[pitch[0]] == pytest.approx(1.8, abs=0.1)


def test_transition_matrix_is_the_matrix_exponential():
    p = le.ModelParams()
    m = assemble(p)
    phi, phi_half = transition_matrices(m, p.substep)
    A = state_matrix(m)
    np.testing.assert_allclose(phi, scipy.linalg.expm(A * p.substep), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(phi_half @ phi_half, phi, rtol=1e-10, atol=1e-12)


def test_input_matrix_follows_paper_d_appendix_a():
    from loco_env.physics.multibody import input_matrix
    p = le.ModelParams()
    B = input_matrix(p)
    assert B.shape == (42, 6)
    assert np.all(B[:24] == 0)  # positions and body rows carry no tractive input
    n = 21
    mbx = p.loco.bogie_mass + 3 * p.loco.wheelset_mass
    for j in range(6):
        k = j // 3
        col = np.zeros(42)
        col[n + 3 + 3 * k] = 1 / mbx
        col[n + 5 + 3 * k] = p.loco.bogie_rail_drop / p.loco.bogie_pitch_inertia
        col[n + 10 + 2 * j] = -p.loco.wheel_radius / p.loco.axle_inertia
        np.testing.assert_allclose(B[:, j], col)


def test_kernel_impulse_matches_input_matrix():
    # one substep's velocity change from the creep forces equals h B_m u
    from loco_env.physics.multibody import input_matrix
    from loco_env.physics.layout import pack_model, initial_state
    from loco_env.physics import kernel
    from loco_env.track import FrictionMap
    p = le.ModelParams()
    pm = pack_model(p)
    x = initial_state(pm, 5.0)
    x[21 + 10:21 + 22:2] *= 1.01  # 1 % creep on every axle
    fpos, fpar = FrictionMap.uniform("dry").packed(p.wear)
    from loco_env.physics.layout import N_OUT
    out = np.zeros((N_OUT, 6))  # the kernel writes every output row: a smaller array is a heap overrun
    y = x.copy()
    kernel._impulse(y, 21, np.zeros(6), 0, pm.P, pm.mdiag, fpos, fpar, 0.0, 0, 0.0, np.empty(kernel.N_SCRATCH),
                    np.empty(6, np.int64), out, True)
    dv = (y - x)[:42]
    np.testing.assert_allclose(dv, p.substep * input_matrix(p) @ out[1], rtol=1e-9, atol=1e-12)


def test_transition_matrices_do_not_depend_on_the_blas_threads():
    """Φ(h) bit for bit under one or several BLAS threads (expm's products would otherwise split their
    sums by thread count, and every trajectory would change with OMP_NUM_THREADS or the core count)."""
    from threadpoolctl import threadpool_limits
    m = assemble(le.ModelParams())
    out = []
    for threads in (1, 2, 4):
        with threadpool_limits(limits=threads, user_api="blas"):
            out.append(transition_matrices(m, 5e-3))
    for phi in out[1:]:
        assert all(np.array_equal(a, b) for a, b in zip(out[0], phi))
