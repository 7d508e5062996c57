"""Invariants of every env configuration (in the style of dm_control's suite_test.py) and every
class of bad input, in one place.

Matrix: every scenario × {single env, vector env of 3 copies (serial path), of 9 (parallel
path)} × reward mode: spaces, finiteness, determinism, vector ≡ single across autoresets,
reward = sum of its terms.  Then bad inputs: a clear exception naming the bad value, the state
untouched.  Then: the library never imports the scripts, baselines, agents or train.py, the project's
modules import one another without circles, and no function or file outgrows its limit.
"""
import ast
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import loco_env as le
from loco_env.scenarios import SCENARIO_NAMES
from loco_env.vector import LocoTractionVectorEnv

STEPS, HORIZON, SEED = 45, 20, 7
KINDS = {"single": 0, "vector3": 3, "vector9": 9}


def _actions(copies: int) -> np.ndarray:
    rng = np.random.default_rng(42)
    return rng.uniform(-1.3, 1.3, (STEPS, max(copies, 1), 6)).astype(np.float32)


def _run_single(scenario, mode, seed, acts):
    env = gym.make("LocoTraction-v0", scenario=scenario, reward_mode=mode, max_episode_steps=HORIZON,
                   disable_env_checker=mode == "vector")
    obs, info = env.reset(seed=seed)
    rows = [(obs, None, info)]
    pending = False
    for a in acts:
        if pending:  # what the NEXT_STEP vector env does on the step after a truncation
            obs, info = env.reset()
            rows.append((obs, 0.0 if mode == "scalar" else np.zeros(2), info))
            pending = False
            continue
        obs, r, term, trunc, info = env.step(a)
        rows.append((obs, r, info))
        pending = term or trunc
    return env, rows


def _check_rows(space, rows, mode):
    for obs, r, info in rows:
        assert space.contains(obs)
        assert all(np.all(np.isfinite(v)) for v in info.values() if isinstance(v, (float, np.ndarray)))
        if r is None:
            continue
        terms = info["reward_traction"] + info["reward_wear"]
        if mode == "scalar":
            assert isinstance(r, float) and np.isfinite(r)
            assert r == terms or r == 0.0  # 0 on an autoreset step
        else:
            assert r.shape == (2,) and np.all(np.isfinite(r))


@pytest.mark.parametrize("mode", ["scalar", "vector"])
@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("scenario", SCENARIO_NAMES)
def test_invariants(scenario, kind, mode):
    copies = KINDS[kind]
    acts = _actions(copies)
    if not copies:
        env, rows = _run_single(scenario, mode, SEED, acts[:, 0])
        _check_rows(env.observation_space, rows, mode)
        _, again = _run_single(scenario, mode, SEED, acts[:, 0])
        for (o1, r1, _), (o2, r2, _) in zip(rows, again):  # determinism, bit for bit
            assert np.array_equal(o1, o2) and np.array_equal(np.asarray(r1, float), np.asarray(r2, float), equal_nan=True)
        return
    venv = gym.make_vec("LocoTraction-v0", num_envs=copies, scenario=scenario, reward_mode=mode,
                        max_episode_steps=HORIZON)
    assert isinstance(venv.unwrapped, LocoTractionVectorEnv)
    obs, info = venv.reset(seed=SEED)
    singles = [_run_single(scenario, mode, SEED + i, acts[:, i])[1] for i in range(copies)]
    for i in range(copies):
        assert np.array_equal(obs[i], singles[i][0][0])
    for k, a in enumerate(acts):
        obs, r, term, trunc, info = venv.step(a)
        assert venv.observation_space.contains(obs)
        assert np.all(np.isfinite(r)) and not term.any()
        for i in range(copies):  # copy i ≡ the single env seeded SEED + i, across autoresets
            s_obs, s_r, s_info = singles[i][k + 1]
            assert np.array_equal(obs[i], s_obs), (k, i)
            assert np.array_equal(np.asarray(r[i], float), np.asarray(s_r, float)), (k, i)
            assert info["speed"][i] == s_info["speed"] and np.array_equal(info["tractive_force"][i],
                                                                          s_info["tractive_force"])
        if mode == "scalar":
            summed = info["reward_traction"] + info["reward_wear"]
            assert np.all((r == summed) | (r == 0.0))


