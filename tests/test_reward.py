"""The reward formula's two implementations (loco_env/reward.py): compiled for the env step and
NumPy for scripts, equal on random and edge inputs; the quasi-static optimum it shares."""
import numpy as np

import loco_env as le
from loco_env.params import CONDITIONS
from loco_env.reward import (DEFAULT_WEAR_WEIGHT, MIN_ENVELOPE_FORCE, axle_rewards, pack, quasi_static_optimum,
                             reward_terms, reward_terms_numpy)

THRESHOLD = le.ModelParams().wear.type3_power_density


def test_compiled_and_numpy_reward_terms_agree():
    rng = np.random.default_rng(3)
    b = 64
    force = rng.uniform(-5e4, 1.2e5, (b, 6))
    pd = rng.uniform(0.0, 120.0, (b, 6))
    pd[:4] = THRESHOLD  # exactly at the threshold: not counted as above
    env = rng.uniform(-7e5, 7e5, b)
    env[4:8] = [0.0, MIN_ENVELOPE_FORCE * 0.999, -MIN_ENVELOPE_FORCE * 0.999, MIN_ENVELOPE_FORCE]  # coasting
    ref = reward_terms_numpy(force, pd, env, DEFAULT_WEAR_WEIGHT, THRESHOLD)
    rp = pack(DEFAULT_WEAR_WEIGHT, THRESHOLD)
    got = np.array([reward_terms(force[i], pd[i], env[i], rp) for i in range(b)])
    for k, name in enumerate(("traction", "wear", "reward_wear", "cost")):
        np.testing.assert_allclose(got[:, k], ref[name], rtol=1e-14, atol=0.0, err_msg=name)
    assert np.all(got[4:7, 0] == 0.0) and got[7, 0] != 0.0
    np.testing.assert_allclose(axle_rewards(force, pd, env, DEFAULT_WEAR_WEIGHT, THRESHOLD).sum(axis=1),
                               ref["reward"], rtol=1e-12)


def test_quasi_static_optimum_is_the_best_feasible_point():
    """Brute force on a coarse grid: no feasible creep scores higher than the optimum."""
    p = le.ModelParams()
    creep = np.linspace(0.0, 0.2, 401)[1:]
    q = np.array([p.loco.weight / 6])
    for cond in ("dry", "wet", "oil"):
        v = np.array([3.0])
        opt = quasi_static_optimum(creep, v[:, None], q[:, None], CONDITIONS[cond], 8, DEFAULT_WEAR_WEIGHT, p)
        assert opt.binds[0] == 0.0  # at 3 m/s the envelope share exceeds the adhesion peak on these
        from loco_env.physics.contact import polach_force_numpy
        from loco_env.physics.drive import tractive_envelope_numpy
        f = 2 * polach_force_numpy(creep, v[0], q[0] / 2, CONDITIONS[cond], p.contact)
        f_env = float(tractive_envelope_numpy(v, 8, p.drive)[0])
        pd = np.abs(0.5 * f * creep * v[0]) / p.contact.nominal_area_mm2
        r = axle_rewards(f[:, None] * np.ones((1, 6)), pd[:, None] * np.ones((1, 6)), np.full(creep.size, f_env),
                         DEFAULT_WEAR_WEIGHT, THRESHOLD)[:, 0]
        feasible = f <= f_env / 6
        j = int(np.argmax(np.where(feasible, r, -np.inf)))
        assert opt.creep[0] == creep[j] and opt.force[0] == f[j], cond
