"""The oracle reads the true rail under each axle from the simulator (issue 38): its creep target on a
condition that μ0 alone would misread equals the optimum of that condition's own curve."""
from __future__ import annotations

import platform

import numpy as np
import pytest

import baselines
from baselines.oracle import CREEP_GRID
from loco_env.env import LocoTractionEnv
from loco_env.params import CONDITIONS, ContactCondition
from loco_env.physics.multibody import quasi_static_axle_loads
from loco_env.reward import quasi_static_optimum
from loco_env.track import FrictionMap, RailUnderAxle
from loco_env.versions import version_kwargs

KMH = 1 / 3.6
# (the true condition, what a μ0-only reading took it for): a μ0-field cell at 0.22 / 0.23 is not the
# oil / FM preset, one at 0.45 not a scaled dry rail; wet_tian and dry_tian share μ0 with wet and dry
MISREAD = [
    (ContactCondition.from_mu0(0.22), CONDITIONS["oil"]),
    (ContactCondition.from_mu0(0.23), CONDITIONS["fm"]),
    (ContactCondition.from_mu0(0.45), ContactCondition(1.0, 0.4, 0.45, 0.4, 0.6, "dry")),
    (CONDITIONS["wet_tian"], CONDITIONS["wet"]),
    (CONDITIONS["dry_tian"], CONDITIONS["dry"]),
]


def _env_and_oracle(friction: FrictionMap, speed_kmh: float = 10.0):
    env = LocoTractionEnv(**version_kwargs("LocoTraction-v1"), privileged=True)
    obs, _ = env.reset(seed=0, options={"friction": friction, "initial_speed": speed_kmh * KMH})
    oracle = baselines.make("oracle", env)
    for _ in range(3):
        obs, *_ = env.step(oracle.predict(obs)[0])
    return env, oracle, oracle.ctx.decode(np.asarray(obs, np.float64)[None])


def _exact(oracle, x, rail) -> np.ndarray:
    """The optimum of ``rail``'s curve at each axle's own (load, speed), no grid interpolation."""
    p = oracle.ctx.params
    load = quasi_static_axle_loads(p, x["adhesion"] * oracle.ctx.static_load, static_loads=oracle.ctx.static_load)
    rails = rail if isinstance(rail, list) else [rail] * 6
    return np.array([float(quasi_static_optimum(CREEP_GRID, np.array([[x["speed"][0]]]), np.array([[load[0, j]]]),
                                                rails[j], int(round(x["notch"][0])), oracle.wear_weight, p).creep.flat[0])
                     for j in range(6)])


@pytest.mark.parametrize("true,guess", MISREAD, ids=[t.name for t, _ in MISREAD])
def test_oracle_creep_is_the_optimum_of_the_cells_own_curve(true, guess):
    env, oracle, x = _env_and_oracle(FrictionMap.uniform(true))
    assert all(r.condition == true and not r.blended for r in env.task.physics.rail_under_axle(0))
    s, _, bound = oracle.creep_targets(x)
    free = ~bound[0]  # where the reward, not the envelope, sets the optimum
    assert free.sum() >= 3
    exact, wrong = _exact(oracle, x, true)[free], _exact(oracle, x, guess)[free]
    tol = 0.03 * exact + 2e-4  # the table's bilinear interpolation over load and speed
    np.testing.assert_array_less(np.abs(s[0][free] - exact), tol)
    assert np.all(np.abs(wrong - exact) > 2 * tol), "the case must tell the true curve from the misread one"


def test_oracle_inside_a_blend_takes_the_blended_curve():
    fmap = FrictionMap.from_list([(-4.0, "fm")], before="dry", transition_length=14.0)
    env, oracle, x = _env_and_oracle(fmap, speed_kmh=5.0)
    rails = env.task.physics.rail_under_axle(0)
    # the blend weight is the kernel's: (position − (start − half)) / transition, at each axle's position
    pos = env.task.physics.axle_position[0]
    w = np.clip((pos - (-4.0 - 7.0)) / 14.0, 0.0, 1.0)
    inside = (w > 0) & (w < 1)
    assert inside.sum() >= 2 and (~inside).sum() >= 1, pos
    for j, r in enumerate(rails):
        if inside[j]:
            assert r.blended and (r.leaving, r.entering) == (CONDITIONS["dry"], CONDITIONS["fm"])
            assert r.weight == pytest.approx(w[j], abs=0.02)  # positions move within the last substep
        else:
            assert not r.blended
    s, _, _ = oracle.creep_targets(x)
    exact = _exact(oracle, x, rails)
    np.testing.assert_array_less(np.abs(s[0] - exact), 0.03 * exact + 2e-4)
    # a μ0-only reading of a blend (the μ0 family at the blended μ0) would be another curve
    mu0 = env.task.physics.mu0_under_axle[0]
    guess = _exact(oracle, x, [ContactCondition.from_mu0(round(float(m), 6)) for m in mu0])
    assert np.max(np.abs(guess - exact)[inside] / exact[inside]) > 0.1


def test_rail_under_axle_names_the_map_conditions_and_refuses_a_foreign_batch():
    env, oracle, x = _env_and_oracle(FrictionMap.uniform("fm"))
    r = env.task.physics.rail_under_axle(0)[0]
    assert isinstance(r, RailUnderAxle) and r.condition is CONDITIONS["fm"] and r.condition.lubricated
    with pytest.raises(ValueError, match="2 observations for 1 env copies"):
        oracle.creep_targets({k: np.repeat(v, 2, axis=0) for k, v in x.items()})


