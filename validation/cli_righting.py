"""``validate righting``: the righting controller in closed loop against the open-loop baseline."""

from __future__ import annotations

import argparse
import json
import time

from reduced.cli.options import (
    engine_arguments,
    engine_from_args,
    quiet_argument,
    robot_arguments,
    robot_from_args,
)
from reduced.cli.progress import progress_bar
from reduced.cli.types import positive_int
from validation.options import gif_size_argument, writable
from validation.store import json_safe

TRIALS = 200


def _plan(args: argparse.Namespace, model: object) -> tuple[object, str]:
    """The plan of ``--plan`` (checked against the robot) or one built now, and its origin."""
    from righting.plan import InvalidPlan, load_plan

    if args.plan is None:
        from righting.planner import build_plan

        return build_plan(model), "built by righting.planner"
    plan = load_plan(args.plan)
    if plan.urdf_sha256 != model.urdf_sha256 or plan.robot.joint_names != model.joint_names:
        raise InvalidPlan(
            "urdf_sha256", plan.urdf_sha256, "was made for another robot", source=str(args.plan)
        )
    return plan, str(args.plan)


def _cmd_righting(args: argparse.Namespace) -> int:
    from validation.closed_loop import (
        BUDGET_S,
        RightingJob,
        run_controller,
        run_righting_job,
        summarise,
    )
    from validation.sim import SimConfig, Simulator
    from validation.tipover import tip_over

    gif = None if args.gif is None else writable(args.gif, "--gif")
    model = robot_from_args(args)
    plan, origin = _plan(args, model)
    config = SimConfig()
    period = plan.attempts[0].period_s
    tips = [tip_over(args.seed, k, config.friction) for k in range(args.trials)]
    jobs = [RightingJob(model, plan, config, tip, k, period) for k, tip in enumerate(tips)]
    start = time.perf_counter()
    mine, base = [None] * len(jobs), [None] * len(jobs)
    with engine_from_args(args) as engine, progress_bar(len(jobs), "trials", args.quiet) as bar:
        for k, controller_run, baseline_run in engine.map_unordered(run_righting_job, jobs):
            mine[k], base[k] = controller_run, baseline_run
            bar.update(1)
    kinds = {}
    for tip, m, b in zip(tips, mine, base, strict=True):
        entry = kinds.setdefault(tip.kind, {"trials": 0, "tipped": 0, "righted": 0, "base": 0})
        entry["trials"] += 1
        if m.started_tipped:
            entry["tipped"] += 1
            entry["righted"] += int(m.success)
            entry["base"] += int(b.success)
    result = {
        "leg_cm": model.leg_cm,
        "trials": args.trials,
        "seed": args.seed,
        "plan": origin,
        "first_attempt": {
            "strategy": plan.attempts[0].strategy,
            "A_rad": plan.attempts[0].A_lat,
            "xi": plan.attempts[0].xi,
        },
        "tipped_trials": sum(r.started_tipped for r in mine),
        "upright_trials": sum(not r.started_tipped for r in mine),
        "budget_s": BUDGET_S,
        **summarise(mine),
        **summarise(base, "baseline_"),
        "by_kind": {
            kind: {
                "trials": e["trials"],
                "tipped": e["tipped"],
                "success_rate": e["righted"] / e["tipped"] if e["tipped"] else None,
                "baseline_success_rate": e["base"] / e["tipped"] if e["tipped"] else None,
            }
            for kind, e in sorted(kinds.items())
        },
        "elapsed_s": time.perf_counter() - start,
    }
    if gif is not None:
        from validation.render import GifRecorder

        recorder = GifRecorder(config.timestep, period, *args.gif_size, cycles=1.0)
        with Simulator(model, config) as sim:
            run_controller(sim, plan, tips[0], config, recorder)
        recorder.save(gif, args.quiet)
        result["gif"] = str(gif)
    if args.json:
        print(json.dumps(json_safe(result)))
    else:
        _print(result)
    return 0


def _rate(value: float | None) -> str:
    return "n/a" if value is None or value != value else f"{100 * value:.1f} %"


def _print(r: dict) -> None:
    first = r["first_attempt"]
    print(
        f"righting, legs {r['leg_cm']:g} cm: {r['trials']} seeded tip-overs (seed {r['seed']}), "
        f"{r['tipped_trials']} tipped, {r['upright_trials']} upright; plan {r['plan']} (first: "
        f"{first['strategy']}, A {first['A_rad']:.3f} rad, ξ {first['xi']:g})"
    )
    for name, p in (("controller", ""), ("baseline", "baseline_")):
        print(
            f"  {name:<10} success {_rate(r[p + 'success_rate'])}, time to right median "
            f"{r[p + 'time_to_right_median_s']:.2f} s, p95 {r[p + 'time_to_right_p95_s']:.2f} s, "
            f"work {r[p + 'work_J_median']:.2f} J, peak torque {r[p + 'peak_torque_Nm_median']:.2f}"
            f" N·m; failures {r[p + 'failures'] or 'none'}; upright starts turned over "
            f"{r[p + 'upright_turned_over']}"
        )
    for kind, e in r["by_kind"].items():
        print(
            f"  {kind:<6} {e['trials']} trials, {e['tipped']} tipped: controller "
            f"{_rate(e['success_rate'])}, baseline {_rate(e['baseline_success_rate'])}"
        )
    if "gif" in r:
        print(f"GIF of trial 0 written to {r['gif']}")


def add_righting(sub: argparse._SubParsersAction) -> None:
    """``validate righting``."""
    p = sub.add_parser(
        "righting",
        help="the righting controller in closed loop on seeded tip-overs, against the baseline",
        description="Seeded tip-overs produced physically (drops from 10–30 cm in random "
        "orientations, push-offs from a 5–10 cm step, slopes up to 20° within the floor's "
        "sliding angle; friction ±30 %), then the righting controller (righting.controller) "
        "on a simulated IMU (noise, bias) and encoders with 20 ms latency, and from the same "
        "state the open-loop baseline (rolling gait, A = π/4, 3 cycles, random phase). "
        "Reports success rate, time to right (median, p95), work, peak torque and failures "
        "by cause for both. Units: --leg in centimetres; times [s]; work [J]; torque [N·m].",
    )
    robot_arguments(p)
    p.add_argument(
        "--plan",
        default=None,
        metavar="FILE",
        help="plan.json of righting plan (default: built for the robot now)",
    )
    p.add_argument(
        "--trials", type=positive_int, default=TRIALS, help=f"tip-overs (default {TRIALS})"
    )
    p.add_argument("--seed", type=int, default=0, help="base seed of the tip-overs (default 0)")
    p.add_argument("--gif", default=None, metavar="FILE", help="render trial 0's controller run")
    gif_size_argument(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    engine_arguments(p)
    quiet_argument(p)
    p.set_defaults(func=_cmd_righting)
