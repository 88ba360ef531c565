"""The energy model against physics: balances, identities and limiting cases (MODEL.md)."""

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core.energy.drivetrain import AxisArrays, gears_and_friction, motors_and_inverters
from core.energy.model import EnergyModel
from core.energy.results import BREAKDOWN_KEYS
from core.energy.steady import WaitModes
from core.robot.payload import Payload, Wrench
from core.robot.robot import load_robot
from core.trajectory.synthetic import at_rest, rest_to_rest
from core.trajectory.trajectory import JointTrajectory

ROBOTS = ["kr210_r2700", "ur10"]
RATED_PAYLOAD = {"kr210_r2700": 210.0, "ur10": 10.0}
DT = 0.002


def lift_motion(robot_name: str, duration: float = 2.0, dt: float = DT) -> JointTrajectory:
    """A motion that raises the flange: the shoulder axis moves the arm up."""
    robot = load_robot(robot_name)
    if robot_name == "kr210_r2700":
        q0 = np.radians([0.0, -40.0, 100.0, 0.0, 30.0, 0.0])
        q1 = np.radians([20.0, -90.0, 90.0, 10.0, 40.0, 0.0])
    else:
        q0 = robot.home + np.array([0.0, 0.6, -0.5, 0.0, 0.0, 0.0])
        q1 = robot.home + np.array([0.3, -0.2, 0.2, 0.1, 0.0, 0.0])
    return rest_to_rest(q0, q1, duration, dt, source="lift")


@st.composite
def motions(draw):
    name = draw(st.sampled_from(ROBOTS))
    robot = load_robot(name)
    lo = np.maximum(robot.q_min, -3.0)
    hi = np.minimum(robot.q_max, 3.0)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    u0 = np.array(draw(st.lists(st.floats(-0.6, 0.6), min_size=6, max_size=6)))
    u1 = np.array(draw(st.lists(st.floats(-0.6, 0.6), min_size=6, max_size=6)))
    wob = np.array(draw(st.lists(st.floats(-0.2, 0.2), min_size=6, max_size=6)))
    duration = draw(st.floats(0.6, 3.0))
    k = draw(st.integers(1, 3))
    traj = rest_to_rest(mid + half * u0, mid + half * u1, duration, DT, wobble=wob, k=k)
    mass = draw(st.floats(0.0, RATED_PAYLOAD[name]))
    com = draw(st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3))
    wait = draw(st.floats(0.0, 30.0))
    return name, traj, Payload.point(mass, tuple(com)), wait


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    motions(),
    st.one_of(st.none(), st.floats(0.0, 30.0)),
    st.one_of(st.none(), st.floats(0.0, 30.0)),
)
def test_energy_balance_closes(case, t_brake, t_off):
    """MODEL.md §8 on random rest-to-rest motions of both robots, through every power
    mode of the wait (docs/power_modes.md)."""
    name, traj, payload, wait = case
    robot = load_robot(name)
    modes = WaitModes.of(robot.drive, t_brake, t_off)
    result = EnergyModel(robot, payload, modes=modes).evaluate(traj, t_fix=traj.duration + wait)
    assert set(result.breakdown) == set(BREAKDOWN_KEYS)
    total = sum(result.breakdown.values())
    assert total == pytest.approx(result.e_grid, rel=1e-6)
    assert result.e_grid == pytest.approx(result.e_mov + result.e_steady, rel=1e-12)
    assert result.e_total == pytest.approx(result.e_grid - result.breakdown["capacitor_end"])
    for key in ("rectifier_loss", "inverter_loss", "copper", "core", "friction", "chopper"):
        assert result.breakdown[key] >= 0.0, key
    assert result.breakdown["kinetic"] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("name", ROBOTS)
