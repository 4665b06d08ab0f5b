"""The Python API around the estimator (issue 14, item 9): bad values name their key, a path
is a config, configurations pickle and copy, copies do not share C++ state, and one estimator
used from two threads never interleaves its state. Also: the data contract Python sees is the
C++ schema's (estimator/schema.hpp)."""

from __future__ import annotations

import copy
import pickle
import re
import threading

import numpy as np
import pandas as pd
import pytest

import tyrefric
from tyrefric import estimator as est_mod
from tyrefric.estimator import INPUT_COLUMNS, OUTPUT_COLUMNS, Estimator


@pytest.fixture(scope="module")
def config():
    return tyrefric.load_config()


def _sample(t=0.0):
    # A car driving straight at 20 m/s: any finite numbers would do for these checks.
    return {"t": t, "steering_wheel_angle": 0.0, "ay": 0.0, "yaw_rate": 0.0, "vx_sensor": 20.0, "vy_sensor": 0.0,
            "tie_rod_force_fl": 0.0, "tie_rod_force_fr": 0.0, "arm_angle_fl": 0.0, "arm_angle_fr": 0.0}


def _drive(n=2000):
    t = np.arange(n) * 0.005
    frame = pd.DataFrame({c: np.zeros(n) for c in INPUT_COLUMNS})
    frame["t"] = t
    frame["vx_sensor"] = 20.0
    frame["ay"] = 3.0 * np.sin(t)
    frame["yaw_rate"] = 0.15 * np.sin(t)
    frame["steering_wheel_angle"] = 0.5 * np.sin(t)
    frame["tie_rod_force_fl"] = 800.0 * np.sin(t)
    frame["tie_rod_force_fr"] = -800.0 * np.sin(t)
    return frame


@pytest.mark.parametrize("value, shown", [("abc", "str 'abc'"), (None, "NoneType None"), ([1.0], "list [1.0]")])
def test_a_bad_value_in_step_names_the_key(config, value, shown):
    sample = _sample()
    sample["ay"] = value
    with pytest.raises(TypeError, match="^" + re.escape(f"input 'ay': expected a number, got {shown}") + "$"):
        Estimator(config).step(sample)


def test_an_optional_input_with_a_bad_value_is_named_too(config):
    sample = _sample()
    sample["drive_torque"] = "12 Nm"
    with pytest.raises(TypeError, match="^input 'drive_torque': expected a number"):
        Estimator(config).step(sample)


def test_duplicate_and_non_numeric_columns_in_run_are_named(config):
    frame = pd.concat([_drive(10), _drive(10)[["ay"]]], axis=1)
    with pytest.raises(ValueError, match="^duplicate input column\\(s\\): 'ay'$"):
        Estimator(config).run(frame)
    frame = _drive(10)
    frame["yaw_rate"] = "fast"
    with pytest.raises(TypeError, match="^input column 'yaw_rate': expected numbers"):
        Estimator(config).run(frame)


def test_a_path_is_a_configuration(config, tmp_path):
    by_path = Estimator(tyrefric.default_config_path())
    by_str = Estimator(str(tyrefric.default_config_path()))
    frame = _drive(200)
    expected = Estimator(config).run(frame)
    pd.testing.assert_frame_equal(by_path.run(frame), expected)
    pd.testing.assert_frame_equal(by_str.run(frame), expected)
    with pytest.raises(FileNotFoundError, match="nope.toml"):
        Estimator(tmp_path / "nope.toml")


def test_configurations_pickle_and_copy(config):
    frame = _drive(300)
    expected = Estimator(config).run(frame)
    for other in (pickle.loads(pickle.dumps(config)), copy.deepcopy(config), copy.copy(config)):
        assert isinstance(other, tyrefric.EstimatorConfig)
        assert other.has_can and other.source == config.source
        assert other.to_dict() == config.to_dict()
        pd.testing.assert_frame_equal(Estimator(other).run(frame), expected)
    # An estimator-only configuration (no [can]) pickles as itself too.
    bare = tyrefric._core.estimator.load_config(str(tyrefric.default_config_path()))
    assert not pickle.loads(pickle.dumps(bare)).has_can


def test_a_copied_estimator_does_not_share_state(config):
    frame = _drive(400)
    first, rest = frame.iloc[:200], frame.iloc[200:]
    a = Estimator(config)
    a.run(first)
    for b in (copy.copy(a), copy.deepcopy(a)):
        assert b._core is not a._core
    b = copy.copy(a)
    continued = b.run(rest)
    # b continues from a's state: the same as one estimator over the whole drive...
    whole = Estimator(config).run(frame).iloc[200:]
    pd.testing.assert_frame_equal(continued, whole)
    # ...and running b did not move a: a over `rest` gives the same rows again.
    pd.testing.assert_frame_equal(a.run(rest), continued)


def test_two_threads_on_one_estimator_take_turns(config):
    frame = _drive(4000)
    reference = Estimator(config)
    first, second = reference.run(frame), reference.run(frame)
    assert not first.equals(second)  # the state carries over: order matters, so interleaving would show
    shared = Estimator(config)
    results = [None, None]

    def work(k):
        results[k] = shared.run(frame)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    ordered = sorted(results, key=lambda r: r.equals(second))
    pd.testing.assert_frame_equal(ordered[0], first)
    pd.testing.assert_frame_equal(ordered[1], second)


def test_the_python_constants_are_the_schemas():
    from tyrefric import _core

    names = [d["name"] for d in est_mod.OUTPUTS]
    assert list(OUTPUT_COLUMNS) == names == list(_core.pipeline.OUTPUT_COLUMNS)
    assert len(set(names)) == len(names)
    assert names[0] == "t" and names[-3:] == ["flags_fl", "flags_fr", "vehicle_flags"]
    assert all(d["unit"] and d["description"] for d in est_mod.OUTPUTS)
    assert list(est_mod.SIGNALS) == [d["name"] for d in est_mod.INPUTS]
    assert "drive_torque" in est_mod.OPTIONAL_INPUT_COLUMNS and "drive_torque" in est_mod.SIGNALS
    roles = {d["name"]: d["role"] for d in est_mod.FLAG_TABLE}
    fault = sum(d["bit"] for d in est_mod.FLAG_TABLE if d["role"] == "fault")
    regime = sum(d["bit"] for d in est_mod.FLAG_TABLE if d["role"] == "regime")
    assert int(est_mod.FAULT_FLAGS) == fault and int(est_mod.BLOCKING_FLAGS) == fault | regime
    assert roles["estimate_invalid"] == "info" and roles["stale_input"] == "fault"
    # The CAN output carries the columns the schema marks for it (estimator_output.dbc).
    assert {d["can_signal"] for d in est_mod.OUTPUTS if d["can_signal"]} == {
        "MuPotential", "MuPotentialStd", "MuUsed", "AdhesionFraction", "TimeSinceUpdate"}