def test_conditions_describe_their_wear_scale():
    from loco_env.params import WearParams
    wear = WearParams()
    assert {n for n, c in CONDITIONS.items() if c.lubricated} == {"fm", "oil"}
    assert CONDITIONS["oil"].wear_scale(wear) == 1.0 / wear.fm_ratio
    assert ContactCondition.from_mu0(0.1).wear_scale(wear) == 1.0
    _, table = FrictionMap.from_list([(5.0, "oil")], before="dry").packed(wear)
    assert table[:, -1].tolist() == [1.0, 1.0 / wear.fm_ratio]


def test_the_docs_condition_table_is_params_conditions():
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "docs" / "environment.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 8 and cells[0].startswith("`") and cells[0].strip("`") in CONDITIONS:
            rows[cells[0].strip("`")] = cells
    assert set(rows) == set(CONDITIONS)
    for name, cells in rows.items():
        c = CONDITIONS[name]
        assert [float(v.replace("−", "-")) for v in cells[1:6]] == pytest.approx(list(c.as_tuple())), name
        assert (cells[6] == "yes") == c.lubricated and cells[7] == c.label.split(",")[0], name


def test_oracle_on_a_slice_of_a_shared_env_reads_its_own_copies():
    """Beside another policy in one batched env (``loco_env.rollout`` gives each its slice), the oracle
    acts as it does alone: it reads the rail under its own copies, not the neighbours'."""
    from loco_env.rollout import rollout
    kw = {**version_kwargs("LocoTraction-v1"), "privileged": True}
    opts = {"scenario": "mu0_field"}
    make = lambda env: baselines.make("oracle", env)  # noqa: E731
    shared = rollout([lambda env: baselines.make("notch", env), make], [3, 4], 150, options=opts, env_kwargs=kw)
    alone = rollout([make], [3, 4], 150, options=opts, env_kwargs=kw)
    np.testing.assert_array_equal(shared["reward"][:, 1], alone["reward"][:, 0])


def test_interp_rows_is_np_interp_bit_for_bit():
    """The oracle's batched interpolation against NumPy's own, element by element: off the grid, on its
    nodes, at and beyond both ends, between equal values, NaN."""
    from baselines.oracle import SPEED_GRID, interp_rows
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.uniform(-2.0, 40.0, 500), SPEED_GRID[::7], [SPEED_GRID[0], SPEED_GRID[-1], -1e-300,
                                                                          36.0 + 1e-12, np.nan, 1e-17]])
    fp = rng.normal(size=(x.size, SPEED_GRID.size)) * 10.0 ** rng.integers(-6, 6, (x.size, 1))
    fp[::5, 40:60] = 0.25  # flat stretches
    got = interp_rows(x, SPEED_GRID, fp)
    want = np.array([np.interp(x[n], SPEED_GRID, fp[n]) for n in range(x.size)])
    if platform.machine() in ("x86_64", "AMD64"):  # NumPy's wheels there compile its loop without fused multiply-adds
        assert np.array_equal(got, want, equal_nan=True)
    else:
        np.testing.assert_array_max_ulp(got[np.isfinite(want)], want[np.isfinite(want)], maxulp=1)


def test_oracle_batched_targets_equal_the_per_axle_interpolation():
    """``creep_targets`` interpolates every axle outside a blend in one call; each axle's value is the per-axle
    bilinear interpolation (``_load_cell``, ``_bilinear``) or, inside a blend, ``_blend_targets``, to the bit:
    three copies at two notches, axles on four conditions and two blends."""
    from baselines.oracle import _bilinear, _blend_targets, _load_cell
    env = LocoTractionEnv(**version_kwargs("LocoTraction-v1"), privileged=True)
    oracle = baselines.make("oracle", env)
    obs, _ = env.reset(seed=0, options={"scenario": "thesis_low_speed"})
    for _ in range(30):
        obs, *_ = env.step(np.zeros(6))
    x = {k: np.repeat(v, 3, axis=0) for k, v in oracle.ctx.decode(np.asarray(obs, np.float64)[None]).items()}
    dry, wet, fm, oil = (CONDITIONS[n] for n in ("dry", "wet", "fm", "oil"))
    rails = [[RailUnderAxle(c, c, 0.0) for c in (dry, dry, wet, wet, fm, oil)],
             [RailUnderAxle(dry, fm, 0.3), RailUnderAxle(wet, wet, 0.0), RailUnderAxle(dry, dry, 0.0),
              RailUnderAxle(oil, oil, 0.0), RailUnderAxle(wet, dry, 0.8), RailUnderAxle(fm, fm, 0.0)],
             [RailUnderAxle(c, c, 0.0) for c in (wet, dry, oil, fm, dry, wet)]]
    oracle.rails = lambda b: rails
    rng = np.random.default_rng(1)
    for _ in range(3):
        x["adhesion"] = rng.uniform(0.05, 0.4, (3, 6))
        x["speed"] = rng.uniform(0.0, 30.0, 3)
        x["notch"] = np.array([8.0, 5.0, 8.0])
        s, f, bound = oracle.creep_targets(x)
        p = oracle.ctx.params
        load = quasi_static_axle_loads(p, x["adhesion"] * oracle.ctx.static_load,
                                       static_loads=oracle.ctx.static_load) / (p.loco.weight / 6)
        for i in range(3):
            for j, rail in enumerate(rails[i]):
                notch = int(x["notch"][i])
                if rail.blended:
                    want = _blend_targets(p, oracle.wear_weight, rail, notch, load[i, j], x["speed"][i])
                else:
                    cell = _load_cell(load[i, j])
                    want = tuple(_bilinear(t, cell, x["speed"][i]) for t in oracle._table(rail.condition, notch))
                assert (s[i, j], f[i, j], bound[i, j]) == (want[0], want[1], want[2] > 0.5), (i, j)