def test_mechanical_terms_match_pinocchio(name):
    """Potential energy from a model built independently, payload appended by pinocchio."""
    robot = load_robot(name)
    traj = lift_motion(name)
    mass = RATED_PAYLOAD[name]
    result = EnergyModel(robot, Payload.point(mass, (0.1, 0.0, 0.05))).evaluate(traj)

    model = pin.buildModelFromUrdf(str(robot.urdf_path))
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    frame = model.frames[model.getFrameId(robot.flange_frame)]
    body = pin.Inertia(mass, np.array([0.1, 0.0, 0.05]), np.zeros((3, 3)))
    model.appendBodyToJoint(frame.parentJoint, body, frame.placement)
    data = model.createData()
    pot = [pin.computePotentialEnergy(model, data, q) for q in (traj.q[0], traj.q[-1])]
    assert result.breakdown["potential"] == pytest.approx(pot[1] - pot[0], rel=1e-9)

    # The work the joints did equals the change of potential and balancer energy
    # (rest to rest), to the accuracy of the quadrature.
    qd = traj.qd[:-1]
    work = float(np.sum(result.trace.tau_j[:-1] * qd) * traj.dt)
    stored = result.breakdown["potential"] + result.breakdown["balancer"]
    assert work == pytest.approx(stored, rel=1e-6, abs=1e-3)

    # Halfway, the kinetic energy of a moving arm is pinocchio's plus the rotors'.
    model_e = EnergyModel(robot, Payload.point(mass, (0.1, 0.0, 0.05)))
    k = traj.n_samples // 2
    kin, _, _ = model_e.mechanical_energy(traj.q[k], traj.qd[k])
    qd_m = robot.drive.gear_matrix @ traj.qd[k]
    j_rot = robot.drive.axis_array("J_m") + robot.drive.axis_array("J_g")
    expected = pin.computeKineticEnergy(model, data, traj.q[k], traj.qd[k])
    assert kin == pytest.approx(expected + 0.5 * np.sum(j_rot * qd_m**2), rel=1e-9)


@pytest.mark.parametrize("name", ROBOTS)
def test_motor_power_identity(name):
    """P_m = R i_m² + R_c i_c² + L i_t di_t/dt + tau_m qd_m at every sample (MODEL.md §3)."""
    robot = load_robot(name)
    tr = EnergyModel(robot, Payload.point(RATED_PAYLOAD[name])).evaluate(lift_motion(name)).trace
    d = robot.drive
    R, R_c, L = d.axis_array("R"), d.axis_array("R_c"), d.axis_array("L")
    di_t = np.gradient(tr.i_t, tr.dt, axis=0)
    rhs = R * tr.i_m**2 + R_c * tr.i_c**2 + L * tr.i_t * di_t + tr.tau_m * tr.qd_m
    np.testing.assert_allclose(tr.p_m, rhs, rtol=1e-9, atol=1e-9 * np.abs(tr.p_m).max())
    np.testing.assert_allclose(tr.i_m, tr.i_t + tr.i_c)
    # Inverter losses are non-negative and as §4 says.
    K_cond, K_sw = d.axis_array("K_cond"), d.axis_array("K_sw")
    np.testing.assert_allclose(tr.p_inv - tr.p_m, K_cond * tr.i_m**2 + K_sw * np.abs(tr.i_m))
    np.testing.assert_allclose(tr.p_bus, tr.p_inv.sum(axis=1))


def holding_power_by_hand(name: str, q: np.ndarray, payload: Payload) -> float:
    """Grid power of a robot holding still at q, brakes released, computed from MODEL.md."""
    robot = load_robot(name)
    d = robot.drive
    model = EnergyModel(robot, payload)
    tau_g = model.body.gravity(q)
    if d.balancer is not None:
        phi = d.balancer.direction * (q[d.balancer.axis] - d.balancer.q_up)
        tau_g[d.balancer.axis] += -d.balancer.T_bal * np.sin(phi)
    tau_m = np.linalg.solve(d.gear_matrix.T, tau_g)
    i = tau_m / d.axis_array("K_t")
    p_bus = np.sum(d.axis_array("R") * i**2)
    p_bus += np.sum(d.axis_array("K_cond") * i**2 + d.axis_array("K_sw") * np.abs(i))
    i_dc = p_bus / d.bus.V_nom
    p_rec = p_bus + d.bus.K_rec_cond * i_dc**2 + d.bus.K_rec_sw * i_dc
    return p_rec + d.P_const + d.P_br


