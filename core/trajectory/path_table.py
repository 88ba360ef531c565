"""A path motion's joints as a function of its progress σ, tabulated once per path.

A chain plans its path motions again at every setting of the overrides (and a blend
samples the motion before it a second time, on the next motion's grid); the inverse
kinematics of every sample, three times for the central differences, was most of that
time. The joints along a path do not depend on the overrides, only σ(t) does. So the
table solves the inverse kinematics once, at nodes of σ, with the same central
differences as `core.trajectory.cartesian` (q, dq/dσ and d²q/dσ² at each node), and
in between interpolates by the quintic Hermite polynomial through those three values at
both ends of the interval. On the shipped paths the interpolated joints are within
1e-10 rad of the inverse kinematics and the accelerations within the rounding of the
central differences themselves (about 1e-4 rad/s², tests/core/test_path_table.py).

Where the path turns an axis through a wrist singularity (an axis jumps between two
nodes) there is nothing smooth to interpolate: no table is made, and the motion is
sampled by inverse kinematics as before.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from core.trajectory.cartesian import SIGMA_STEP
from core.trajectory.planner import PreparedMotion
from core.trajectory.profile import TimeLaw

# Nodes of σ of a LIN or CIRC table (128 intervals).
TABLE_NODES = 129
# Intervals between two points of a SPLINE block's path (nodes on its knots, where
# the third derivative of the cubic spline jumps).
SPLINE_INTERVALS = 64


def table_nodes(prepared: PreparedMotion) -> np.ndarray:
    """(M,) ascending σ of the nodes of a path motion's table."""
    path = prepared.path
    assert path is not None
    if path.curves is None:
        return np.linspace(0.0, 1.0, TABLE_NODES)
    knots = np.asarray(path.curves[0].x, dtype=float)
    parts = [np.linspace(a, b, SPLINE_INTERVALS + 1)[:-1] for a, b in itertools.pairwise(knots)]
    return np.concatenate([*parts, [1.0]])


@dataclass(frozen=True, eq=False)
class PathTable:
    """The joints of a path motion as quintic polynomials of σ between nodes.

    Attributes:
        sigma: (M,) nodes of σ, ascending from 0 to 1 [-].
        width: (M - 1,) length in σ of each interval [-].
        coef: (6 n, M - 1) polynomial coefficients of each interval (a column) in its
            local variable x = (σ - σ_i) / width_i, lowest power first, n axes each
            [rad]; axis-major, so that the polynomials run over all samples at once.
    """

    sigma: np.ndarray
    width: np.ndarray
    coef: np.ndarray

    @classmethod
    def of(cls, prepared: PreparedMotion) -> PathTable | None:
        """The table of a path motion, or None where an axis jumps between two nodes
        (a wrist singularity on the path: module docstring)."""
        sigma = table_nodes(prepared)
        h = SIGMA_STEP
        assert prepared.path is not None
        # one inverse-kinematics call for σ - h, σ, σ + h, interleaved so that the axes
        # unwrap continuously along the path, as `core.trajectory.blend` samples it
        points = np.column_stack([sigma - h, sigma, sigma + h]).ravel()
        q_all = prepared._ik_path(prepared.path.poses(points), prepared.q_start)
        q_minus, q, q_plus = q_all[0::3], q_all[1::3], q_all[2::3]
        dq = (q_plus - q_minus) / (2.0 * h)
        ddq = (q_plus - 2.0 * q + q_minus) / (h * h)
        width = np.diff(sigma)
        w = width[:, None]
        step = np.abs(np.diff(q, axis=0))
        # as `through_singularities` tests the samples, with room for the curvature
        rate = np.maximum(np.abs(dq[:-1]), np.abs(dq[1:]))
        bend = np.maximum(np.abs(ddq[:-1]), np.abs(ddq[1:]))
        if np.any(step > 1.5 * rate * w + bend * w * w + 1e-6):
            return None
        p0, p1 = q[:-1], q[1:]
        m0, m1 = dq[:-1] * w, dq[1:] * w
        c0, c1 = ddq[:-1] * w * w, ddq[1:] * w * w
        rise = p1 - p0
        coef = np.stack(
            [
                p0,
                m0,
                0.5 * c0,
                10.0 * rise - 6.0 * m0 - 4.0 * m1 - 1.5 * c0 + 0.5 * c1,
                -15.0 * rise + 8.0 * m0 + 7.0 * m1 + 1.5 * c0 - c1,
                6.0 * rise - 3.0 * m0 - 3.0 * m1 - 0.5 * c0 + 0.5 * c1,
            ],
            axis=1,
        )
        return cls(sigma, width, np.ascontiguousarray(coef.reshape(width.size, -1).T))

    def joints(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, dq/dσ, d²q/dσ²), each (N, n), at path parameters `s` (N,) in [0, 1]."""
        s = np.asarray(s, dtype=float)
        # the interval of each sample: the interior nodes at or below it
        i = np.searchsorted(self.sigma[1:-1], s, side="right")
        w = self.width[i]
        x = (s - self.sigma[i]) / w
        # each coefficient (n, N) for all samples at once, the samples contiguous
        c0, c1, c2, c3, c4, c5 = np.take(self.coef, i, axis=1).reshape(6, -1, s.size)
        q = c0 + x * (c1 + x * (c2 + x * (c3 + x * (c4 + x * c5))))
        dq = (c1 + x * (2.0 * c2 + x * (3.0 * c3 + x * (4.0 * c4 + x * 5.0 * c5)))) / w
        ddq = (2.0 * c2 + x * (6.0 * c3 + x * (12.0 * c4 + x * 20.0 * c5))) / (w * w)
        return q.T, dq.T, ddq.T

    def samples(self, law: TimeLaw, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd), each (N, n), along `law` at times `tau` [s] (clipped to the
        motion) [rad, rad/s, rad/s²]."""
        return self.at(*law.sample(np.asarray(tau, dtype=float)))

    def at(
        self, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd), each (N, n), where the time law is at (s, sd, sdd), each (N,)."""
        q, dq, ddq = self.joints(s)
        return q, dq * sd[:, None], ddq * (sd * sd)[:, None] + dq * sdd[:, None]


__all__ = ["PathTable", "table_nodes"]
