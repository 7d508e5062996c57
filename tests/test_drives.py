"""The detailed traction drives (loco_env/physics/motors/): machine equations against SciPy,
step responses, steady torque on the notch curves, energy balance, switching vs averaged DTC,
the switching ripple spectrum, bad input, and every baseline on every drive."""
from __future__ import annotations


import gymnasium as gym
import numpy as np
import pytest

import baselines
from loco_env.params import DRIVE_KINDS, DCMotorParams, DriveParams, InductionMotorParams, ModelParams
from loco_env.physics import motors as M
from loco_env.physics.motors import dc, induction
from loco_env.physics.layout import E_MOTOR, P_MOTOR, pack_model
from loco_env.physics.loco import LocoPhysics
from loco_env.physics.reference.motors import induction_torque, integrate_open_loop
from loco_env.scenarios import thesis_low_speed
from loco_env.tools import drive_report
from loco_env.tools.drive_report import envelope_motor_torque, reference_deviation, steady_error, step_metrics

ELECTRIC = DRIVE_KINDS[1:]
H = ModelParams().substep


def packed(kind: str, **over) -> tuple[int, np.ndarray, ModelParams]:
    p = ModelParams(drive=DriveParams(kind=kind), **over)
    return DRIVE_KINDS.index(kind), M.pack_motor(p), p


def bench(kind: str, t_ref, v: float, *, p_over=None):
    """Mean torque per substep of one motor at train speed v under the torque references t_ref."""
    return drive_report.bench(kind, np.asarray(t_ref, float), v, ModelParams(**(p_over or {})))[0]


# -- machine equations ----------------------------------------------------------------------------
def _induction_open_loop_error(n: int, he: float) -> tuple[float, float]:
    """Largest flux error (relative) and final torque error (N·m) of the kernel's trapezoidal
    steps against solve_ivp over n steps of he under the same piecewise-constant voltage."""
    k, D, p = packed("induction")
    m = p.drive.induction
    wm = p.motor_speed(8.0)
    xm = np.zeros(M.N_MOTOR_STATE)
    M.motor_initial_state(k, xm, wm, D)
    ws = m.pole_pairs * wm + 1.5  # a rotating supply, 1.5 rad/s of slip
    t = np.arange(n) * he
    volts = (m.stator_resistance * 80.0 + 1j * ws * 6.0) * np.exp(1j * ws * t)
    ref = integrate_open_loop("induction", xm[:4].copy(), volts, he, wm, m)
    em = np.zeros(3)
    states = []
    for v in volts:
        induction._im_advance(xm, complex(v), wm, he, D, em)
        states.append(xm[:4].copy())
    states = np.array(states)
    return (np.abs(states - ref).max() / np.abs(ref).max(),
            abs(induction_torque(states[-1], m) - induction_torque(ref[-1], m)))


def test_induction_machine_matches_scipy_open_loop():
    """Trapezoidal flux steps against solve_ivp (DOP853) over 50 ms: small, and second order."""
    coarse, t_coarse = _induction_open_loop_error(400, H / 4)
    fine, _ = _induction_open_loop_error(800, H / 8)
    assert coarse < 5e-4 and t_coarse < 50.0  # N·m, against a few kN·m
    assert 3.5 < coarse / fine < 4.5


def test_dc_machine_matches_scipy_open_loop():
    k, D, p = packed("dc")
    m = p.drive.dc
    wm = p.motor_speed(5.0)
    y0 = np.array([0.0, 60.0])
    volts = np.column_stack([np.linspace(300, 900, 200), np.full(200, 150.0)])
    ref = integrate_open_loop("dc", y0, volts, H / 2, wm, m)
    xm = np.zeros(M.N_MOTOR_STATE)
    xm[M.M_IA], xm[M.M_IF] = y0
    em = np.zeros(3)
    got = []
    for va, vf in volts:
        dc._dc_advance(xm, va, vf, wm, H / 2, D, em)
        got.append([xm[M.M_IA], xm[M.M_IF]])
    assert np.allclose(got, ref, rtol=1e-5, atol=1e-3)


# -- control: step responses, steady torque, switching vs averaged -------------------------------------
# (rise time at 10 km/h, at 60 km/h, overshoot): above the 40 km/h base speed the induction motor
# runs at the voltage limit with a 5 % margin, which slows the torque rise (physics, not tuning).
STEP_LIMITS = {"induction": (3e-3, 10e-3, 0.10), "induction_dtc": (3e-3, 10e-3, 0.15), "dc": (25e-3, 25e-3, 0.05)}