@pytest.mark.parametrize("name", ROBOTS)
def test_robot_at_rest_draws_holding_power_then_constant_only(name):
    robot = load_robot(name)
    d = robot.drive
    payload = Payload.point(RATED_PAYLOAD[name])
    q = robot.home
    p_hold = holding_power_by_hand(name, q, payload)
    model = EnergyModel(robot, payload)
    short = model.evaluate(at_rest(q, 1.0, DT), t_fix=1.0 + 0.5 * min(d.t_brake, 10.0))
    assert short.e_total == pytest.approx(p_hold * short.t_fix, rel=1e-9)
    wait = d.t_brake + 40.0
    long = model.evaluate(at_rest(q, 1.0, DT), t_fix=1.0 + wait)
    expected = p_hold * (1.0 + d.t_brake) + d.P_const * (wait - d.t_brake)
    assert long.e_total == pytest.approx(expected, rel=1e-9)
    assert long.breakdown["brake"] == pytest.approx(d.P_br * (1.0 + d.t_brake))
    assert long.steady.p_ir_braked == d.P_const


@pytest.mark.parametrize("name", ROBOTS)
def test_closed_form_steady_phase_equals_sampled_one(name):
    """Waiting in closed form = the same wait sampled through the whole chain, starting
    with a charged capacitor that must drain first."""
    robot = load_robot(name)
    model = EnergyModel(robot, Payload.point(RATED_PAYLOAD[name]))
    q = robot.home + 0.3
    charge = 0.8 * robot.drive.bus.E_max
    wait = min(3.0, robot.drive.t_brake)
    closed = model.evaluate(at_rest(q, DT, DT), t_fix=wait + DT, e_c0=charge)
    sampled = model.evaluate(at_rest(q, wait + DT, DT), e_c0=charge)
    assert closed.steady.t_drain > 0.0
    # Sampled, the capacitor runs empty part-way through one sample: a fraction f of it
    # comes from the rectifier, whose quadratic loss K (f p / V)² dt then differs from
    # the exact switch by at most K (p / V)² dt / 4.
    bus = robot.drive.bus
    slack = bus.K_rec_cond * (closed.steady.p_hold_bus / bus.V_nom) ** 2 * DT / 4 + 1e-9
    assert closed.e_total == pytest.approx(sampled.e_total, abs=slack)
    assert closed.e_c_end == pytest.approx(sampled.e_c_end, abs=1e-9)
    for key in BREAKDOWN_KEYS:
        assert closed.breakdown[key] == pytest.approx(sampled.breakdown[key], abs=slack)


@pytest.mark.parametrize("name", ROBOTS)
def test_steady_phase_after_a_motion_equals_the_wait_sampled(name):
    """The same after a sinking motion that leaves the capacitor charged. The only
    difference is d(i_t)/dt at the junction (one-sided there when the motion stands
    alone), a magnetic-energy effect far below 1e-4 of the total."""
    robot = load_robot(name)
    model = EnergyModel(robot, Payload.point(RATED_PAYLOAD[name]))
    sink = sinking_motion(name, 2.0)
    wait = min(3.0, robot.drive.t_brake)
    closed = model.evaluate(sink, t_fix=sink.duration + wait)
    n_wait = round(wait / DT)
    pad = np.tile(sink.q[-1], (n_wait, 1))
    padded = JointTrajectory(
        t=np.arange(sink.n_samples + n_wait) * DT,
        q=np.vstack([sink.q, pad]),
        qd=np.vstack([sink.qd, np.zeros_like(pad)]),
        qdd=np.vstack([sink.qdd, np.zeros_like(pad)]),
    )
    sampled = model.evaluate(padded)
    assert closed.e_total == pytest.approx(sampled.e_total, rel=1e-4)
    assert closed.e_c_end == pytest.approx(sampled.e_c_end, rel=1e-4, abs=1e-6)


