"""Rigid-body dynamics of the arm with its payload, balancer and tool wrench (MODEL.md §1).

One `RigidBody` is built per robot, payload and tool and then evaluated on whole
batches of samples: pinocchio's RNEA runs over all samples in one call.
"""

from __future__ import annotations

import functools
import os

import numpy as np
import pinocchio as pin

from core.robot.payload import Payload, Tool, Wrench
from core.robot.robot import Robot

GRAVITY = np.array([0.0, 0.0, -9.81])  # [m/s²], -z of the robot base frame (MODEL.md §1)
TCP_FRAME = "ecotune_tcp"
# Batches of at least this many samples (a chain of motions, a long recording) run the
# RNEA on two threads where the machine has two cores: the same numbers, about a third
# less wall time (4000 samples: 5.5 against 8.5 ms here); below it one thread is as fast.
PARALLEL_SAMPLES = 2000
THREADS = min(2, os.cpu_count() or 1)


class RigidBody:
    """The arm as pinocchio sees it, with the payload on its last link.

    Args:
        robot: the robot.
        payload: the payload on the flange, or None.
        tool: the TCP frame on the flange, or None for the flange itself.
    """

    def __init__(self, robot: Robot, payload: Payload | None = None, tool: Tool | None = None):
        self.robot = robot
        self.payload = payload or Payload()
        self.tool = tool or Tool()
        model = robot.model.copy()
        model.gravity = pin.Motion(GRAVITY, np.zeros(3))
        flange = model.frames[robot.flange_frame_id]
        if self.payload.mass > 0.0:
            body = pin.Inertia(self.payload.mass, self.payload.com, self.payload.inertia)
            model.inertias[flange.parentJoint] += flange.placement.act(body)
        tcp_placement = flange.placement * pin.SE3(self.tool.frame)
        self.tcp_id = model.addFrame(
            pin.Frame(TCP_FRAME, flange.parentJoint, tcp_placement, pin.FrameType.OP_FRAME)
        )
        self.model = model
        self.data = model.createData()
        self._pool = pin.ModelPool(model, THREADS)

    @property
    def n(self) -> int:
        return int(self.model.nv)

    def rnea(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """(N, n) inverse-dynamics torques [N·m] for (N, n) q, qd, qdd, gravity included."""
        # (N, n) C-ordered arrays transposed are the (n, N) Fortran arrays pinocchio wants.
        q_f = np.asarray(q, dtype=float, order="C").T
        qd_f = np.asarray(qd, dtype=float, order="C").T
        qdd_f = np.asarray(qdd, dtype=float, order="C").T
        tau = np.empty((q_f.shape[1], self.n), order="C")
        threads = THREADS if q_f.shape[1] >= PARALLEL_SAMPLES else 1
        pin.rneaInParallel(threads, self._pool, q_f, qd_f, qdd_f, tau.T)
        return tau

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """(n,) static joint torque [N·m] that holds the arm at `q`."""
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))

    def kinetic_energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Kinetic energy of links and payload [J]."""
        return float(pin.computeKineticEnergy(self.model, self.data, q, qd))

    def potential_energy(self, q: np.ndarray) -> float:
        """Gravitational potential energy of links and payload [J], base height zero."""
        return float(pin.computePotentialEnergy(self.model, self.data, q))

    def tcp_pose(self, q: np.ndarray) -> np.ndarray:
        """(4, 4) TCP pose in the base frame [m]."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array(self.data.oMf[self.tcp_id].homogeneous)

    def wrench_torques(self, q: np.ndarray, wrench: Wrench) -> np.ndarray:
        """(N, n) joint torques J(q)^T f [N·m] that push the tool's wrench (MODEL.md §1)."""
        out = np.zeros_like(q, dtype=float)
        if wrench.is_zero:
            return out
        f = wrench.vector
        for k, qk in enumerate(q):
            J = pin.computeFrameJacobian(
                self.model, self.data, qk, self.tcp_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            )
            out[k] = J.T @ f
        return out


@functools.lru_cache(maxsize=64)
def _cached(robot: Robot, payload_key: tuple[float, ...], tool_key: tuple[float, ...]) -> RigidBody:
    payload = Payload(
        mass=payload_key[0],
        com=np.array(payload_key[1:4]),
        inertia=np.array(payload_key[4:13]).reshape(3, 3),
    )
    tool = Tool(frame=np.array(tool_key).reshape(4, 4))
    return RigidBody(robot, payload, tool)


def rigid_body(robot: Robot, payload: Payload | None = None, tool: Tool | None = None) -> RigidBody:
    """A cached `RigidBody` for this robot, payload and tool."""
    payload = payload or Payload()
    tool = tool or Tool()
    return _cached(robot, payload.key(), tuple(tool.frame.ravel().tolist()))