@pytest.mark.parametrize("kind", ELECTRIC)
@pytest.mark.parametrize("v_kmh", [10.0, 60.0])
def test_torque_step_response(kind, v_kmh):
    """0 → envelope torque step: 10–90 % rise time and overshoot within the drive's figures
    (``drive_report.step_metrics``: the figures of docs/drives.md)."""
    rise_ms, overshoot_pct = step_metrics(kind, v_kmh / 3.6)
    rise_low, rise_high, overshoot_limit = STEP_LIMITS[kind]
    assert 0 < rise_ms * 1e-3 <= (rise_low if v_kmh < 40.0 else rise_high) + H
    assert overshoot_pct <= overshoot_limit * 100


@pytest.mark.parametrize("kind", ELECTRIC)
def test_steady_torque_follows_every_notch_curve(kind):
    """Mean torque over the last 0.25 s of a 1 s hold equals the envelope at notches 1–8, −4, −8 and
    3–120 km/h within 2 % (``drive_report.steady_error``)."""
    worst, where = steady_error(kind)
    assert worst < 2.0, where


def test_switching_and_averaged_dtc_agree_in_mean_torque():
    p = ModelParams()
    for v_kmh in (5.0, 40.0, 100.0):
        v = v_kmh / 3.6
        target = 0.7 * envelope_motor_torque(v, 8, p)
        avg = bench("induction", np.full(1600, target), v)[-800:].mean()
        sw = bench("induction_dtc", np.full(1600, target), v)[-800:].mean()
        assert sw == pytest.approx(avg, rel=0.02)


def test_switching_ripple_has_its_energy_above_1_khz():
    """Torque at every 25 µs comparator sample (``drive_report.ripple``, 20 km/h, notch 8): the
    spectrum of its AC part holds most of its energy above 1 kHz, and there is a ripple to speak of."""
    share, std_pct, _, _ = drive_report.ripple()
    assert share > 0.5 and std_pct > 0.2


# -- energy ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ELECTRIC)
def test_motor_energy_balance_on_a_locomotive_run(kind):
    """2 s of thesis_low_speed at notch 8: electrical input = Δ(magnetic energy) + copper losses +
    shaft work (within 1 %; exact to rounding by construction), and the shaft work equals the
    mechanical model's motor work (E_MOTOR) within 1 %."""
    p = ModelParams(drive=DriveParams(kind=kind))
    sc = thesis_low_speed()
    phys = LocoPhysics(1, p, track_energy=True)
    phys.reset_copy(0, sc.initial_speed, sc.notch, sc.friction)
    lay = pack_model(p).layout
    D = phys.packed.P[P_MOTOR:P_MOTOR + M.N_MOTOR_PARAMS]  # the motor block (not the vector's tail)
    k = DRIVE_KINDS.index(kind)
    magnetic = lambda: sum(M.motor_readings(k, phys.X[0, lay.motor(j)], D)[2] for j in range(6))  # noqa: E731
    w0 = magnetic()
    e_motor0 = phys.X[0, lay.energy][E_MOTOR]
    for _ in range(200):
        phys.step(np.zeros((1, 6)))
    me = phys.X[0, lay.motor_energy].reshape(6, M.N_MOTOR_ENERGY).sum(axis=0)
    w_in, copper, shaft = me[M.ME_INPUT], me[M.ME_COPPER], me[M.ME_SHAFT]
    assert w_in > 1e6
    assert w_in == pytest.approx(magnetic() - w0 + copper + shaft, rel=0.01)
    assert shaft == pytest.approx(phys.X[0, lay.energy][E_MOTOR] - e_motor0, rel=0.01)
    assert 0.85 < shaft / w_in < 1.0


# -- env plumbing, bad input, baselines -------------------------------------------------------------
def test_env_drive_argument_and_info():
    env = gym.make("LocoTraction-v0", drive="induction", scenario="thesis_medium_speed")
    assert env.unwrapped.config.params.drive.kind == "induction"
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(6, np.float32))
    for key in ("motor_current", "motor_flux", "electrical_power", "motor_efficiency"):
        assert np.shape(info[key]) == (6,)
    assert np.all(np.asarray(info["electrical_power"]) > 0) and np.all(np.asarray(info["motor_efficiency"]) < 1)
    plain = gym.make("LocoTraction-v0")
    plain.reset(seed=0)
    assert "motor_current" not in plain.step(np.zeros(6, np.float32))[4]
    venv = gym.make_vec("LocoTraction-v0", num_envs=2, drive="dc")
    venv.reset(seed=0)
    assert venv.step(np.zeros((2, 6), np.float32))[4]["motor_current"].shape == (2, 6)


