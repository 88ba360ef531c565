"""A path motion's joints tabulated once in σ (core/trajectory/path_table.py)."""

from dataclasses import replace

import numpy as np
import pytest

from core.motion import CIRC, LIN, PTP, Approximation, CartesianTarget, SplineBlock
from core.robot.kinematics import tcp_pose
from core.robot.payload import Tool
from core.robot.robot import load_robot
from core.trajectory.blend import motion_samples
from core.trajectory.chain import prepare_chain
from core.trajectory.path_table import PathTable
from core.trajectory.planner import prepare_motion

ROBOT = load_robot("kr210_r2700")
TOOL = Tool("gripper", np.array([[1, 0, 0, 0.3], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
START = np.radians([-20.0, -60.0, 100.0, 0.0, 50.0, -20.0])


def pose(x, y, z, a=0.0, b=90.0, c=0.0):
    return CartesianTarget(xyz_mm=np.array([x, y, z]), abc_deg=np.array([a, b, c]))


PATHS = {
    "LIN": LIN(name="lin", target=pose(1700, -300, 900, 40.0, 70.0, 10.0)),
    "CIRC": CIRC(name="arc", aux=pose(1900, 0, 1100), target=pose(1600, 400, 1200)),
    "SPLINE": SplineBlock(
        name="spl",
        points=(pose(1700, -500, 1000), pose(1800, 0, 900, 20.0), pose(1500, 300, 1100)),
    ),
}


@pytest.mark.parametrize("kind", list(PATHS))
def test_the_table_gives_the_inverse_kinematics_along_the_path(kind):
    """Interpolated joints within 1e-9 rad of the inverse kinematics, velocities and
    accelerations within the rounding of the central differences the direct sampling
    takes (its d²q/dσ² carries about 1e-5 rad of rounding)."""
    prepared = prepare_motion(ROBOT, TOOL, PATHS[kind], START)
    law = prepared.profile(70.0, 60.0)
    table = PathTable.of(prepared)
    assert table is not None
    tau = np.linspace(0.0, law.duration, 901)
    q, qd, qdd = table.samples(law, tau)
    q_ik, qd_ik, qdd_ik = motion_samples(prepared, law, tau)
    assert np.abs(q - q_ik).max() < 1e-9
    assert np.abs(qd - qd_ik).max() < 1e-6
    assert np.abs(qdd - qdd_ik).max() < 1e-3 * max(1.0, np.abs(qdd_ik).max())
    # and at the ends exactly where the path starts and ends
    np.testing.assert_allclose(q[0], START, atol=1e-9)
    np.testing.assert_allclose(q[-1], prepared.q_end, atol=1e-9)


def test_a_path_through_a_wrist_singularity_has_no_table():
    """An axis that jumps between two nodes is nothing to interpolate: such a path is
    sampled by inverse kinematics instead."""
    q0 = np.radians([0.0, -80.0, 100.0, 0.0, 4.0, 0.0])
    q1 = np.radians([0.0, -80.0, 100.0, 0.0, -4.0, 0.0])
    end = CartesianTarget.from_pose(tcp_pose(ROBOT, q1, TOOL))
    prepared = prepare_motion(ROBOT, TOOL, LIN(name="flip", target=end), q0)
    assert PathTable.of(prepared) is None


def test_a_chain_through_a_wrist_singularity_still_shows_the_flip():
    """Without a table the path is sampled by inverse kinematics, and its segment of a
    chain is checked for axes that jump, as a motion on its own is (segments sampled
    from polynomials alone skip the check: they cannot jump)."""
    q0 = np.radians([0.0, -80.0, 100.0, 0.0, 4.0, 0.0])
    q1 = np.radians([0.0, -80.0, 100.0, 0.0, -4.0, 0.0])
    end = CartesianTarget.from_pose(tcp_pose(ROBOT, q1, TOOL))
    back = CartesianTarget.from_pose(tcp_pose(ROBOT, q0, TOOL))
    flip = LIN(name="flip", target=end, approx=Approximation("C_DIS", 20.0))
    chain = prepare_chain(ROBOT, TOOL, [flip, PTP(name="back", target=back)], q0).plan()
    alone = prepare_motion(ROBOT, TOOL, replace(flip, approx=None), q0).plan(100.0, 100.0)
    assert alone.trajectory.notes and "singularity" in alone.trajectory.notes[0]
    assert chain.segments[0].notes and "singularity" in chain.segments[0].notes[0]