def test_next_step_and_same_step_autoreset_give_the_same_trajectories_bit_for_bit():
    """NEXT_STEP returns the final observation at the truncation and the reset one on the next call
    (its action ignored); SAME_STEP returns the reset one at once and the final one in ``info``.
    The physics behind both is the same, to the last bit (true on every machine: one process)."""
    n, horizon, steps = 3, 5, 17
    acts = _actions(n)[:steps]
    same = LocoTractionVectorEnv(num_envs=n, max_episode_steps=horizon, autoreset_mode="SameStep")
    nxt = LocoTractionVectorEnv(num_envs=n, max_episode_steps=horizon, autoreset_mode="NextStep")
    o_same, _ = same.reset(seed=SEED)
    o_next, _ = nxt.reset(seed=SEED)
    assert np.array_equal(o_same, o_next)
    for a in acts:
        o_same, r_same, _, trunc, info = same.step(a)
        o_next, r_next, _, trunc_next, _ = nxt.step(a)
        assert np.array_equal(r_same, r_next) and np.array_equal(trunc, trunc_next)
        if trunc.any():
            assert trunc.all()  # every copy has the same horizon
            assert np.array_equal(np.stack(info["final_obs"]), o_next)
            o_next, *_ = nxt.step(np.ones((n, 6)))  # NEXT_STEP's reset call: the action is ignored
        assert np.array_equal(o_same, o_next)


# -- bad inputs: a clear exception naming the value, nothing moved ------------------------------
BAD_ENV_KWARGS = [
    ({"control_period": -0.01}, "control_period"), ({"control_period": float("nan")}, "control_period"),
    ({"control_period": 0.0107, "substep": 0.5e-3}, "control_period"), ({"wear_weight": -1.0}, "wear_weight"),
    ({"wear_weight": float("nan")}, "wear_weight"), ({"episode_duration": -1.0}, "episode_duration"),
    ({"reward_mode": "both"}, "reward_mode"), ({"scenario": "nope"}, "unknown scenario 'nope'"),
    ({"sensors": {"radar_noise_rel": -1.0}}, "radar_noise_rel"), ({"sensors": {"colour": 1}}, "colour"),
    ({"sensors": "yes"}, "sensors"), ({"render_mode": "ascii"}, "render_mode"),
]


@pytest.mark.parametrize("kwargs,match", BAD_ENV_KWARGS)
def test_bad_env_arguments_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        le.env.LocoTractionEnv(**kwargs)
    with pytest.raises(ValueError, match=match):
        LocoTractionVectorEnv(num_envs=2, **kwargs)


def test_unknown_env_argument_raises_type_error_naming_it():
    with pytest.raises(TypeError, match="wear_wieght"):
        gym.make("LocoTraction-v0", wear_wieght=0.3)
    with pytest.raises(TypeError, match="wear_wieght"):
        LocoTractionVectorEnv(num_envs=2, wear_wieght=0.3)


BAD_OPTIONS = [
    ({"scenario": "thesis_everything"}, "thesis_low_speed"), ({"bogus": 1}, "unknown reset options"),
    ({"initial_speed": -3.0}, "initial_speed"), ({"initial_speed": float("nan")}, "initial_speed"),
    ({"notch": 9}, "notch"), ({"notch": 2.5}, "notch"), ({"friction": [(5.0, "treacle")]}, "treacle"),
    ({"friction": [(5.0, "wet"), (1.0, "dry")]}, "increase"), ({"friction": [(float("nan"), "dry")]}, "finite"),
]


@pytest.mark.parametrize("options,match", BAD_OPTIONS)
def test_bad_reset_options_raise(options, match):
    env = gym.make("LocoTraction-v0").unwrapped
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)
    venv = LocoTractionVectorEnv(num_envs=2)
    with pytest.raises(ValueError, match=match):
        venv.reset(seed=0, options=options)


