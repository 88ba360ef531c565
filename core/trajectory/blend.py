"""Approximated corners: where a motion leaves its path and how the next one joins it.

Two motions A and B meet in an approximated corner. A leaves its path at `t_leave` on
its own clock, where its approximation criterion starts (`leave_progress`,
`leave_time`); B starts at that instant instead of at A's end, and while both run their
joint motions add (superposition in joint space):

    q(t) = q_A(t) + q_B(t - t_leave) - q_B(0),  t_leave <= t <= T_A

so the robot leaves A's path at t_leave, joins B's path at T_A (where A has stopped and
B has run for the overlap T_A - t_leave), and in between is driven by A braking and B
accelerating, never at rest (unless B goes straight back). Both are jerk-limited, so
is their sum: position, velocity and acceleration are continuous, the jerk at most the
sum of the two.

The controller documents where the blend starts (the criteria, and that it starts at the
earliest halfway through the motion); the contour it drives is its own. The
superposition is this emulation's choice, and so is the way limits are held: the
overlap is the largest, up to what the criterion asks for, at which every axis stays
within its velocity and acceleration limits (the larger of the two motions' allowed
values: a PTP's `vel %`/`acc %` of the axis maxima, a path motion's 100 %) and a blend
of two path motions within the larger of their programmed path velocities, checked on
the very samples the chain is made of (`fit_overlap`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.motion.approximation import Approximation
from core.robot.kinematics import tcp_pose, tcp_positions
from core.trajectory.cartesian import SIGMA_STEP
from core.trajectory.path_table import PathTable
from core.trajectory.planner import PreparedMotion
from core.trajectory.profile import TimeLaw

# Relative slack on the limits, as the energy model's violation check allows.
TOLERANCE = 1e-9
# Absolute slack on the axis velocities [rad/s] and accelerations [rad/s^2] a blend may
# add to the larger of the two motions' limits: where one motion drives an axis at its
# limit and the other moves it by a hair (a target that differs by the rounding of a
# file), or both cruise on it at the same speed, the sum exceeds the limit by 1e-10 to
# 1e-8; without the slack the blend would collapse to a few samples over nothing. The
# velocity never goes above the robot's own limit, which the energy model checks.
VEL_SLACK = 1e-6
ACC_SLACK = 1e-6
# Samples of the progress σ on which a PTP's C_DIS distance to its target is read.
DISTANCE_GRID = 33
# Samples of the time law on which the leaving instant is found.
TIME_GRID = 257
# Progress samples that lead the inverse kinematics up to a window, so that the axes
# are unwrapped continuously from the start of the motion.
LEAD_GRID = 17


@dataclass(frozen=True, eq=False)
class Leg:
    """A motion with its time law, as it enters a corner.

    Attributes:
        prepared: the motion from its start.
        law: its normalised time law.
        vel: its velocity override [%].
        acc: its acceleration override [%].
        table: a path motion's `PathTable` to sample it from, or None to sample it
            by inverse kinematics (a PTP, or a path through a wrist singularity).
    """

    prepared: PreparedMotion
    law: TimeLaw
    vel: float
    acc: float
    table: PathTable | None = None

    @property
    def duration(self) -> float:
        return self.law.duration

    @property
    def by_ik(self) -> bool:
        """True if it is sampled by inverse kinematics (a path without a table)."""
        return self.table is None and self.prepared.path is not None

    def samples(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd), each (N, n), at ascending times `tau` [s] on the motion's clock
        (clipped to [0, duration]) [rad, rad/s, rad/s²]."""
        return self.at(*self.law.sample(np.asarray(tau, dtype=float)))

    def at(
        self, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd), each (N, n), where the time law is at (s, sd, sdd), each (N,)
        (its samples at ascending times)."""
        if self.table is not None:
            return self.table.at(s, sd, sdd)
        return motion_at(self.prepared, s, sd, sdd)

    def axis_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(n,) velocity [rad/s] and acceleration [rad/s²] the motion allows its axes."""
        robot = self.prepared.robot
        if self.prepared.path is None:
            return self.vel / 100.0 * robot.v_max, self.acc / 100.0 * robot.a_max
        return np.array(robot.v_max), np.array(robot.a_max)

    def path_speed(self) -> float:
        """Programmed path velocity [m/s] of a LIN or CIRC."""
        return self.vel / 100.0 * self.prepared.robot.path.vel_cp

    def tcp_velocity(self, tau: np.ndarray) -> np.ndarray:
        """(N, 3) TCP velocity of a path motion at times `tau` [m/s]."""
        s, sd, _ = self.law.sample(tau)
        return self.tcp_at(s, sd)

    def tcp_at(self, s: np.ndarray, sd: np.ndarray) -> np.ndarray:
        """(N, 3) TCP velocity of a path motion where its time law is at (s, sd) [m/s]."""
        assert self.prepared.path is not None
        return self.prepared.path.tangents(s) * sd[:, None]


