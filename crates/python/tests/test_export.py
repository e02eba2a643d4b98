"""Exports from Python (the library's, as `softplan export`): bags read back as the plan,
NPZ archives numpy reads, JointTrajectory YAML; the errors of what cannot be exported."""

import numpy as np
import pytest

import softplan


def test_a_plan_as_a_bag_reads_back(arm, line_plan, tmp_path):
    out = softplan.export(line_plan, "rosbag", tmp_path / "bag")
    assert out["path"].endswith("bag") and out["description"].startswith("rosbag2 bag")
    back = softplan.read_trajectory(arm, tmp_path / "bag")
    np.testing.assert_allclose(back.q, line_plan.trajectory.q, atol=1e-12)
    np.testing.assert_allclose(back.t, line_plan.trajectory.t, atol=1e-9)
    also = softplan.read_trajectory(arm, tmp_path / "bag", format="rosbag", topic="/softplan/joint_trajectory")
    np.testing.assert_array_equal(also.q, back.q)


def test_npz_and_yaml(arm, line_plan, tmp_path):
    softplan.export(line_plan.trajectory, "npz", tmp_path / "plan.npz")
    z = np.load(tmp_path / "plan.npz")
    np.testing.assert_array_equal(z["q_rad"], line_plan.trajectory.q)
    assert list(z["chambers"]) == arm.chamber_names
    y = softplan.export(line_plan, "yaml", tmp_path / "jt.yaml", rate_hz=50.0)
    text = (tmp_path / "jt.yaml").read_text()
    assert "joint_names" in text and "points" in text and "JointTrajectory" in y["description"]
    r = softplan.simulate(arm, line_plan, settle_s=0.2)
    softplan.export(r, "npz", tmp_path / "sim.npz")
    s = np.load(tmp_path / "sim.npz")
    np.testing.assert_array_equal(s["tip_m"], r.tip)
    np.testing.assert_array_equal(s["valve_command_pa"], r.valve_commands)
    assert set(softplan.EXPORT_FORMATS) == {"rosbag", "yaml", "goal-yaml", "npz"}


def test_what_cannot_be_exported(arm, line_plan, tmp_path):
    r = softplan.simulate(arm, line_plan, settle_s=0.2)
    with pytest.raises(softplan.TrajectoryError, match="no planned JointTrajectory"):
        softplan.export(r, "yaml", tmp_path / "x.yaml")
    with pytest.raises(softplan.InvalidInputError) as info:
        softplan.export(line_plan, "pdf", tmp_path / "x.pdf")
    assert info.value.field == "format" and info.value.value == "pdf"
    other = softplan.Robot.load(str(softplan_root() / "robots" / "tri_chamber_arm.toml"))
    with pytest.raises(softplan.TrajectoryError, match="was planned for robot"):
        softplan.export(line_plan, "npz", tmp_path / "x.npz", robot=other)
    with pytest.raises(TypeError):
        softplan.export({"t": []}, "npz", tmp_path / "x.npz")


def softplan_root():
    import pathlib

    return pathlib.Path(__file__).resolve().parents[3]