def sinking_motion(robot_name: str, duration: float) -> JointTrajectory:
    lift = lift_motion(robot_name, duration)
    return JointTrajectory(
        t=lift.t, q=lift.q[::-1], qd=-lift.qd[::-1], qdd=lift.qdd[::-1], source="sink"
    )


def test_regeneration_charges_the_capacitor_then_the_chopper_burns_the_rest():
    robot = load_robot("kr210_r2700")
    model = EnergyModel(robot, Payload.point(RATED_PAYLOAD["kr210_r2700"]))
    e_max = robot.drive.bus.E_max
    fast = model.evaluate(sinking_motion("kr210_r2700", 0.9))
    assert fast.trace.e_c.max() == pytest.approx(e_max, rel=1e-12)
    assert fast.breakdown["chopper"] > 0.0
    charging = fast.trace.e_c < e_max * (1 - 1e-12)
    assert np.all(fast.trace.p_chop[charging] == 0.0)
    assert fast.trace.v_dc.max() == pytest.approx(robot.drive.bus.V_chop, rel=1e-9)


def test_energy_left_in_the_capacitor_is_credited():
    robot = load_robot("kr210_r2700")
    model = EnergyModel(robot, Payload.point(RATED_PAYLOAD["kr210_r2700"]))
    result = model.evaluate(sinking_motion("kr210_r2700", 1.5))
    assert result.e_c_end > 0.0
    assert result.breakdown["capacitor_end"] == pytest.approx(result.e_c_end)
    assert result.e_total == pytest.approx(result.e_grid - result.e_c_end)
    # A capacitor that starts charged saves the next motion what it holds plus the
    # rectifier losses of delivering that much (a lift draws more before regenerating).
    lift = lift_motion("kr210_r2700")
    cold = model.evaluate(lift)
    warm = model.evaluate(lift, e_c0=result.e_c_end)
    saved = cold.e_grid - warm.e_grid
    assert result.e_c_end < saved < 1.01 * result.e_c_end
    assert warm.e_total == pytest.approx(warm.e_grid - warm.e_c_end + result.e_c_end)


@pytest.mark.parametrize("name", ROBOTS)
def test_halving_dt_changes_energy_by_less_than_half_a_percent(name):
    robot = load_robot(name)
    model = EnergyModel(robot, Payload.point(RATED_PAYLOAD[name]))
    coarse = model.evaluate(lift_motion(name, 1.2, DT), t_fix=4.0).e_total
    fine = model.evaluate(lift_motion(name, 1.2, DT / 2), t_fix=4.0).e_total
    assert abs(fine - coarse) / fine < 0.005


@pytest.mark.parametrize("name", ROBOTS)
def test_payload_raises_the_energy_of_a_lift_by_its_work(name):
    robot = load_robot(name)
    traj = lift_motion(name)
    mass = RATED_PAYLOAD[name]
    bare = EnergyModel(robot).evaluate(traj)
    loaded = EnergyModel(robot, Payload.point(mass)).evaluate(traj)
    model = EnergyModel(robot)
    z0 = model.body.tcp_pose(traj.q[0])[2, 3]
    z1 = model.body.tcp_pose(traj.q[-1])[2, 3]
    work = mass * 9.81 * (z1 - z0)
    assert work > 0.0
    dpot = loaded.breakdown["potential"] - bare.breakdown["potential"]
    assert dpot == pytest.approx(work, rel=1e-9)
    assert loaded.e_total - bare.e_total > work  # lifting costs at least the work, plus losses

    force = np.array([0.0, 0.0, 200.0 if name == "kr210_r2700" else 20.0])
    pushed = EnergyModel(robot, wrench=Wrench(force=force)).evaluate(traj)
    wrench_work = force[2] * (z1 - z0)
    assert pushed.breakdown["wrench"] == pytest.approx(wrench_work, rel=1e-6)
    assert pushed.e_total - bare.e_total > wrench_work
    assert sum(pushed.breakdown.values()) == pytest.approx(pushed.e_grid, rel=1e-6)


