"""The energy model: from a joint trajectory to the grid energy of a generalized motion.

Build an `EnergyModel` once per robot, payload, tool and wrench, then call `evaluate`
on as many trajectories as needed. Each step cites MODEL.md.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from core.energy.dc_bus import BusTrace, bus_voltage, rectifier_input, run_bus
from core.energy.drivetrain import (
    AxisArrays,
    Electrical,
    MotorSide,
    gears_and_friction,
    holding_currents,
    motors_and_inverters,
)
from core.energy.dynamics import rigid_body
from core.energy.feasibility import find_violations
from core.energy.results import BREAKDOWN_KEYS, EnergyResult, PowerTrace, Violation
from core.energy.steady import WaitModes, steady_grid_energy, steady_phase
from core.robot.payload import Payload, Tool, Wrench
from core.robot.robot import Robot
from core.trajectory.trajectory import JointTrajectory


@dataclass(frozen=True)
class DriveSamples:
    """Per-sample quantities of the arm and its drives, on trajectories one after
    another: joints (N, n) [rad] and their velocities [rad/s], joint torques [N·m],
    motor side, electrical side, and the net power the inverters take from the bus
    (N,) [W]."""

    q: np.ndarray
    qd: np.ndarray
    tau_j: np.ndarray
    motor: MotorSide
    elec: Electrical
    p_bus: np.ndarray

    def part(self, a: int, b: int) -> DriveSamples:
        """Samples a to b (views)."""
        if a == 0 and b == self.p_bus.shape[0]:
            return self
        cut = slice(a, b)
        motor = MotorSide(*(getattr(self.motor, f)[cut] for f in MOTOR_FIELDS))
        elec = Electrical(*(getattr(self.elec, f)[cut] for f in ELECTRICAL_FIELDS))
        return DriveSamples(
            self.q[cut], self.qd[cut], self.tau_j[cut], motor, elec, self.p_bus[cut]
        )


MOTOR_FIELDS = tuple(f.name for f in dataclasses.fields(MotorSide))
ELECTRICAL_FIELDS = tuple(f.name for f in dataclasses.fields(Electrical))


class EnergyModel:
    """The whole chain from joint motion to the mains, for one robot set-up.

    Args:
        robot: the robot.
        payload: what the flange carries, or None.
        tool: the TCP frame, or None for the flange.
        wrench: what the tool pushes against at the TCP, or None.
        modes: when a waiting robot closes its brakes and switches the bus off; default:
            the drive's brake delay, no bus off (MODEL.md §7).
    """

    def __init__(
        self,
        robot: Robot,
        payload: Payload | None = None,
        tool: Tool | None = None,
        wrench: Wrench | None = None,
        modes: WaitModes | None = None,
    ):
        self.robot = robot
        self.drive = robot.drive
        self.modes = modes or WaitModes.of(robot.drive)
        self.body = rigid_body(robot, payload, tool)
        self.axes = AxisArrays.of(robot.drive)
        self.wrench = wrench or Wrench()

    def joint_torques(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """(N, n) joint torques [N·m]: RNEA + balancer + J^T f (MODEL.md §1)."""
        tau = self.body.rnea(q, qd, qdd)
        tau += self.balancer_torques(q)
        if not self.wrench.is_zero:
            tau += self.body.wrench_torques(q, self.wrench)
        return tau

    def balancer_torques(self, q: np.ndarray) -> np.ndarray:
        """(N, n) balancer share of the joint torques [N·m], zero off its axis."""
        out = np.zeros_like(q, dtype=float)
        bal = self.drive.balancer
        if bal is not None:
            out[:, bal.axis] = bal.torque(q[:, bal.axis])
        return out

    def static_torque(self, q: np.ndarray) -> np.ndarray:
        """(n,) joint torque [N·m] that holds the arm at rest at `q` (MODEL.md §7)."""
        q2 = q[None, :]
        tau = self.body.gravity(q) + self.balancer_torques(q2)[0]
        if not self.wrench.is_zero:
            tau += self.body.wrench_torques(q2, self.wrench)[0]
        return tau

    def mechanical_energy(self, q: np.ndarray, qd: np.ndarray) -> tuple[float, float, float]:
        """(kinetic incl. rotors, potential, balancer) energy [J] of one state."""
        qd_m = self.axes.to_motor(qd[None, :])[0]
        kinetic = self.body.kinetic_energy(q, qd) + 0.5 * float(np.sum(self.axes.J * qd_m**2))
        bal = self.drive.balancer
        balancer = float(bal.energy(q[bal.axis])) if bal is not None else 0.0
        return kinetic, self.body.potential_energy(q), balancer

    def evaluate(
        self,
        traj: JointTrajectory,
        t_fix: float | None = None,
        e_c0: float = 0.0,
        motion: str = "",
    ) -> EnergyResult:
        """Energy of the generalized motion `traj` followed by waiting until `t_fix`.

        Args:
            traj: the moving phase; its last sample is the first instant at rest.
            t_fix: time the process allows [s]; None = the motion's own duration. A value
                below the motion's duration is reported as a "time" violation.
            e_c0: usable energy in the bus capacitor at the start [J] (0 for a single
                motion; the previous motion's end state in a cycle).
            motion: name used in violations.
        """
        return self.evaluate_chain((traj,), t_fix, e_c0, (motion,))[0]

    def evaluate_chain(
        self,
        segments: Sequence[JointTrajectory],
        t_fix: float | None = None,
        e_c0: float = 0.0,
        motions: Sequence[str] | None = None,
    ) -> tuple[EnergyResult, ...]:
        """Energy of a chain's segments, one result each, as if each were evaluated on
        its own with the capacitor carried from one to the next: the same numbers, but
        the dynamics, drives and bus run once over all samples.

        Args:
            segments: trajectories one after another, the last sample of each the first
                of the next; only the last one ends at rest.
            t_fix: time the process allows the last segment, on its own clock [s]; None
                = its own duration. The others do not wait.
            e_c0: usable energy in the bus capacitor at the start of the first [J].
            motions: names used in violations, one per segment.
        """
        names = list(motions) if motions is not None else [""] * len(segments)
        for traj in segments:
            if traj.n_axes != self.robot.n_axes:
                raise ValueError(
                    f"{traj.where}: {traj.n_axes} axes, robot '{self.robot.name}' has "
                    f"{self.robot.n_axes}"
                )
        axes, bus = self.axes, self.drive.bus
        dts = [traj.dt for traj in segments]
        sizes = [traj.n_samples for traj in segments]
        cuts = np.concatenate([[0], np.cumsum(sizes)]).tolist()
        if len(segments) == 1:
            q, qd, qdd = segments[0].q, segments[0].qd, segments[0].qdd
        else:
            q, qd, qdd = (
                np.concatenate([getattr(traj, key) for traj in segments])
                for key in ("q", "qd", "qdd")
            )
        # the drives run axis-major (Fortran order): `core.energy.drivetrain`
        tau_j = np.asfortranarray(self.joint_torques(q, qd, qdd))  # §1
        q, qd, qdd = (np.asfortranarray(x) for x in (q, qd, qdd))
        motor = gears_and_friction(axes, tau_j, qd, qdd)  # §2
        elec = motors_and_inverters(axes, motor.tau_m, motor.qd_m, dts, cuts)  # §3-4
        p_bus = elec.p_inv.sum(axis=1)  # §5
        # Sample k stands for [t_k, t_k + dt); the last one of a segment belongs to the
        # next (or to the steady phase): the bus runs over the others of all segments.
        moving = np.ones(cuts[-1], dtype=bool)
        moving[np.asarray(cuts[1:]) - 1] = False
        periods = np.repeat(dts, np.asarray(sizes) - 1)
        run = run_bus(p_bus[moving], periods, bus, e_c0)
        drive = DriveSamples(q, qd, tau_j, motor, elec, p_bus)

        results, e_c = [], e_c0
        for k, traj in enumerate(segments):
            a, b = cuts[k], cuts[k + 1]
            last = k == len(segments) - 1
            result = self._segment(
                traj, drive.part(a, b), run, (a - k, b - k - 1), t_fix if last else None,
                e_c, names[k],
            )  # fmt: skip
            results.append(result)
            e_c = result.e_c_end
        return tuple(results)

    def _segment(
        self,
        traj: JointTrajectory,
        drive: DriveSamples,
        run: BusTrace,
        span: tuple[int, int],
        t_fix: float | None,
        e_c0: float,
        motion: str,
    ) -> EnergyResult:
        """One segment's result from its share of the samples and of the bus run
        (`span`: its moving samples in `run`)."""
        drive_params, axes, bus = self.drive, self.axes, self.drive.bus
        dt, t_mov = traj.dt, traj.duration
        t_fix = t_mov if t_fix is None else float(t_fix)
        q, qd, qdd = traj.q, traj.qd, traj.qdd
        tau_j, motor, elec, p_bus = drive.tau_j, drive.motor, drive.elec, drive.p_bus
        lo, hi = span
        e_c_mov = float(run.e_c[hi - 1])
        last_rect = 0.0 if e_c_mov > 0.0 else max(float(p_bus[-1]), 0.0)
        e_c = np.append(run.e_c[lo:hi], e_c_mov)
        p_rect = np.append(run.p_rect[lo:hi], last_rect)
        p_chop = np.append(run.p_chop[lo:hi], 0.0)
        p_rec = rectifier_input(p_rect, bus)  # §6
        n_samples = traj.n_samples
        p_br = np.full(n_samples, drive_params.P_br)
        p_const = np.full(n_samples, drive_params.P_const)
        p_ir = p_rec + p_const + p_br

        def integral(power: np.ndarray) -> float:
            return float(power[:-1].sum() * dt)

        e_mov = integral(p_ir)
        kin0, pot0, bal0 = self.mechanical_energy(q[0], qd[0])
        kin1, pot1, bal1 = self.mechanical_energy(q[-1], qd[-1])
        terms = {
            "rectifier_loss": integral(p_rec - p_rect),
            "inverter_loss": integral((elec.p_inv - elec.p_m).sum(axis=1)),
            "copper": integral((axes.R * elec.i_m**2).sum(axis=1)),
            "core": integral((axes.R_c * elec.i_c**2).sum(axis=1)),
            "magnetic": integral((elec.v_L * elec.i_t).sum(axis=1)),
            "friction": integral((motor.tau_fric * motor.qd_m).sum(axis=1)),
            "kinetic": kin1 - kin0,
            "potential": pot1 - pot0,
            "balancer": bal1 - bal0,
            "wrench": 0.0,
            "chopper": integral(p_chop),
            "capacitor_end": 0.0,
            "constant": drive_params.P_const * t_mov,
            "brake": drive_params.P_br * t_mov,
            "bus_off": 0.0,
            "recharge": 0.0,
        }
        if not self.wrench.is_zero:
            tau_w = self.body.wrench_torques(q[:-1], self.wrench)
            terms["wrench"] = float(np.sum(tau_w * qd[:-1]) * dt)

        # §7: wait at the end pose until T_fix.
        i_hold = holding_currents(axes, self.static_torque(q[-1]))
        wait = max(t_fix - t_mov, 0.0)
        phase, steady_terms = steady_phase(drive_params, axes, i_hold, wait, e_c_mov, self.modes)
        for key, value in steady_terms.items():
            terms[key] += value
        terms["capacitor_end"] = phase.e_c_end - e_c0
        e_steady = steady_grid_energy(phase, drive_params)
        e_grid = e_mov + e_steady

        violations = find_violations(
            self.robot, traj.t, drive.q, drive.qd, motor.tau_m, elec.i_m, i_hold, motion
        )
        if t_fix < t_mov:
            violations.append(Violation("time", "", t_fix, t_mov, t_fix, "s", motion=motion))

        trace = PowerTrace(
            t=traj.t,
            q=q,
            qd=qd,
            qdd=qdd,
            tau_j=tau_j,
            qd_m=motor.qd_m,
            tau_m=motor.tau_m,
            i_t=elec.i_t,
            i_c=elec.i_c,
            i_m=elec.i_m,
            v_m=elec.v_m,
            p_m=elec.p_m,
            p_inv=elec.p_inv,
            p_bus=p_bus,
            e_c=e_c,
            v_dc=bus_voltage(e_c, bus),
            p_chop=p_chop,
            p_rect=p_rect,
            p_rec=p_rec,
            p_br=p_br,
            p_const=p_const,
            p_ir=p_ir,
        )
        return EnergyResult(
            t_mov=t_mov,
            t_fix=t_fix,
            e_mov=e_mov,
            e_steady=e_steady,
            e_grid=e_grid,
            e_total=e_grid - terms["capacitor_end"],
            e_c_start=e_c0,
            breakdown={key: terms[key] for key in BREAKDOWN_KEYS},
            violations=tuple(violations),
            trace=trace,
            steady=phase,
            notes=traj.notes,
        )