def test_bad_drive_names_and_parameters_raise():
    with pytest.raises(ValueError, match="drive='diesel'"):
        gym.make("LocoTraction-v0", drive="diesel")
    with pytest.raises(ValueError, match="kind='ac'"):
        DriveParams(kind="ac")
    with pytest.raises(ValueError, match="stator_resistance"):
        InductionMotorParams(stator_resistance=-1.0)
    with pytest.raises(ValueError, match="voltage_margin"):
        InductionMotorParams(voltage_margin=1.5)
    with pytest.raises(ValueError, match="min_field_fraction"):
        DCMotorParams(min_field_fraction=0.0)
    with pytest.raises(ValueError, match="field_inductance"):
        DCMotorParams(field_inductance=float("nan"))
    with pytest.raises(ValueError, match="torque_time_constant"):
        DriveParams(kind="dc", torque_time_constant=0.02)
    with pytest.raises(ValueError, match="switching_sample"):
        pack_model(ModelParams(drive=DriveParams(kind="induction_dtc",
                                                 induction=InductionMotorParams(switching_sample=3e-5))))


@pytest.mark.parametrize("kind", ELECTRIC)
def test_every_baseline_runs_on_every_drive(kind):
    env = gym.make("LocoTraction-v0", drive=kind, scenario="thesis_low_speed", privileged=True)
    for name in baselines.NAMES:
        ctrl = baselines.make(name, env)
        obs, info = env.reset(seed=3)
        ctrl.reset()
        for _ in range(30):
            obs, r, term, trunc, info = env.step(ctrl.predict(obs)[0])
            assert np.isfinite(r)
        assert np.all(np.isfinite(info["axle_torque"]))


@pytest.mark.parametrize("kind", ELECTRIC)
def test_same_seed_same_trajectory_and_single_equals_vector(kind):
    """Bit for bit: two runs of one seed, and the single env against copy 0 of the vector env."""
    def run_single():
        env = gym.make("LocoTraction-v0", drive=kind, scenario="random")
        obs, _ = env.reset(seed=11)
        rng = np.random.default_rng(0)
        rows = [obs]
        for _ in range(40):
            obs, r, _, _, info = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
            rows.append(np.concatenate([obs, [r], info["motor_current"], info["electrical_power"]]))
        return rows
    a, b = run_single(), run_single()
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    venv = gym.make_vec("LocoTraction-v0", num_envs=2, drive=kind, scenario="random")
    obs, _ = venv.reset(seed=11)
    rng = np.random.default_rng(0)
    assert np.array_equal(obs[0], a[0])
    for k in range(40):
        act = rng.uniform(-1, 1, 6).astype(np.float32)
        obs, r, _, _, info = venv.step(np.stack([act, act]))
        got = np.concatenate([obs[0], [r[0]], info["motor_current"][0], info["electrical_power"][0]])
        assert np.array_equal(got, a[k + 1])


def test_train_py_trains_on_a_detailed_drive(tmp_path):
    pytest.importorskip("stable_baselines3")
    import json

    import train

    out = tmp_path / "dc"
    from agents.training import PPO_HYPERPARAMS  # agents/ppo.yml, not train.py's default (agents/ppo_fresh.yml)
    train.main(["--hyperparams", str(PPO_HYPERPARAMS), "-n", "256", "--n-envs", "2", "-p", "n_steps=64", "batch_size=128", "n_epochs=1",
                "action_mode=envelope_relative", "critic_warmup=0", "--env-kwargs", "drive=dc", "max_episode_steps=100",
                "--eval-freq", "0", "--no-progress", "-v", "0", "-o", str(out)])
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["env_kwargs"]["drive"] == "dc" and meta["timesteps"] >= 256


@pytest.mark.parametrize("kind", ["induction", "dc"])
def test_closed_loop_matches_the_numpy_reference(kind):
    """The kernel's controller + trapezoidal machine against the NumPy controller + solve_ivp
    machine: a torque step and a cut at 10 km/h, mean torque per substep within 0.1 % of the step."""
    assert reference_deviation(kind) < 1e-3
