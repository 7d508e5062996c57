"""The named locomotive parameter sets, their fits to the thesis' eigenvalues, and the env versions."""
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

import loco_env as le
from loco_env.params import PARAMETER_SETS, LocomotiveParams, ModelParams
from loco_env.physics.multibody import modal_analysis
from loco_env.task import TaskConfig
from loco_env.tools import suspension_fit
from loco_env.versions import BENCHMARK_ENV_ID, FIRST, VERSIONS, version_kwargs


@pytest.mark.parametrize("name", sorted(suspension_fit.FITS))
def test_stored_sets_are_the_fit_rounded(name):
    """params.py stores what the fit gives (4 digits): re-run it; the stored set hits the printed eigenvalue."""
    stored = PARAMETER_SETS[name].overrides
    fitted = suspension_fit.fit(name)
    assert set(fitted) == set(stored)
    assert suspension_fit.rounded(fitted) == stored
    f = suspension_fit.FITS[name]
    lam = suspension_fit.bogie_pitch(LocomotiveParams.preset(name))
    assert abs(lam.real - f.target.real) < 1e-3 * abs(f.target)  # decay rate to 0.1 % of |λ|
    if not f.decay_only:
        assert abs(lam.imag - f.target.imag) < 1e-3 * abs(f.target)


def test_table1_is_the_default_and_v0():
    assert LocomotiveParams.preset("table1") == LocomotiveParams()
    assert TaskConfig().params == ModelParams()
    assert VERSIONS[FIRST] == {"version": FIRST}
    env = gym.make(FIRST)
    assert env.unwrapped.config.params.loco == LocomotiveParams()


def test_v1_is_registered_with_the_realistic_set_and_the_bogie_pitch_of_papers_c_d():
    assert BENCHMARK_ENV_ID == le.ENV_ID == "LocoTraction-v4"  # the benchmark's version carries v1's plant
    v1 = "LocoTraction-v1"
    assert version_kwargs(v1) == {"version": v1, "parameter_set": "realistic"}
    assert version_kwargs(BENCHMARK_ENV_ID)["parameter_set"] == "realistic"
    env = gym.make(v1)
    loco = env.unwrapped.config.params.loco
    assert loco == LocomotiveParams.preset("realistic") and loco != LocomotiveParams()
    for env_id in (v1, BENCHMARK_ENV_ID):
        venv = gym.make_vec(env_id, num_envs=2)
        assert venv.unwrapped.config.params.loco == loco
    lam = modal_analysis(ModelParams(loco=loco)).families()["bogie pitch"][0]
    assert lam.imag / (2 * np.pi) == pytest.approx(3.31, abs=0.01)  # Papers C/D: 3.3 Hz, −1.7 ± 20.8i
    assert -lam.real / abs(lam) == pytest.approx(0.081, abs=0.002)
    # Table 1 literally: the 14-Hz bogie pitch at ζ = 0.005 the issue names
    lam0 = modal_analysis(ModelParams()).families()["bogie pitch"][0]
    assert lam0.imag / (2 * np.pi) == pytest.approx(14.1, abs=0.05) and -lam0.real / abs(lam0) < 0.006


def test_parameter_set_argument_and_its_errors():
    assert TaskConfig(parameter_set="modal").params.loco.primary_damping == PARAMETER_SETS["modal"].overrides["primary_damping"]
    # a params with a default locomotive takes the set; the set does not overwrite a customised one silently
    p = replace(ModelParams(), substep=0.25e-3)
    assert TaskConfig(params=p, parameter_set="realistic").params.substep == 0.25e-3
    custom = replace(ModelParams(), loco=replace(LocomotiveParams(), primary_damping=5e4))
    with pytest.raises(ValueError, match="parameter_set='realistic' would replace the locomotive"):
        TaskConfig(params=custom, parameter_set="realistic")
    env = gym.make(BENCHMARK_ENV_ID, params=custom, parameter_set=None)  # the way out the error names
    assert env.unwrapped.config.params.loco.primary_damping == 5e4
    with pytest.raises(ValueError, match="unknown parameter set 'tabel1'"):
        gym.make(FIRST, parameter_set="tabel1")
    with pytest.raises(ValueError, match="unknown env version"):
        version_kwargs("LocoTraction-v9")


def test_motor_reaction_is_a_number_in_0_1_and_the_lever_form_is_checked():
    assert LocomotiveParams(motor_reaction=True).motor_reaction == 1.0  # the old boolean reads as 1/0
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="motor_reaction"):
            LocomotiveParams(motor_reaction=bad)
    with pytest.raises(ValueError, match="rail_force_lever_form='app_c'"):
        LocomotiveParams(rail_force_lever_form="app_c")
    lo = LocomotiveParams(rail_force_lever_form="app_b")
    assert lo.rail_force_lever == pytest.approx(lo.bogie_rail_drop + lo.wheel_radius)
    assert LocomotiveParams().rail_force_lever == LocomotiveParams().bogie_rail_drop


def test_app_b_form_runs_and_matches_rho_1_weight_transfer_dynamically():
    """App. B's printed lever with ρ = 0 and App. A's with ρ = 1 give the same steady weight transfer
    (quasi-statically T = F r_w) on the simulator, not only in the formula."""
    from loco_env.track import FrictionMap
    loads = {}
    for rho, form in ((1.0, "app_a"), (0.0, "app_b")):
        p = ModelParams(loco=replace(LocomotiveParams.preset("realistic"), motor_reaction=rho, rail_force_lever_form=form))
        sim = le.Simulator(p, FrictionMap.uniform("dry"))
        sim.reset(20 / 3.6, 6)
        rows = []
        for _ in range(400):
            sim.step()
            rows.append(sim.normal_load.copy())
        loads[form] = np.mean(rows[200:], axis=0)
    static = le.physics.multibody.static_wheel_loads(ModelParams())
    assert np.max(np.abs(loads["app_a"] - static)) > 20e3  # a real transfer is compared
    np.testing.assert_allclose(loads["app_b"], loads["app_a"], atol=2e3)


def test_report_tables_name_every_set():
    text = suspension_fit.report()
    for name in PARAMETER_SETS:
        assert f"`{name}`" in text
    for table in suspension_fit.THESIS_TABLES:
        assert table in text


@pytest.mark.parametrize("name", sorted(PARAMETER_SETS))
def test_every_set_has_the_thesis_mode_families(name):
    """Named by kinetic-energy share, every set has one body vertical and one body pitch mode, two of each
    bogie family and six wheelset modes (the amplitude rule, m against rad, misnamed the soft sets' body pitch)."""
    fam = modal_analysis(ModelParams.preset(name)).families()
    counts = {k: len(v) for k, v in fam.items()}
    assert counts == {"body vertical": 1, "body pitch": 1, "bogie longitudinal": 2, "bogie pitch": 2,
                      "bogie vertical": 2, "wheelset vertical": 6}


def test_the_old_boolean_still_sets_the_motor_reaction():
    with pytest.warns(DeprecationWarning, match="motor_reaction_on_bogie"):
        lo = LocomotiveParams(motor_reaction_on_bogie=False)
    assert lo.motor_reaction == 0.0
    with pytest.warns(DeprecationWarning):
        assert replace(LocomotiveParams(), motor_reaction_on_bogie=True).motor_reaction == 1.0
    assert replace(lo, primary_damping=2e4).motor_reaction == 0.0  # a plain replace keeps ρ
