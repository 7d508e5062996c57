"""One resolver for versions and configs (issue 38 item 3): ``loco_env.config.resolve``."""
from __future__ import annotations

import gymnasium as gym
import pytest

import loco_env  # noqa: F401  (registers the env)
from loco_env.config import DEFAULTS, resolve, substep_for
from loco_env.env import LocoTractionEnv
from loco_env.params import DEFAULT_SUBSTEP, ModelParams
from loco_env.rollout import control_period_of
from loco_env.vector import LocoTractionVectorEnv
from loco_env.physics.integrators import integrator
from loco_env.versions import BENCHMARK_ENV_ID, FIRST, LATEST, VERSIONS


def test_latest_is_the_newest_registered_and_the_benchmark_has_its_own_name():
    assert LATEST == list(VERSIONS)[-1] == BENCHMARK_ENV_ID  # the benchmark is on the newest (issue 39)
    assert all(gym.spec(v).kwargs["version"] == v for v in VERSIONS)


def test_classes_built_directly_are_the_newest_version_and_say_so():
    for cfg in (LocoTractionEnv().config, LocoTractionVectorEnv(num_envs=2).config):
        assert cfg.version == LATEST
        assert cfg == resolve(LATEST)
    # **VERSIONS[id] on a class gives that version, not the class default
    assert LocoTractionEnv(**VERSIONS[FIRST]).config.params == DEFAULTS.params


@pytest.mark.parametrize("env_id", list(VERSIONS))
def test_the_config_reports_what_runs(env_id):
    cfg = resolve(env_id)
    made = gym.make(env_id).unwrapped.config
    assert made == cfg and cfg.version == env_id
    assert cfg.integrator == cfg.params.integrator == VERSIONS[env_id].get("integrator", "implicit_euler")
    assert cfg.friction_events == cfg.params.friction_events == VERSIONS[env_id].get("friction_events", "per_impulse")
    assert cfg.substep == cfg.params.substep == integrator(cfg.integrator).default_for(cfg.friction_events)
    assert cfg.drive == cfg.params.drive.kind == "envelope"


@pytest.mark.parametrize("period_ms", [1, 2, 5, 10, 20])
def test_every_integrator_serves_the_usual_control_periods(period_ms):
    period = period_ms * 1e-3
    for env_id in VERSIONS:
        cfg = resolve(env_id, control_period=period)
        h = cfg.params.substep
        assert h <= integrator(cfg.integrator).default_for(cfg.friction_events) * (1 + 1e-12)
        assert abs(period / h - round(period / h)) < 1e-9
        gym.make(env_id, control_period=period).reset(seed=0)


def test_substep_for_keeps_the_published_substep_where_it_divides():
    for h in DEFAULT_SUBSTEP.values():
        assert substep_for(0.01, h) is h  # the very float: v0-v3 unchanged bit for bit
    assert substep_for(0.005, 0.01 / 3) == 0.0025


def test_an_explicit_substep_that_does_not_divide_the_period_is_a_clear_error():
    with pytest.raises(ValueError, match="multiple of the substep"):
        LocoTractionEnv(**VERSIONS[FIRST], substep=0.3e-3)
    with pytest.raises(ValueError, match="multiple of the substep"):
        LocoTractionEnv(params=ModelParams(substep=0.3e-3), version=FIRST)


def test_unknown_ids_arguments_and_conflicting_versions_are_errors():
    with pytest.raises(ValueError, match="unknown env version 'LocoTraction-v9'"):
        resolve("LocoTraction-v9")
    with pytest.raises(ValueError, match="name one version"):
        resolve(FIRST, version=BENCHMARK_ENV_ID)
    with pytest.raises(TypeError, match="unknown LocoTraction argument"):
        resolve(FIRST, bogus=1)
    with pytest.raises(ValueError, match="unknown integrator 'rk4'"):
        resolve(FIRST, integrator="rk4")


def test_rollouts_name_their_version_and_read_the_period_from_the_resolver():
    """Tools and tests that pass env_kwargs without a version keep the base version (ROLLOUT_VERSION),
    not the class default; a named version is the one built."""
    from baselines.base import NotchOnly
    from loco_env.rollout import ROLLOUT_VERSION, rollout
    for kw, want in ((None, ROLLOUT_VERSION), (VERSIONS[BENCHMARK_ENV_ID], BENCHMARK_ENV_ID)):
        seen = []
        rollout([lambda env: (seen.append(env.config.version), NotchOnly(env))[1]], [0], 2, env_kwargs=kw)
        assert seen == [want]
    assert ROLLOUT_VERSION == FIRST != LATEST
    assert control_period_of({"control_period": 0.005}) == 0.005
    assert control_period_of({"version": LATEST, "drive": "induction_dtc"}) == resolve(LATEST).control_period