def test_violations_name_axis_time_value_and_limit():
    robot = load_robot("kr210_r2700")
    model = EnergyModel(robot, Payload.point(RATED_PAYLOAD["kr210_r2700"]))
    q0 = robot.home.copy()
    q1 = q0.copy()
    q1[0] += np.radians(120.0)  # A1 120 deg in 0.5 s: far above 123 deg/s
    result = model.evaluate(rest_to_rest(q0, q1, 0.5, DT), t_fix=0.3, motion="fast")
    kinds = {(v.kind, v.axis) for v in result.violations}
    assert ("velocity_limit", "A1") in kinds
    assert ("time", "") in kinds
    assert ("motor_torque", "A1") in kinds
    vel = next(v for v in result.violations if v.kind == "velocity_limit")
    assert vel.t == pytest.approx(0.25, abs=DT)  # quintic peak speed at mid-time
    assert vel.value == pytest.approx(np.radians(120.0) * 1.875 / 0.5, rel=1e-3)
    assert vel.limit == pytest.approx(robot.v_max[0])
    assert "motion 'fast'" in vel.describe() and "A1" in vel.describe()
    assert not result.feasible

    q_out = q0.copy()
    q_out[4] = robot.q_max[4] + 0.1
    beyond = model.evaluate(rest_to_rest(q0, q_out, 3.0, DT))
    joint = [v for v in beyond.violations if v.kind == "joint_limit"]
    assert [v.axis for v in joint] == ["A5"]
    assert joint[0].value == pytest.approx(q_out[4]) and joint[0].limit == robot.q_max[4]


def test_a_slow_motion_is_feasible_and_costs_more_waiting_when_t_fix_is_long():
    robot = load_robot("kr210_r2700")
    model = EnergyModel(robot, Payload.point(150.0))
    traj = lift_motion("kr210_r2700", 2.5)
    short = model.evaluate(traj)
    longer = model.evaluate(traj, t_fix=traj.duration + 2.0)
    assert short.feasible and longer.feasible
    assert short.e_steady == 0.0
    assert longer.e_steady > 2.0 * robot.drive.P_const


def test_the_drives_give_the_same_numbers_on_axis_major_and_sample_major_arrays():
    """The energy model runs the drives on axis-major (Fortran-ordered) arrays for
    speed; the numbers are those of the row-per-sample arrays, and the current rate is
    numpy's gradient, within each of several trajectories run one after another."""
    robot = load_robot("kr210_r2700")
    axes = AxisArrays.of(robot.drive)
    assert not axes.diagonal  # the wrist coupling takes the matrix path
    traj = lift_motion("kr210_r2700")
    tau_j = EnergyModel(robot).joint_torques(traj.q, traj.qd, traj.qdd)
    rows = gears_and_friction(axes, tau_j, traj.qd, traj.qdd)
    cols = gears_and_friction(axes, *(np.asfortranarray(x) for x in (tau_j, traj.qd, traj.qdd)))
    assert cols.tau_m.flags.f_contiguous
    np.testing.assert_array_equal(rows.tau_m, cols.tau_m)
    cut, n = traj.n_samples // 3, traj.n_samples
    cuts, periods = [0, cut, cut + 2, n], [0.002, 0.001, 0.0015]
    a = motors_and_inverters(axes, rows.tau_m, rows.qd_m, periods, cuts)
    b = motors_and_inverters(axes, cols.tau_m, cols.qd_m, periods, cuts)
    np.testing.assert_array_equal(a.p_inv, b.p_inv)
    for lo, hi, h in ((0, cut, 0.002), (cut + 2, n, 0.0015)):
        i_t = rows.tau_m[lo:hi] / axes.K_t
        np.testing.assert_array_equal(a.v_L[lo:hi], axes.L * np.gradient(i_t, h, axis=0))
    assert np.all(a.v_L[cut : cut + 2] == 0.0)  # a run of two samples has no rate
    one = motors_and_inverters(axes, rows.tau_m, rows.qd_m, 0.002)
    i_t = rows.tau_m / axes.K_t
    np.testing.assert_array_equal(one.v_L, axes.L * np.gradient(i_t, 0.002, axis=0))