BAD_PARAMS = [
    (lambda: le.ModelParams(substep=-1e-3), "substep"),
    (lambda: le.LocomotiveParams(total_mass=float("nan")), "total_mass"),
    (lambda: le.LocomotiveParams(wheel_radius=-0.5), "wheel_radius"),
    (lambda: le.TrainParams(grade=0.5), "grade"),
    (lambda: le.adhesion_coefficient(0.01, 1.0, 1e5, "dry", k_Z=1.0), "k_Z"),
    (lambda: le.adhesion_coefficient(float("nan"), 1.0, 1e5), "creep"),
    (lambda: le.physics.loco.LocoPhysics(0), "n >= 1"),
    (lambda: le.Simulator(control_period=0.0103), "control_period"),
    (lambda: gym.make_vec("LocoTraction-v0", num_envs=0), "num_envs"),
    (lambda: LocoTractionVectorEnv(num_envs=2, max_episode_steps=0), "max_episode_steps"),
]


@pytest.mark.parametrize("build,match", BAD_PARAMS)
def test_bad_parameters_raise(build, match):
    with pytest.raises(ValueError, match=match):
        build()


BAD_ACTIONS = [(np.full(6, np.nan), "NaN"), (np.array([0, 0, 0, np.inf, 0, 0]), "inf"), (np.zeros(5), "shape"),
               (np.zeros((2, 6)), "shape")]


@pytest.mark.parametrize("action,match", BAD_ACTIONS)
def test_bad_actions_raise_and_leave_the_state_alone(action, match):
    env = gym.make("LocoTraction-v0")
    env.reset(seed=0)
    u = env.unwrapped
    before = (u.physics.X.copy(), u.task.sensors.creep.copy(), u.task.hist.copy(), u.task.prev_action.copy())
    with pytest.raises(ValueError, match=match):
        env.step(action.astype(np.float32))
    after = (u.physics.X, u.task.sensors.creep, u.task.hist, u.task.prev_action)
    assert all(np.array_equal(a, b) for a, b in zip(before, after))
    venv = LocoTractionVectorEnv(num_envs=9)
    venv.reset(seed=0)
    bad = np.zeros((9, 6))
    bad[4, 2] = np.nan
    x0 = venv.physics.X.copy()
    with pytest.raises(ValueError, match="NaN"):
        venv.step(bad)
    np.testing.assert_array_equal(venv.physics.X, x0)


def test_step_before_reset_and_unknown_names_raise():
    import baselines
    with pytest.raises(RuntimeError):
        le.env.LocoTractionEnv().step(np.zeros(6))
    with pytest.raises(RuntimeError):
        LocoTractionVectorEnv(num_envs=2).step(np.zeros((2, 6)))
    with pytest.raises(ValueError, match="valid"):
        baselines.make("nope", gym.make("LocoTraction-v0"))


# -- the import direction: library <- baselines <- agents <- train.py, tools/ --------------------------
ROOT = Path(le.__file__).resolve().parent.parent
PACKAGES = ("loco_env", "baselines", "agents", "tools")  # and the script train.py
# package -> top-level modules it must never import (loco_env/tools/ included: it is the library's)
NEVER_IMPORTS = {"loco_env": ("baselines", "agents", "train", "tools"), "baselines": ("agents", "train", "tools"),
                 "agents": ("train", "tools")}


def _module_files() -> dict[str, Path]:
    """The project's modules (dotted name -> file): the packages' and train.py."""
    files = {"train": ROOT / "train.py"}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return files


