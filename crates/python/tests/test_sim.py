"""The simulator from Python: presets, time series shapes, statistics, files, errors."""

import json

import numpy as np
import pytest

import softplan
from softplan import SimulationError


def test_simulate_shapes_and_statistics(arm, line_plan):
    r = softplan.simulate(arm, line_plan, settle_s=0.5, output_rate_hz=50.0)
    n = len(r.t)
    assert n == pytest.approx((line_plan.trajectory.duration + 0.5) * 50 + 1, abs=1)
    for name, shape in [("q", (n, 6)), ("qd", (n, 6)), ("reference_q", (n, 6)), ("pressures", (n, 12)), ("reference_pressures", (n, 12)), ("valve_commands", (n, 12)), ("tip", (n, 3)), ("reference_tip", (n, 3))]:
        a = getattr(r, name)
        assert a.dtype == np.float64 and a.shape == shape, name
    # The statistics use every joint tick; recorded at the joint rate, the series holds them
    # all, and the whole-run table follows from the recorded tips.
    full = softplan.simulate(arm, line_plan, settle_s=0.5, output_rate_hz=r.settings["controller"]["joint_rate_hz"])
    tab = softplan.error_table(full.t, full.tip, full.reference_tip)
    for row in ("mean", "median", "max"):
        assert full.statistics["overall"][row]["total"] == pytest.approx(tab[row]["total"], rel=1e-12)
    assert tab["max"]["total"] == pytest.approx(np.max(np.linalg.norm(full.tip - full.reference_tip, axis=1)), rel=1e-12)
    assert full.statistics == r.statistics
    assert r.perturbations == [] and r.valve_model == "lag"
    assert r.table["median"]["total"] < 0.01


def test_presets_and_seeds(arm, line_plan):
    a = softplan.simulate(arm, line_plan, plant="hardware-like", seed=3, settle_s=0.2)
    b = softplan.simulate(arm, line_plan, plant="hardware-like", seed=3, settle_s=0.2)
    c = softplan.simulate(arm, line_plan, plant="hardware-like", seed=4, settle_s=0.2)
    np.testing.assert_array_equal(a.tip, b.tip)
    assert not np.array_equal(a.tip, c.tip)
    assert a.perturbations and a.settings["plant"]["seed"] == 3
    hw = softplan.simulation_preset("plant", "hardware-like")
    d = softplan.simulate(arm, line_plan, plant=dict(hw, seed=3), settle_s=0.2)
    np.testing.assert_array_equal(a.tip, d.tip)
    o = softplan.simulate(arm, line_plan, valve="orifice", controller="paper-pid", settle_s=0.2)
    assert o.valve_model == "orifice" and o.command_kind == "pwm-duty"
    assert np.all(np.abs(o.valve_commands) <= 1.0)


def test_step_reference(arm):
    q1 = np.array([0.2, -0.1, 0.3, 0.0, -0.2, 0.1])
    r = softplan.simulate(arm, softplan.step_reference(np.zeros(6), q1), controller="paper-pid", settle_s=3.0)
    np.testing.assert_allclose(r.q[-1], q1, atol=1e-2)
    np.testing.assert_allclose(r.reference_q[-1], q1, atol=0)


def test_settings_round_trip(arm, line_plan, tmp_path):
    r = softplan.simulate(arm, line_plan, settle_s=0.2)
    again = softplan.simulate(arm, line_plan, settings=r.settings)
    np.testing.assert_array_equal(again.tip, r.tip)
    files = r.write_files(tmp_path / "run")
    assert sorted(p.rsplit("/", 1)[1] for p in files) == ["simulation.json", "statistics.csv", "statistics.json", "timeseries.csv"]
    saved = json.loads((tmp_path / "run" / "statistics.json").read_text())
    assert saved == r.statistics


def test_simulation_errors(arm, line_plan):
    with pytest.raises(SimulationError) as info:
        softplan.simulate(arm, line_plan, plant="nope")
    assert info.value.kind == "UnknownPreset" and info.value.field == "plant" and info.value.value == "nope"
    with pytest.raises(SimulationError) as info:
        softplan.simulate(arm, line_plan, output_rate_hz=-5.0)
    assert info.value.kind == "InvalidSetting" and info.value.field == "output_rate_hz" and info.value.value == "-5.0"
    with pytest.raises(SimulationError) as info:
        softplan.simulate(arm, softplan.step_reference(np.zeros(5), np.zeros(5)))
    assert "5" in str(info.value)
    with pytest.raises(SimulationError) as info:
        softplan.simulate(arm, line_plan, settings={"no_such_field": 1})
    assert "no_such_field" in str(info.value)


def test_the_controller_registry(arm, line_plan):
    names = [c["name"] for c in softplan.controllers()]
    assert names == ["pid", "paper-pid", "feedforward-uncompensated", "mpc"]
    assert next(c for c in softplan.controllers() if c["name"] == "pid")["aliases"] == ["default"]
    # `default` and `pid` are the same controller; `paper-pid` is the PID-only cascade.
    a = softplan.simulate(arm, line_plan, controller="default", settle_s=0.2)
    b = softplan.simulate(arm, line_plan, controller="pid", settle_s=0.2)
    np.testing.assert_array_equal(a.tip, b.tip)
    p = softplan.simulate(arm, line_plan, controller="paper-pid", settle_s=0.2)
    assert p.settings["controller"]["feedforward"]["enabled"] is False
    assert p.table["median"]["total"] > a.table["median"]["total"]
    with pytest.raises(SimulationError) as info:
        softplan.simulate(arm, line_plan, controller="nope")
    assert info.value.kind == "UnknownController" and info.value.field == "controller" and info.value.value == "nope"


def test_the_replanner_from_python(arm):
    short = softplan.plan(arm, "paper-line", max_steps=6)
    r = softplan.simulate(arm, short, controller="mpc", settle_s=0.2)
    assert r.raw["controller"]["name"] == "mpc" and r.raw["controller"]["solves"] > 0
    assert r.table["max"]["total"] < 0.05
    g = softplan.simulate(arm, short, controller="mpc", goal=[short.trajectory.tip[-1]], settle_s=0.2, mpc_settings={"knots": 4})
    assert g.raw["controller"]["solves"] > 0
    with pytest.raises(SimulationError) as info:
        softplan.simulate(arm, softplan.step_reference(np.zeros(6), np.zeros(6)), controller="mpc")
    assert info.value.kind == "ControllerNeeds"
    with pytest.raises(SimulationError) as info:
        softplan.simulate(arm, short, controller="mpc", mpc_settings={"knots": 0})
    assert info.value.field == "mpc.knots"


def test_reference_of_is_the_plan(line_plan):
    ref = softplan.reference_of(line_plan)
    tr = line_plan.trajectory
    assert ref["kind"] == "trajectory"
    np.testing.assert_array_equal(ref["q"], tr.q)
    np.testing.assert_array_equal(ref["pressures"], tr.pressures)
    np.testing.assert_array_equal(ref["tip"], tr.tip)
