"""Robots: loading, evaluations (shapes, dtypes, values against independent derivations), IK,
errors for bad input."""

import numpy as np
import pytest

import softplan
from softplan import InvalidInputError, RobotError, RobotFileError

RNG = np.random.default_rng(7)


def random_state(arm):
    lo, hi = arm.limits
    q = RNG.uniform(0.5 * lo, 0.5 * hi)
    return q, RNG.normal(size=arm.nq), RNG.normal(size=arm.nq)


def test_default_robot_facts(arm, root):
    assert arm.name == "bellows_arm" and arm.nq == 6
    assert arm.coordinate_names[0] == "joint0.u"
    assert len(arm.chamber_names) == 12
    lo, hi = arm.limits
    assert lo.dtype == np.float64 and lo.shape == (6,) and np.all(lo < hi)
    loaded = softplan.Robot.load(root / "robots" / "bellows_arm.toml")
    q, qd, qdd = random_state(arm)
    np.testing.assert_array_equal(loaded.eval(q, qd, qdd).tau, arm.eval(q, qd, qdd).tau)


def test_eval_shapes_and_dtypes(arm):
    q, qd, qdd = random_state(arm)
    e = arm.eval(q, qd, qdd)
    for name, shape in [("tip_position", (3,)), ("tip_rotation", (3, 3)), ("tau", (6,)), ("tau_passive", (6,)), ("gravity", (6,)), ("bias", (6,)), ("mass_matrix", (6, 6)), ("pressures", (12,))]:
        a = getattr(e, name)
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == shape, name
    np.testing.assert_allclose(e.tip_rotation @ e.tip_rotation.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(e.mass_matrix, e.mass_matrix.T, atol=0)
    assert np.all(np.linalg.eigvalsh(e.mass_matrix) > 0)


def test_eval_is_eq1(arm):
    """tau = M qdd + bias + passive, and K_prs p = tau (the allocation reproduces tau)."""
    q, qd, qdd = random_state(arm)
    e = arm.eval(q, qd, qdd)
    np.testing.assert_allclose(e.tau, e.mass_matrix @ qdd + e.bias + e.tau_passive, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(arm.eval(q).gravity, arm.eval(q, np.zeros(6), None).bias, atol=1e-12)
    np.testing.assert_allclose(arm.pressure_torque(e.pressures), e.tau, rtol=1e-9, atol=1e-8)


def test_forward_dynamics_inverts_inverse_dynamics(arm):
    q, qd, qdd = random_state(arm)
    e = arm.eval(q, qd, qdd)
    np.testing.assert_allclose(arm.forward_dynamics(q, qd, e.tau), qdd, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(arm.forward_dynamics(q, qd, pressures=e.pressures), qdd, rtol=1e-6, atol=1e-6)


def test_derivatives_against_finite_differences(arm):
    q, qd, qdd = random_state(arm)
    d = arm.derivatives(q, qd, qdd)
    h = 1e-6
    for j in range(arm.nq):
        e = np.zeros(arm.nq)
        e[j] = h
        fd_q = (arm.eval(q + e, qd, qdd).tau - arm.eval(q - e, qd, qdd).tau) / (2 * h)
        fd_qd = (arm.eval(q, qd + e, qdd).tau - arm.eval(q, qd - e, qdd).tau) / (2 * h)
        fd_p = (arm.eval(q + e, qd, qdd).pressures - arm.eval(q - e, qd, qdd).pressures) / (2 * h)
        np.testing.assert_allclose(d.dtau_dq[:, j], fd_q, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(d.dtau_dqd[:, j], fd_qd, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(d.dp_dq[:, j], fd_p, rtol=1e-5, atol=1e-2)
    np.testing.assert_allclose(d.mass_matrix, arm.eval(q).mass_matrix, atol=1e-12)
    assert d.dp_dqdd.shape == (12, 6)


def test_tip_jacobian_against_finite_differences(arm):
    q, _, _ = random_state(arm)
    jac = arm.tip_jacobian(q)
    assert jac.shape == (6, 6)
    h = 1e-6
    for j in range(arm.nq):
        e = np.zeros(arm.nq)
        e[j] = h
        fd = (arm.eval(q + e).tip_position - arm.eval(q - e).tip_position) / (2 * h)
        np.testing.assert_allclose(jac[:3, j], fd, atol=1e-7)


def test_ik_round_trip(arm):
    q, _, _ = random_state(arm)
    target = arm.eval(q).tip_position
    sol = arm.ik(target)
    assert sol.converged and sol.residual < 1e-8
    np.testing.assert_allclose(arm.eval(sol.q).tip_position, target, atol=1e-8)
    lo, hi = arm.limits
    assert np.all(sol.q >= lo) and np.all(sol.q <= hi)


def test_text_and_pickle_round_trip(arm, root):
    import pickle

    text = (root / "robots" / "bellows_arm.toml").read_text()
    q, qd, qdd = random_state(arm)
    for robot in [softplan.Robot.from_toml(text), softplan.Robot.from_text(text, "toml"), arm]:
        again = pickle.loads(pickle.dumps(robot))
        np.testing.assert_array_equal(again.eval(q, qd, qdd).pressures, arm.eval(q, qd, qdd).pressures)
    # URDF text pickles too (with its tip link), and the info has the CLI's keys.
    chain = softplan.Robot.from_urdf(URDF, "pendulum.urdf", "arm")
    assert pickle.loads(pickle.dumps(chain)).nq == 1
    info = arm.info()
    assert info["nq"] == 6 and info["coordinates"][0]["name"] == "joint0.u"
    assert info["chambers"][0]["p_max_pa"] == 310000.0 and len(arm.chamber_names) == 12


URDF = """<robot name="pendulum">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 -0.5"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="hinge" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
</robot>"""


def test_urdf_pendulum_gravity(tmp_path):
    """A point-ish mass 2 kg at 0.5 m: G(q) = m g l sin(q) about y."""
    path = tmp_path / "pendulum.urdf"
    path.write_text(URDF)
    r = softplan.Robot.load(path)
    assert r.nq == 1 and r.chamber_names == []
    e = r.eval([0.3])
    assert e.pressures is None
    assert abs(abs(e.gravity[0]) - 2 * 9.81 * 0.5 * np.sin(0.3)) < 1e-9
    with pytest.raises(RobotError) as info:
        r.static_pressures([0.3])
    assert info.value.kind == "NotPressureActuated"
    with pytest.raises(softplan.SimulationError) as info:
        softplan.simulate(r, softplan.step_reference([0.0], [0.1]))
    assert "no pressure actuation" in str(info.value) and "pendulum" in str(info.value)


def test_bad_robot_file_errors(tmp_path, root):
    text = (root / "robots" / "bellows_arm.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("mass = 2.653", "mass = -2.653", 1))
    with pytest.raises(RobotFileError) as info:
        softplan.Robot.load(bad)
    e = info.value
    assert e.file == str(bad) and e.field == "segment[0].mass" and e.value == "-2.653"
    assert e.kind == "InvalidParameter" and str(bad) in str(e) and "segment[0].mass" in str(e)
    with pytest.raises(RobotFileError) as info:
        softplan.Robot.load(tmp_path / "missing.toml")
    assert info.value.kind == "Io" and info.value.file.endswith("missing.toml")
    with pytest.raises(RobotFileError) as info:
        softplan.Robot.load(tmp_path / "robot.xyz")
    assert info.value.kind == "UnknownFormat"
    with pytest.raises(RobotFileError) as info:
        softplan.Robot.from_toml("name = 3", "inline.toml")
    assert info.value.kind == "Parse" and info.value.file == "inline.toml"
    assert isinstance(info.value, softplan.SoftplanError)


def test_bad_state_errors(arm):
    with pytest.raises(InvalidInputError) as info:
        arm.eval(np.zeros(5))
    assert info.value.field == "q" and info.value.value == "5"
    assert isinstance(info.value, ValueError)
    q = np.zeros(6)
    q[2] = np.nan
    with pytest.raises(InvalidInputError) as info:
        arm.ik([np.nan, 0, 0])
    assert info.value.field == "target[0]"
    with pytest.raises(InvalidInputError):
        arm.eval(np.zeros((2, 3)))
