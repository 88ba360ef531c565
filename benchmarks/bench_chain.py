"""Time chains of approximated motions: planning and evaluating, optimising, a cycle.

Prints JSON: the median wall and CPU time to plan and evaluate an 8-motion chain (the
motions of sessions/palletizing.toml, every corner approximated with C_DIS 100 mm, one
budget) as a program is evaluated again after an edit of its overrides (the chain's
inverse kinematics kept), and the first evaluation of it (nothing kept), also split
into planning alone and the energy model (the chain's segments at once), with the load
average and the machine's speed (pinocchio's RNEA per sample on one thread); the wall
time and evaluations of optimising that chain; the wall time of the whole-cycle
optimisation of sessions/palletizing_blended.toml. Targets (issue 13): 30 ms, 3 s and 10 s.
"""

from __future__ import annotations

import json
import os
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from core.evaluation import energy_model, evaluate
from core.motion import Approximation
from core.optimize.chain import ChainObjective, optimize_chain
from core.optimize.chain_cycle import optimize_chain_cycle
from core.robot import load_robot
from core.session import load
from core.trajectory.chain import clear_chain_cache, prepare_chain

SESSIONS = Path(__file__).resolve().parents[1] / "sessions"
TARGETS = {"plan_and_evaluate_ms": 30.0, "optimize_s": 3.0, "cycle_s": 10.0}


def chain_program():
    """The palletizing motions as one chain of 8: every corner approximated."""
    base = load(SESSIONS / "palletizing.toml")
    approx = Approximation("C_DIS", 100.0)
    motions = tuple(
        replace(m, approx=None if k == len(base.motions) - 1 else approx, fixed=False)
        for k, m in enumerate(base.motions)
    )
    return replace(base, motions=motions)


def median_ms(run, repeat: int, cpu: bool = False) -> float:
    """Median wall (or CPU) time of `run` [ms], after three runs to warm up."""
    clock = time.process_time if cpu else time.perf_counter
    for _ in range(3):
        run()
    times = []
    for _ in range(repeat):
        start = clock()
        run()
        times.append(clock() - start)
    return round(1e3 * statistics.median(times), 2)


def first_evaluation(program) -> None:
    clear_chain_cache()
    evaluate(program)


def main(repeat: int = 20) -> None:
    program = chain_program()
    robot = load_robot(program.robot)
    model = energy_model(program, robot)
    result = evaluate(program)
    (chain,) = result.chains
    prepared = prepare_chain(robot, program.tool, program.motions, program.start_q)
    planned = prepared.plan()

    def energy() -> None:
        model.evaluate_chain(planned.segments)

    n = planned.segments[0].n_samples
    q, qd, qdd = (getattr(planned.segments[0], k) for k in ("q", "qd", "qdd"))
    tau = np.empty((n, robot.n_axes))
    pool = pin.ModelPool(model.body.model, 1)
    rnea_ms = median_ms(lambda: pin.rneaInParallel(1, pool, q.T, qd.T, qdd.T, tau.T), repeat)

    timing = {
        "load_average": [round(x, 2) for x in os.getloadavg()],
        "plan_and_evaluate_ms": median_ms(lambda: evaluate(program), repeat),
        "plan_and_evaluate_cpu_ms": median_ms(lambda: evaluate(program), repeat, cpu=True),
        "first_evaluation_ms": median_ms(lambda: first_evaluation(program), repeat),
        "first_evaluation_cpu_ms": median_ms(lambda: first_evaluation(program), repeat, True),
        "plan_only_ms": median_ms(lambda: prepared.plan(), repeat),
        "energy_only_ms": median_ms(energy, repeat),
        "samples": sum(m.trajectory.n_samples for m in result.motions),
        # the machine's speed: pinocchio's RNEA on one thread, per sample
        "rnea_us_per_sample": round(1e3 * rnea_ms / n, 2),
    }
    objective = ChainObjective(program, 0, len(program.motions))
    start = time.perf_counter()
    optimum = optimize_chain(objective)
    optimise = {
        "optimize_s": round(time.perf_counter() - start, 3),
        "evaluations": optimum.evaluations,
        "t_fix": objective.t_fix,
        "t_min": round(optimum.t_min, 3),
        "saving_percent": round(optimum.saving, 2),
    }
    blended = load(SESSIONS / "palletizing_blended.toml")
    start = time.perf_counter()
    cycle = optimize_chain_cycle(blended)
    cycle_row = {
        "cycle_s": round(time.perf_counter() - start, 3),
        "evaluations": cycle.evaluations,
        "e_total": round(cycle.result.e_total, 1),
        "baseline_e_total": round(cycle.baseline.e_total, 1),
        "saving_percent": round(cycle.saving_against(cycle.baseline.e_total), 2),
    }
    out = {
        "benchmark": "chain",
        "chain": {
            "motions": len(program.motions),
            "t_mov_s": round(chain.t_mov, 3),
            "blends_s": [round(c.overlap, 3) for c in chain.corners],
            **timing,
        },
        "optimize": optimise,
        "palletizing_blended_cycle": cycle_row,
        "targets": TARGETS,
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
