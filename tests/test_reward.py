"""The reward formula's two implementations (loco_env/reward.py): compiled for the env step and
NumPy for scripts, equal on random and edge inputs; its named terms (``REWARD_TERMS``), whose
weighted sum is the env's reward and each of which ``info`` carries; the quasi-static optimum it
shares, and the tables computed from it."""
import inspect
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import loco_env as le
from loco_env.params import CONDITIONS
from loco_env.reward import (DEFAULT_WEAR_WEIGHT, EXCESS_FACTOR, MIN_ENVELOPE_FORCE, REWARD_OUTPUTS, REWARD_TERMS,
                             axle_rewards, pack, quasi_static_optimum, reward_terms, reward_terms_numpy,
                             term_weights, terms_markdown, weighted_sum)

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
    assert got.shape == (b, len(REWARD_OUTPUTS))
    for k, name in enumerate(REWARD_OUTPUTS):
        np.testing.assert_allclose(got[:, k], ref[name], rtol=1e-14, atol=0.0, err_msg=name)
    assert np.all(got[4:7, 0] == 0.0) and got[7, 0] != 0.0
    assert np.any(ref["wear_excess"] > 0) and np.any(ref["wear_excess"] == 0)  # both branches of the excess
    np.testing.assert_allclose(axle_rewards(force, pd, env, DEFAULT_WEAR_WEIGHT, THRESHOLD).sum(axis=1),
                               ref["reward"], rtol=1e-12)
    # the reward the compiled step returns (traction + reward_wear) is the weighted sum of the terms
    np.testing.assert_allclose(got[:, 0] + got[:, 2], ref["reward"], rtol=1e-14, atol=0.0)
    np.testing.assert_allclose(weighted_sum(ref, DEFAULT_WEAR_WEIGHT), ref["reward"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ref["wear"], ref["wear_base"] + EXCESS_FACTOR * ref["wear_excess"], rtol=1e-14)


def test_the_term_table():
    """One table of the terms: distinct names and info keys, each one an output of the compiled
    step, the weights of the module docstring's formula, and docs/environment.md's table."""
    assert [t.name for t in REWARD_TERMS] == ["traction", "wear", "excess", "cost"]
    assert len({t.info_key for t in REWARD_TERMS}) == len(REWARD_TERMS)
    assert {t.info_key for t in REWARD_TERMS} <= set(REWARD_OUTPUTS)
    w = 0.7
    assert term_weights(w) == {"traction": 1.0, "wear": -w, "excess": -EXCESS_FACTOR * w, "cost": 0.0}
    assert [t.weight_text for t in REWARD_TERMS] == ["1", "−wear_weight", "−3 · wear_weight", "0"]
    docs = (Path(__file__).resolve().parents[1] / "docs" / "environment.md").read_text()
    assert terms_markdown() in docs, "docs/environment.md: paste loco_env.reward.terms_markdown()"
    from loco_env.env import LocoTractionEnv
    rewards_section = inspect.getdoc(LocoTractionEnv).split("## Rewards")[1].split("## ")[0]
    assert all(f"``{t.info_key}``" in rewards_section for t in REWARD_TERMS)


@pytest.mark.parametrize("env_id", ["LocoTraction-v0", "LocoTraction-v1"])
def test_weighted_terms_are_the_env_reward(env_id):
    """On a rollout with random actions (oil, so the excess term is exercised): every term is in
    ``info`` and Σ_k weight_k · info[term_k] is the env's reward to rounding, for the single and
    the vector env (on its steps that are not NEXT_STEP resets, whose reward is 0)."""
    w = 0.3
    env = gym.make(env_id, wear_weight=w)
    env.action_space.seed(1)
    options = {"friction": [(0.0, "oil")], "initial_speed": 20 / 3.6, "notch": 8}
    _, info = env.reset(seed=7, options=options)
    assert all(t.info_key in info for t in REWARD_TERMS)
    excess = 0
    for _ in range(25):
        _, r, _, _, info = env.step(env.action_space.sample())
        assert all(t.info_key in info for t in REWARD_TERMS)
        assert float(weighted_sum(info, w)) == pytest.approx(r, rel=1e-12, abs=1e-12)
        assert info["wear"] == pytest.approx(info["wear_base"] + EXCESS_FACTOR * info["wear_excess"], rel=1e-12)
        excess += info["wear_excess"] > 0
    assert excess > 5
    venv = gym.make_vec(env_id, num_envs=3, wear_weight=w, max_episode_steps=4)
    venv.action_space.seed(2)
    venv.reset(seed=5)
    resetting = np.zeros(3, bool)
    for _ in range(6):  # through an autoreset
        _, r, term, trunc, info = venv.step(venv.action_space.sample())
        step = ~resetting
        np.testing.assert_allclose(weighted_sum(info, w)[step], r[step], rtol=1e-12, atol=1e-12)
        resetting = term | trunc
    assert not resetting.any() and step.all()


def test_reward_regimes_table_is_the_documented_one():
    """``python -m loco_env.tools.reward_regimes`` computes from ``reward.axle_rewards``; its table
    is docs/environment.md's "What the reward pays for" verbatim."""
    from loco_env.tools.reward_regimes import markdown, regimes
    docs = (Path(__file__).resolve().parents[1] / "docs" / "environment.md").read_text()
    assert markdown(regimes()) in docs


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