def motion_samples(
    prepared: PreparedMotion, law: TimeLaw, tau: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd), each (N, n), of a motion along `law` at ascending times `tau` [s].

    A PTP moves on its joint line; a path motion by inverse kinematics with the chain
    rule, as `core.trajectory.cartesian.cartesian_trajectory` samples it.
    """
    return motion_at(prepared, *law.sample(np.asarray(tau, dtype=float)))


def motion_at(
    prepared: PreparedMotion, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`motion_samples` where the time law is at (s, sd, sdd), each (N,)."""
    if prepared.path is None:
        assert prepared.q_target is not None
        d = prepared.q_target - prepared.q_start
        return prepared.q_start + np.outer(s, d), np.outer(sd, d), np.outer(sdd, d)
    path = prepared.path
    lead = np.linspace(0.0, float(s[0]) if s.size else 0.0, LEAD_GRID)[:-1]
    h = SIGMA_STEP
    # one inverse-kinematics call for σ - h, σ, σ + h, interleaved so that the axes
    # unwrap continuously along the path
    sigma = np.concatenate([lead, np.column_stack([s - h, s, s + h]).ravel()])
    q_all = prepared._ik_path(path.poses(sigma), prepared.q_start)[lead.size :]
    q_minus, q, q_plus = q_all[0::3], q_all[1::3], q_all[2::3]
    dq = (q_plus - q_minus) / (2.0 * h)
    ddq = (q_plus - 2.0 * q + q_minus) / (h * h)
    return q, dq * sd[:, None], ddq * (sd * sd)[:, None] + dq * sdd[:, None]


def leave_progress(prepared: PreparedMotion, approx: Approximation) -> float | None:
    """The progress σ in [0, 1] from which on the criterion holds (geometry only, the
    same at every override); None for C_VEL, which depends on the time law."""
    kind = approx.kind
    if kind == "C_VEL":
        return None
    if kind == "C_PTP":
        return 1.0 - 0.5 * approx.fraction  # 100 % is half of the motion
    if kind == "C_ORI":
        turn = prepared.path.turn if prepared.path is not None else 0.0
        return max(0.0, 1.0 - approx.angle_rad / turn) if turn > 0.0 else 0.0
    # C_DIS (and C_SPL): the TCP nearer to the target than the distance, from there on.
    sigma = np.linspace(0.0, 1.0, DISTANCE_GRID)
    if prepared.path is None:
        assert prepared.q_target is not None
        q = prepared.q_start + np.outer(sigma, prepared.q_target - prepared.q_start)
        points = tcp_positions(prepared.robot, q, prepared.tool)
        end = tcp_pose(prepared.robot, prepared.q_target, prepared.tool)[:3, 3]
    else:
        points = prepared.path.positions(sigma)
        end = prepared.path.end[:3, 3]
    far = np.linalg.norm(points - end, axis=1) - approx.distance_m
    outside = np.flatnonzero(far > 0.0)
    if outside.size == 0:
        return 0.0
    j = int(outside[-1])
    if j + 1 >= sigma.size:
        return 1.0
    # linear between the last sample outside and the first inside
    return float(sigma[j] + (sigma[j + 1] - sigma[j]) * far[j] / (far[j] - far[j + 1]))


def leave_time(law: TimeLaw, progress: float | None, approx: Approximation) -> float:
    """Time [s] on the motion's clock where it leaves its path: where the criterion
    starts, but not before half of the motion (KR C4)."""
    duration = law.duration
    if duration == 0.0:
        return 0.0
    t = np.linspace(0.5 * duration, duration, TIME_GRID)
    s, sd, _ = law.sample(t)
    if progress is None:  # C_VEL: braking below the share of the velocity reached
        v_ref = float(law.sample(np.array([0.5 * duration]))[1][0])
        values, threshold = -sd, -approx.fraction * v_ref
    else:
        values, threshold = s, progress
    k = int(np.argmax(values >= threshold)) if np.any(values >= threshold) else t.size - 1
    if k == 0:
        return float(t[0])
    x0, x1 = values[k - 1], values[k]
    f = (threshold - x0) / (x1 - x0) if x1 != x0 else 1.0
    return float(t[k - 1] + f * (t[k] - t[k - 1]))


