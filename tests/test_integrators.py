"""The integrators' registry (``loco_env/physics/integrators.py``, issue 38): one row per integrator, a
module of its own in ``physics/step/``, the code the layout packs and the kernel dispatches on."""
import ast
import importlib
import inspect
import textwrap

import numpy as np
import pytest

import loco_env as le
from loco_env import params
from loco_env.physics import integrators, step
from loco_env.physics.integrators import REGISTRY, integrator
from loco_env.physics.layout import P_INTEGRATOR, pack_model
from loco_env.physics.loco import LocoPhysics
from loco_env.versions import VERSIONS

CODE_NAMES = {v: k for k, v in vars(integrators).items() if k.isupper() and isinstance(v, int) and not k.startswith("_")
              and k.lower() not in integrators.FRICTION_EVENTS}  # the friction-event modes' codes are not integrators


def test_names_and_codes_are_distinct_and_named():
    assert len({r.name for r in REGISTRY}) == len({r.code for r in REGISTRY}) == len(REGISTRY)
    assert (integrators.IMPLICIT_EULER, integrators.TRBDF2, integrators.BALANCED) == (0, 1, 2)
    assert all(r.code in CODE_NAMES for r in REGISTRY)


@pytest.mark.parametrize("row", REGISTRY, ids=lambda r: r.name)
def test_each_row_has_its_module_and_packs_its_code(row):
    module = importlib.import_module(f"loco_env.physics.step.{row.module}")
    assert callable(module.advance) and row.summary and row.order in (1, 2)
    assert integrator(row.name) is row
    pm = pack_model(le.ModelParams(integrator=row.name, substep=row.default_substep))
    assert pm.P[P_INTEGRATOR] == row.code


def test_advance_row_dispatches_each_code_to_its_module():
    """``if code == NAME: module.advance(...)`` once per registry row, and nothing else (a code without
    its line must not fall into another integrator's branch)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(step.advance_row.py_func)))
    branches = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Compare):
            const = node.test.comparators[0]
            assert isinstance(node.test.ops[0], ast.Eq) and isinstance(const, ast.Name), ast.unparse(node.test)
            call = node.body[0].value
            branches[const.id] = call.func.value.id
    assert branches == {CODE_NAMES[r.code]: r.module for r in REGISTRY}


def test_an_unknown_code_raises_in_the_kernel():
    phys = LocoPhysics(1, le.ModelParams())
    phys.model.P[P_INTEGRATOR] = max(r.code for r in REGISTRY) + 1
    with pytest.raises(ValueError, match="integrator code"):
        phys.step(np.zeros((1, 6)))


def test_an_unknown_name_is_a_value_error_naming_the_valid_ones():
    for make in (lambda: integrator("bogus"), lambda: le.ModelParams(integrator="bogus")):
        with pytest.raises(ValueError, match="bogus") as e:
            make()
        assert all(r.name in str(e.value) for r in REGISTRY)


def test_the_registry_names_the_versions_that_use_each_integrator():
    for row in REGISTRY:
        uses = tuple(v for v, kw in VERSIONS.items() if kw.get("integrator", "implicit_euler") == row.name)
        assert row.versions == uses, row.name
    assert {v for r in REGISTRY for v in r.versions} == set(VERSIONS)


def test_params_derives_its_integrator_tables_from_the_registry():
    assert params.INTEGRATORS == tuple(r.name for r in REGISTRY) == ("implicit_euler", "trbdf2", "trbdf2_balanced")
    assert params.DEFAULT_SUBSTEP == {r.name: r.default_substep for r in REGISTRY}
    assert integrators._CONTROL_PERIOD == params.DEFAULT_CONTROL_PERIOD
    assert params.DEFAULT_SUBSTEP == {"implicit_euler": 0.5e-3, "trbdf2": 1e-3,
                                      "trbdf2_balanced": params.DEFAULT_CONTROL_PERIOD / 3}