def _imports(name: str, path: Path) -> list[tuple[str, int]]:
    """Every import in module ``name``'s file, module-level and function-local alike, as absolute dotted
    names with their line (``from P import n`` gives ``P.n``: ``n`` may be a module)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(parent + ([node.module] if node.module else []))
            out += [(f"{base}.{a.name}", node.lineno) for a in node.names]
    return out


@pytest.mark.parametrize("package", sorted(NEVER_IMPORTS))
def test_import_direction(package):
    """Module-level and function-local imports alike; in the library only ``loco_env/tools/`` may import
    ``loco_env.tools``."""
    wrong = []
    for name, path in _module_files().items():
        if name.split(".")[0] != package:
            continue
        in_lib_tools = name == "loco_env.tools" or name.startswith("loco_env.tools.")
        forbidden = NEVER_IMPORTS[package] + (("loco_env.tools",) if package == "loco_env" and not in_lib_tools else ())
        wrong += [f"{path.relative_to(ROOT)}:{line}: imports {imported}" for imported, line in _imports(name, path)
                  if any(imported == f or imported.startswith(f + ".") for f in forbidden)]
    assert not wrong, "\n".join(wrong)


def test_no_import_cycles():
    """No circle among the project's modules.  An edge is any import of another project module, at module
    level or inside a function (a function-local import only defers a circle), to the most specific module
    it names (``from loco_env.physics import kernel`` -> ``loco_env.physics.kernel``; importing a submodule
    also runs its package's ``__init__``, which is not counted: it never runs the importer again)."""
    files = _module_files()

    def target(imported: str) -> str | None:
        while imported and imported not in files:
            imported = imported.rpartition(".")[0]
        return imported or None

    edges = {m: {} for m in files}
    for name, path in files.items():
        for imported, line in _imports(name, path):
            to = target(imported)
            if to is not None and to != name:
                edges[name].setdefault(to, line)
    # Tarjan's strongly connected components: a component of two or more modules is a circle
    index, low, stack, circles = {}, {}, [], []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = stack[stack.index(v):]
            del stack[stack.index(v):]
            if len(comp) > 1:
                circles.append(sorted(f"{a} -> {b} ({files[a].relative_to(ROOT)}:{line})"
                                      for a in comp for b, line in edges[a].items() if b in comp))

    for v in sorted(files):
        if v not in index:
            visit(v)
    assert not circles, "import circles:\n" + "\n".join("  " + "; ".join(c) for c in circles)


MAX_FUNCTION_LINES, MAX_FILE_LINES = 100, 600


def test_no_function_over_100_lines_and_no_file_over_600():
    too_long = []
    for path in _module_files().values():
        text = path.read_text()
        rel = path.relative_to(ROOT)
        if len(text.splitlines()) > MAX_FILE_LINES:
            too_long.append(f"{rel}: {len(text.splitlines())} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    too_long.append(f"{rel}:{node.lineno}: {node.name}, {n} lines")
    assert not too_long, f"over {MAX_FUNCTION_LINES} lines a function or {MAX_FILE_LINES} a file:\n" + "\n".join(too_long)


def test_library_never_imports_scripts_baselines_or_agents():
    code = ("import sys, numpy as np, gymnasium as gym, loco_env, loco_env.sb3, loco_env.render\n"
            "e = gym.make('LocoTraction-v0'); e.reset(seed=0); e.step(np.zeros(6, np.float32))\n"
            "bad = [m for m in sys.modules if m.split('.')[0] in ('baselines', 'agents', 'train', 'tools') "
            "or m.startswith('loco_env.tools')]\nassert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_baselines_run_without_the_training_stack():
    """Every baseline builds and steps with torch, stable-baselines3 and the agents package
    unimportable (as in a core-only install, ``pip install -e .``)."""
    code = ("import sys\n"
            "for m in ('torch', 'stable_baselines3', 'sb3_contrib', 'yaml', 'agents', 'train'): sys.modules[m] = None\n"
            "import numpy as np, baselines, loco_env.suite\n"
            "from loco_env.vector import LocoTractionVectorEnv\n"
            "v = LocoTractionVectorEnv(num_envs=2, privileged=True)\n"
            "for name in baselines.NAMES:\n"
            "    pol = baselines.make(name, v); obs, _ = v.reset(seed=[0, 1])\n"
            "    for t in range(3): obs, *_ = v.step(pol.predict(obs, episode_start=None if t else np.ones(2, bool))[0])\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