@dataclass(frozen=True)
class Corner:
    """An approximated corner between a motion and the next.

    Attributes:
        overlap: time both motions run at once [s]; 0 for an exact stop.
        t_leave: where the first motion leaves its path, on its own clock [s].
        wanted: the overlap the criterion asks for [s].
        step: sample period of the blend [s]; the overlap is a whole number of them.
    """

    overlap: float
    t_leave: float
    wanted: float
    step: float = 0.0

    @property
    def limited(self) -> bool:
        """True if the limits made the blend shorter than the criterion asks."""
        return self.overlap + self.step < self.wanted * (1.0 - 1e-9)


Samples = tuple[np.ndarray, np.ndarray, np.ndarray]


def fit_overlap(
    a: Leg, b: Leg, t_leave: float, step: float, head_b: Samples | None = None
) -> tuple[Corner, Samples | None]:
    """The longest overlap, a whole number of `step` [s] and at most what the criterion
    asks (A from `t_leave` [s] to its end, and at most half of B), with the limits held.

    The blend samples are those of B's segment, B's clock at k x `step`, so the check
    is on the samples the chain is made of. The limits are the larger of the two
    motions' allowed values and of what they reach on their own around the corner: a
    blend never makes an axis faster or harder driven than both motions are there.

    Args:
        a: the motion that leaves its path.
        b: the motion that follows.
        t_leave: where A's criterion starts, on its clock [s].
        step: sample period of B's segment [s].
        head_b: B's segment samples (q, qd, qdd) from its start, at least as many as
            the window has; None to sample them here.

    Returns:
        The corner and A's tail (q, qd, qdd), row i at A's time T_A - i x `step`
        (None if the overlap is 0).
    """
    wanted = max(min(a.duration - t_leave, 0.5 * b.duration), 0.0)
    m_max = math.floor(wanted / step + 1e-9)
    if head_b is not None:
        m_max = min(m_max, head_b[0].shape[0] - 1)
    if m_max < 1:
        return Corner(0.0, a.duration, wanted, step), None
    j = np.arange(m_max + 1)
    law_a = a.law.sample(a.duration - step * j[::-1])  # ascending in time
    q_a, qd_a, qdd_a = (x[::-1] for x in a.at(*law_a))  # row i: A at T_A - i step
    if head_b is None:
        head_b = b.samples(step * j)
    qd_b, qdd_b = head_b[1][: m_max + 1], head_b[2][: m_max + 1]
    v_a, acc_a = a.axis_limits()
    v_b, acc_b = b.axis_limits()
    slack = 1.0 + TOLERANCE
    v_lim = np.maximum.reduce([v_a, v_b, np.abs(qd_a).max(0), np.abs(qd_b).max(0)]) * slack
    v_lim = np.minimum(v_lim + VEL_SLACK, np.maximum(v_lim, a.prepared.robot.v_max * slack))
    a_lim = np.maximum.reduce([acc_a, acc_b, np.abs(qdd_a).max(0), np.abs(qdd_b).max(0)])
    a_lim = a_lim * slack + ACC_SLACK
    both_paths = a.prepared.path is not None and b.prepared.path is not None
    if both_paths:
        tcp_a = a.tcp_at(law_a[0][::-1], law_a[1][::-1])
        tcp_b = b.tcp_velocity(step * j)
        v_path = max(a.path_speed(), b.path_speed()) * slack

    def holds(m: int) -> bool:
        # B's sample k meets A's sample m - k: A's rows m down to 0 (a reversed view)
        if np.any(np.abs(qd_a[m::-1] + qd_b[: m + 1]) > v_lim):
            return False
        if np.any(np.abs(qdd_a[m::-1] + qdd_b[: m + 1]) > a_lim):
            return False
        if both_paths:
            speed = np.linalg.norm(tcp_a[m::-1] + tcp_b[: m + 1], axis=1)
            return bool(np.all(speed <= v_path))
        return True

    if holds(m_max):
        m = m_max
    else:  # a blend of a few samples holds: both motions are slow there
        lo, hi = 0, m_max
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if holds(mid) else (lo, mid)
        m = lo
    overlap = m * step
    corner = Corner(overlap, a.duration - overlap, wanted, step)
    return corner, ((q_a[: m + 1], qd_a[: m + 1], qdd_a[: m + 1]) if m > 0 else None)


__all__ = [
    "Corner",
    "Leg",
    "Samples",
    "fit_overlap",
    "leave_progress",
    "leave_time",
    "motion_at",
    "motion_samples",
]
