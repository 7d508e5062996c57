"""LocoTraction-v0 / -v1: traction and rail-wear control of a heavy-haul Co-Co locomotive."""
from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .config import DEFAULTS, resolve
from .task import TractionTask

def reward_space(mode: str) -> spaces.Box | None:
    if mode != "vector":
        return None
    return spaces.Box(np.array([-np.inf, -np.inf]), np.array([np.inf, 0.0]), dtype=np.float64)


class LocoTractionEnv(gym.Env):
    """
    ## Description
    A GE GT46C-ACe-like Co-Co heavy-haul locomotive (21-DOF longitudinal–vertical–pitch
    model: car body, two bogies, six wheelsets; Polach creep forces; AC drive following
    the notch tractive-effort curve) hauls a 4500 t train over rail whose friction
    changes along the track (Tian 2015, "Locomotive Traction and Rail Wear Control").
    The driver's notch sets each axle's torque command; the agent adds a per-axle torque
    compensation, as the thesis' creep and wear controllers do (§3.3, §3.4), and is
    rewarded for tractive force and penalised for frictional power density (rail wear).
    Physics: ``loco_env/physics`` (equations in docs/model.md).

    ## Action Space
    ``Box(-1, 1, (6,), float32)``: compensation of axle j = a_j × T_max with
    T_max = F0 r_w / 6 = 600 kN × 0.508 m / 6 = 50.8 kN·m (the notch-8 starting torque of
    one axle).  The drive clips envelope + compensation to [0, envelope], so a < 0 cuts
    torque, a = −1 always reaches zero torque, and a > 0 restores torque up to the
    envelope (never beyond).  Values outside [−1, 1] are clipped; NaN/inf or a wrong
    shape raise ``ValueError``.

    ## Observation Space
    ``Box(-5, 5, (n,), float32)``, n = 45 (51 with ``privileged=True``, 39 without the
    power-density estimate): entry = clip(physical value / scale, ±5).  Names in
    ``env.unwrapped.observation_names``, scales in ``env.unwrapped.observation_scales``; physical values from
    ``env.unwrapped.decode_observation(obs)``.  Per axle j = 1…6 (in this order):

    | name | quantity (unit) | scale |
    |---|---|---|
    | creep_j | measured creep (radar + tachometer), - | 0.1 |
    | creep_rate_j | its change per control period / dt, 1/s | 1 |
    | adhesion_j | observer estimate μ̂ = F̂/Q_static (eq. 3.24), - | 0.5 |
    | adhesion_rate_j | change of μ̂ / dt, 1/s | 1 |
    | torque_ratio_j | applied axle torque / T_max, - | 1 |
    | previous_action_j | last action, - | 1 |
    | power_density_j | estimated P/A = F̂/2 · slip / A, W/mm² | 34 |
    | true_mu0_j | (privileged only) true μ0 under the axle, - | 0.5 |

    then ``speed`` (radar, m/s, scale 35.56 = 128 km/h), ``envelope_ratio`` (mean
    envelope torque / T_max) and ``notch`` (/8).  The true friction condition is not
    observed unless ``privileged``.  Sensors (``loco_env/sensors.py``, ``sensors=``):
    radar noise 0.1 % + 5 mm/s, bias ±0.2 % per episode, tachometer resolution 1 mm/s,
    wheel-diameter error ±0.1 % per axle per episode, latency 0 periods, observer filter
    20 ms; ``sensors=False`` gives exact measurements.

    ## Rewards
    ``reward = traction − wear_weight · wear`` (``loco_env/reward.py``): traction = total
    creep force / notch envelope at the current speed; wear = mean over axles of
    p + 3 max(0, p − 1), p = (P/A)/34 W/mm² (Type II/III boundary, §3.4).  As named terms
    (``loco_env.reward.REWARD_TERMS``; reward = Σ weight · term to rounding), each in ``info``:

    | term | ``info`` key | weight | value |
    |---|---|---|---|
    | traction | ``reward_traction`` | 1 | Σ_j F_j / F_env |
    | wear | ``wear_base`` | −wear_weight | mean_j p_j |
    | excess | ``wear_excess`` | −3 · wear_weight | mean_j max(0, p_j − 1) |
    | cost | ``cost`` | 0 | fraction of axles above 34 W/mm² (constrained RL) |

    ``info`` also holds ``wear`` (= wear_base + 3 wear_excess) and ``reward_wear``
    (= −wear_weight · wear; reward = reward_traction + reward_wear).  ``reward_mode="vector"``
    returns ``[traction, −wear]`` with ``env.unwrapped.reward_space`` (MO-Gymnasium).

    ## Starting State
    Static equilibrium at the scenario's initial speed, wheels rolling without creep,
    drive torque at the notch envelope from the first substep.  ``reset(options=...)``:
    ``{"scenario": NAME}`` with NAME in ``thesis_low_speed``, ``thesis_medium_speed``,
    ``thesis_high_speed`` (all axles switch when the car body reaches the thesis' speeds,
    §4.2), ``thesis_wear_low_speed``, ``thesis_wear_high_speed`` (patches met axle by axle,
    §4.3.2), ``thesis_*_speed_spatial`` (the §4.2 cases with spatial patches), ``random``,
    ``random_low_speed_mix`` (the random generator with half its starts at 1–30 km/h), the
    benchmark suite v1's stretch generators ``low_adhesion_mixed``, ``frequent_changes``,
    ``mu0_field``, ``crawling_low_adhesion``, ``crawling_oil`` and suite v2's ``part_throttle``,
    ``notch_changes`` (the driver moves the notch during the episode), ``very_low_adhesion``,
    ``blends``, ``long_grade`` (``loco_env/stretches.py``); or
    a custom case ``{"friction": [(position_m, condition), ...], "initial_speed": m_per_s,
    "notch": n}`` (positions from the leading axle at reset, dry before the first;
    ``"transition_length"`` optional; a ``FrictionMap`` also takes ``trigger="time"`` or
    ``"speed"`` for all-axle changes).  ``initial_speed`` and
    ``notch`` also override a named scenario.  Default: a random scenario from
    ``self.np_random`` (``loco_env/scenarios.py``: 5–110 km/h, notch 5–8, dry μ0 ±20 %,
    1–3 patches of wet/FM/oil/leaf-like rail of 5–300 m).

    ## Episode End
    Never terminates (slips and wear are penalised, not terminal); ``TimeLimit``
    truncates after ``max_episode_steps`` = 2000 steps = 20 s at the default 10 ms
    period: long enough for the thesis cases to meet both friction changes (after ≈ 1–14 s)
    and to recover.

    ## Arguments
    ``gymnasium.make("LocoTraction-v1", control_period=0.01, wear_weight=0.2,
    reward_mode="scalar", scenario="random", sensors=None, privileged=False,
    power_density_estimate=True, params=None, episode_duration=20.0, drive=None,
    parameter_set="realistic", integrator=None, substep=None, render_mode=None)``
    (``LocoTraction-v0``: the same with ``parameter_set=None``, i.e. Table 1's locomotive;
    ``LocoTraction-v2``: with ``integrator="trbdf2"``; ``LocoTraction-v3``: with
    ``integrator="trbdf2_balanced"``) — the fields of ``loco_env.config.TaskConfig``, which holds the
    defaults (the vector env takes the same); ``loco_env.config.resolve(env_id, **kwargs)`` gives the
    full config an id and arguments make.  **Built directly** (``LocoTractionEnv()``,
    ``LocoTractionVectorEnv(n)``, ``SB3VecEnv(n)``) the env is the newest registered version
    (``loco_env.versions.LATEST``), and ``env.config.version`` names it; pass ``version=...`` or
    ``**loco_env.VERSIONS[id]`` for another; ``scenario``: default when reset gives none; ``params``: a
    ``ModelParams``; ``episode_duration``: seconds over which random patches are placed (the
    registered TimeLimit is the default episode's 2000 periods, whatever the period); ``drive``: the
    traction drive model, one of ``params.DRIVE_KINDS`` — ``"envelope"`` (the thesis' simplified
    drive, the default), ``"induction"`` (induction motors under averaged DTC), ``"induction_dtc"``
    (switching-level DTC, for validation), ``"dc"`` (separately excited DC motors); docs/model.md §8;
    ``parameter_set``: the locomotive's suspension and geometry, one of ``params.PARAMETER_SETS`` —
    ``"table1"`` (Table 1 as printed), ``"modal"``, ``"realistic"``, ``"htc_truck"``
    (docs/parameter_sets.md); with a ``params`` whose locomotive is customised, pass ``parameter_set=None``;
    ``integrator``: the kernel's slip stage, ``"implicit_euler"`` (first order, 0.5 ms substeps),
    ``"trbdf2"`` (second order, 1 ms substeps) or ``"trbdf2_balanced"`` (second order, the flow
    leaving the slips to the stage, 10/3 ms substeps; ``loco_env/physics/integrators.py``,
    docs/model.md §6); ``substep``: the kernel's substep, s — by default the integrator's, or where that
    does not divide the control period the largest below it that does (``config.substep_for``: any
    period works); an explicit one must divide the period.  The config reports what runs:
    ``config.integrator``, ``config.substep``, ``config.drive``.
    The detailed drives add per-axle ``motor_current`` (A), ``motor_flux`` (V·s),
    ``electrical_power`` (W, mean over the period) and ``motor_efficiency`` to ``info``; the
    observations are the same for every drive.  ``env.unwrapped.physics`` is the
    ``LocoPhysics`` with the named accessors (``creep``, ``normal_load``, ``tractive_force``, ...).

    ## Version History
    * v4 (issues 39, 42): v3's plant with friction changes located in time
      (``friction_events="located"``: an impulse step that a time, speed or position trigger crosses is cut
      at the crossing, every piece reads the map at its midpoint, so a change of rail is second order
      like uniform friction; v0–v3 read the map once per impulse, a switch up to a substep late) at a
      5 ms default substep (2 per 10 ms period; any control period: the largest substep ≤ 5 ms that
      divides it), and the monotone oil (``condition_set="monotone_oil"``: the thesis' oil curve refitted
      within k_S ≤ k_A ≤ 1, without its micro-slip spike; ``params.OIL_MONOTONE``).  Every accuracy case,
      uniform and friction-switch, within 0.7 % at 5 ms (docs/validation/order.md).  **Use v4**: the
      benchmark (suite v2), its frozen reference, the tuned baselines and the README run on it.  v1 stays
      for suite v1's published tables and the agents trained there (each agent records its version);
      v0 for the goldens and Table 1 read literally; v2 is superseded by v3/v4, v3 by v4.
    * All versions (issue 39; last bits only): the transition matrices are computed on one BLAS thread,
      so a trajectory no longer changes in its last bits with ``OMP_NUM_THREADS`` or the core count.
    * All versions (issue 38; no trajectory changes, goldens replay unchanged): an env class built
      directly is the newest version (it was v0's defaults: pass ``version="LocoTraction-v0"`` for
      those); a control period that the integrator's default substep does not divide, once an error,
      runs at the largest substep below the default that divides it; ``info`` gains the reward's
      ``wear_base`` and ``wear_excess`` terms.
    * v3: v1 with the balanced second-order split (``integrator="trbdf2_balanced"``: v2's TR-BDF2
      slip stage, with the linear flow carrying each wheel's spin with its bogie and the stage
      taking the flow's acceleration as a forcing, so the flow never moves a slip) at 10/3 ms
      substeps (3 per 10 ms period).  The same model; the trajectories differ from v1's by its
      discretisation error (≤ 0.43 % in creep, axle force and speed against the SciPy reference on
      every accuracy case; docs/validation/order.md), and the env runs about twice as fast as v1.
      The suite v1 benchmark, the reference and the shipped agents stay on v1.
    * v2: v1 with the second-order split step (``integrator="trbdf2"``: a TR-BDF2 slip stage with the
      stiff stage outside the exact linear flow, the envelope torque at the substep's mid spin) at
      1 ms substeps instead of implicit Euler at 0.5 ms.  The same model; the trajectories differ
      from v1's by its discretisation error (≤ 1 % in creep, axle force and speed against the SciPy
      reference on every accuracy case, where v1's 0.5 ms reaches 1.5 % in creep on oil at 1 km/h;
      ``python -m loco_env.tools.order``, docs/validation/order.md).  The suite v1 benchmark, the
      reference and the shipped agents stay on v1.
    * v1: the primary suspension fitted to the bogie-pitch eigenvalue of Papers C/D
      (−1.7 ± 20.8i: 3.31 Hz, ζ = 0.081; ``parameter_set="realistic"``: 4.778 MN/m and
      37.37 kN·s/m per axle instead of Table 1's literal 89 MN/m and 10 kN·s/m, whose bogie pitch
      rings at 14.1 Hz with ζ = 0.005).  Everything else — reward, observations, scenarios,
      sensors, defaults — as v0.  The low-speed dynamics change: wheel-load swings under torque
      changes shrink and the controllers' ranking there changes (docs/validation.md,
      docs/benchmark/benchmark.md).
    * v0: the initial version: Table 1 read literally (``parameter_set="table1"``), kept bit for
      bit (tests/golden/).  How it came to be, work item by work item, is in docs/changelog.md.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": round(1.0 / DEFAULTS.control_period)}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.config = resolve(**kwargs)
        self.task = TractionTask(1, self.config)
        self.physics = self.task.physics
        self.observation_space = self.task.observation_space
        self.action_space = self.task.action_space
        self.observation_names = self.task.names
        self.observation_scales = self.task.scales.tolist()
        self.reward_space = reward_space(self.config.reward_mode)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.config.control_period))}
        self._renderer = None
        self._info: dict[str, Any] | None = None
        self._vector = self.config.reward_mode == "vector"

    @property
    def max_torque(self) -> float:
        """Compensation of a unit action, N·m per axle."""
        return self.task.max_torque

    def decode_observation(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        return self.task.decode(obs)

    @property
    def friction(self):
        """The ``FrictionMap`` of the current episode (None before the first reset)."""
        return self.task.maps[0]

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.task.reset([0], [self.np_random], [options])
        self._info = self.task.single_info()
        if self.render_mode is not None:
            if self._renderer is None:
                from .render import Renderer
                self._renderer = Renderer(self.render_mode, self.config.control_period)
            self._renderer.clear_history()
            self._renderer.record(self._info)
        return self.task.obs[0].copy(), dict(self._info)

    def step(self, action):
        if self._info is None:
            raise RuntimeError("LocoTractionEnv.step() called before reset()")
        task = self.task
        task.step(task.check_actions(action), [self.np_random])
        self._info = task.single_info()
        if self._renderer is not None:
            self._renderer.record(self._info)
            if self.render_mode == "human":
                self.render()
        reward = task.rewards()[0] if self._vector else float(task.reward[0])
        return task.obs[0], reward, False, False, dict(self._info)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._info is None:
            raise RuntimeError("render() called before reset()")
        return self._renderer.draw(self._info, self.friction)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_renderer"] = None
        return state
