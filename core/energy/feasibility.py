"""Limits a trajectory may not exceed: joint range and speed, motor torque and current."""

from __future__ import annotations

import functools

import numpy as np

from core.energy.results import Violation
from core.robot.robot import Robot

# Relative slack that absorbs rounding on trajectories planned exactly at a limit.
TOLERANCE = 1e-9


def _worst(
    kind: str,
    robot: Robot,
    t: np.ndarray,
    excess: np.ndarray,
    value: np.ndarray,
    limit: np.ndarray,
    unit: str,
    motion: str,
) -> list[Violation]:
    """One violation per axis at the sample where `excess` (N, n) is largest and > 0."""
    out = []
    for axis in np.flatnonzero(np.any(excess > 0.0, axis=0)):
        k = int(np.argmax(excess[:, axis]))
        out.append(
            Violation(
                kind=kind,
                axis=robot.axis_names[axis],
                t=float(t[k]),
                value=float(value[k, axis]),
                limit=float(limit[k, axis] if limit.ndim == 2 else limit[axis]),
                unit=unit,
                motion=motion,
            )
        )
    return out


@functools.lru_cache(maxsize=16)
def _limits(robot: Robot) -> tuple[np.ndarray, ...]:
    """The robot's limits with the slack (computed once per robot): joint range low and
    high, speed limit, peak torque and its limit, peak current and its limit."""
    span = np.maximum(robot.q_max - robot.q_min, 1.0)
    low, high = robot.q_min - TOLERANCE * span, robot.q_max + TOLERANCE * span
    tau_peak = robot.drive.axis_array("tau_m_peak")
    i_peak = robot.drive.axis_array("i_peak")
    return (
        low, high, robot.v_max * (1.0 + TOLERANCE), tau_peak, tau_peak * (1 + TOLERANCE),
        i_peak, i_peak * (1 + TOLERANCE),
    )  # fmt: skip


def _beyond(
    robot: Robot, q: np.ndarray, qd: np.ndarray, tau_m: np.ndarray, i_m: np.ndarray
) -> tuple[bool, bool, bool, bool]:
    """Whether some sample is beyond the joint range, the speed, the motor torque and
    the motor current limit: a look at each axis's extremes."""
    low, high, v_lim, _, tau_lim, _, i_lim = _limits(robot)
    return (
        bool(np.any(q.min(axis=0) < low) or np.any(q.max(axis=0) > high)),
        bool(np.any(np.abs(qd).max(axis=0) > v_lim)),
        bool(np.any(np.abs(tau_m).max(axis=0) > tau_lim)),
        bool(np.any(np.abs(i_m).max(axis=0) > i_lim)),
    )


def exceeds_limits(
    robot: Robot, q: np.ndarray, qd: np.ndarray, tau_m: np.ndarray, i_m: np.ndarray
) -> bool:
    """True if some sample is beyond a joint, speed, torque or current limit (only then
    need `find_violations` look sample by sample)."""
    return any(_beyond(robot, q, qd, tau_m, i_m))


def holding_exceeds(robot: Robot, i_hold: np.ndarray) -> bool:
    """True if a holding current (n,) [A] is beyond the axis's peak current."""
    return bool(np.any(np.abs(i_hold) > _limits(robot)[6]))


def find_violations(
    robot: Robot,
    t: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    tau_m: np.ndarray,
    i_m: np.ndarray,
    i_hold: np.ndarray,
    motion: str = "",
) -> list[Violation]:
    """Every limit the motion exceeds, each at its worst sample.

    Args:
        robot: limits come from its URDF and drive file.
        t: (N,) time [s].
        q: (N, n) joint angles [rad].
        qd: (N, n) joint velocities [rad/s].
        tau_m: (N, n) motor torques [N·m].
        i_m: (N, n) motor currents [A].
        i_hold: (n,) holding currents of the steady phase [A].
        motion: name for the messages.
    """
    # Most motions exceed nothing: a look at each axis's extremes first, the
    # sample-by-sample excess only where one is beyond its limit.
    low, high, v_lim, tau_peak, tau_lim, i_peak, i_lim = _limits(robot)
    joint, speed, torque, current = _beyond(robot, q, qd, tau_m, i_m)
    out: list[Violation] = []
    if joint:
        below, above = low - q, q - high
        bound = np.where(below > above, robot.q_min, robot.q_max)
        out += _worst("joint_limit", robot, t, np.maximum(below, above), q, bound, "rad", motion)
    if speed:
        excess = np.abs(qd) - v_lim
        out += _worst("velocity_limit", robot, t, excess, qd, robot.v_max, "rad/s", motion)
    if torque:
        excess = np.abs(tau_m) - tau_lim
        out += _worst("motor_torque", robot, t, excess, tau_m, tau_peak, "N*m", motion)
    if current or holding_exceeds(robot, i_hold):
        i_all = np.vstack([i_m, i_hold[None, :]])
        t_all = np.append(t, t[-1])
        out += _worst(
            "motor_current", robot, t_all, np.abs(i_all) - i_lim, i_all, i_peak, "A", motion
        )
    return out
