"""``heubr-simulate``: the planned torques drive physics: a strict replay (Pinocchio) and a walk in MuJoCo.

With no arguments it runs the paper's four cases and writes into ``out/simulation``::

    simulation.json  simulation.md  figures/<case>_mujoco.png  simulation.html

- replay: :func:`heubr_gait.simulation.replay.replay_cycle` (the plan's rigid contacts and torques, RK4);
- MuJoCo: :func:`heubr_gait.simulation.mujoco.simulate_case` (engine contacts, feedforward plus a small joint PD,
  several cycles); a case that falls is re-run once with the joint limits off, to tell whether a limit is the
  cause, and that run is reported as a diagnostic, never as the result;
- ``simulation.html``: one meshcat page, the planned robot (translucent grey) and the simulated one.

Exit status: 0 done (whether or not every case walked: the report says); 1 an outside failure (a full disk,
...); 2 bad command line, parameters or output folder; 3 a case cannot be planned; 130/143 interrupted. Inputs
are checked and the work per case bounded (:mod:`heubr_gait.inputs.validation`; a case file may not give ``dt``) before
the output folder is touched; the folder's rules: :class:`heubr_gait.io.files.OutputFolder`, ``docs/cli.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from heubr_gait.cli.common import EXIT_BAD_INPUT as EXIT_BAD_INPUT  # re-exported: callers test the codes
from heubr_gait.cli.common import EXIT_CANNOT_WALK as EXIT_CANNOT_WALK
from heubr_gait.cli.common import (
    EXIT_OK,
    OneLineParser,
    Progress,
    add_force_split_arguments,
    add_robot_arguments,
    add_standard_arguments,
    for_case,
    force_split_from_args,
    int_in_range,
    out_folder,
    robot_from_args,
    robot_in_folder,
    run_main,
)
from heubr_gait.cli.helptext import OUT_FOLDER_RULE, epilog
from heubr_gait.compiled import compile_kernels
from heubr_gait.exceptions import TooMuchWork
from heubr_gait.inputs.validation import (
    MAX_REPLAY_STEPS_PER_CASE,
    MAX_SIM_STEPS_PER_CASE,
    MIN_STEP_S,
    check_samples_per_cycle,
    float_in_range,
    fps_arg,
    friction_arg,
)
from heubr_gait.io.files import OutputFolder, write_atomic
from heubr_gait.io.jsonio import dumps_strict
from heubr_gait.reports.simulation import mujoco_verdict, report_markdown, write_figures, write_side_by_side_html

if TYPE_CHECKING:
    pass

PROG = "heubr-simulate"
REPORTS = ("simulation.json", "simulation.md")
REFUSED_FIELDS = {"dt": "a simulation is sampled at --sim-step and --replay-step, a case's dt would be ignored"}


def build_parser() -> argparse.ArgumentParser:
    """The ``heubr-simulate`` command line (options, help, exit status)."""
    parser = OneLineParser(
        prog=PROG,
        description="Drive physics with the planned torques: strict replay in Pinocchio's rigid-contact forward "
        "dynamics, and a walk of several cycles in MuJoCo (feedforward plus a small joint PD); writes "
        "simulation.json, simulation.md, figures and a meshcat page of the planned and simulated robots.",
        epilog=epilog(
            "Exit status: 0 done (the report says which cases walked), 2 bad command line or parameters, "
            "3 a case cannot be planned."
        ),
    )
    parser.add_argument(
        "--out",
        type=out_folder,
        default=Path("out/simulation"),
        metavar="DIR",
        help=f"output folder (default out/simulation); {OUT_FOLDER_RULE}",
    )
    parser.add_argument(
        "--cases",
        type=Path,
        metavar="FILE",
        help="TOML case file as for heubr-compare-gaits (a case may not give dt here); default: the paper's cases "
        "(for another robot than heubr1: its searched cases where it has them, else the paper's scaled to its leg)",
    )
    add_robot_arguments(parser)  # its planar URDF is the MuJoCo model, its limits the motors' and joints'
    parser.add_argument("--cycles", type=int_in_range(1, 50), default=3, help="MuJoCo cycles per case (default 3)")
    parser.add_argument(
        "--kp", type=float_in_range(0.0, 1e5), default=200.0, help="joint PD stiffness [N m/rad], 0 to 1e5"
    )
    parser.add_argument(
        "--kd", type=float_in_range(0.0, 1e4), default=8.0, help="joint PD damping [N m s/rad], 0 to 1e4"
    )
    parser.add_argument(
        "--sim-step",
        type=float_in_range(MIN_STEP_S, 2e-3, "s"),
        default=5e-4,
        metavar="S",
        help="MuJoCo time step [s], 1e-5 to 0.002 (default 0.0005); at most 500000 steps (cycles * Tc / S) per case",
    )
    parser.add_argument(
        "--replay-step",
        type=float_in_range(MIN_STEP_S, 0.01, "s"),
        default=1e-3,
        metavar="S",
        help="replay RK4 step [s], 1e-5 to 0.01 (default 0.001); at most 100000 steps (Tc / S) per case",
    )
    parser.add_argument(
        "--friction", type=friction_arg, default=0.8, metavar="MU", help="friction, in (0, 10] (default 0.8)"
    )
    add_force_split_arguments(parser)
    parser.add_argument("--fps", type=fps_arg, default=30.0, help="frames per second of the page, 1 to 240")
    parser.add_argument("--no-animation", action="store_true", help="skip simulation.html")
    parser.add_argument("--no-figures", action="store_true", help="skip figures/*.png")
    add_standard_arguments(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    """Validate every input, simulate the cases and write the outputs into ``--out``; the exit status."""
    # at call time: keeps analysis.cases out of the start-up of heubr-simulate
    from heubr_gait.analysis.cases import load_cases

    # at call time: keeps simulation.mujoco out of the start-up of heubr-simulate
    from heubr_gait.simulation.mujoco import SimulationSettings

    # at call time: keeps studies.robot_sets out of the start-up of heubr-simulate
    from heubr_gait.studies.robot_sets import robot_paper_cases

    args.robot = robot_from_args(args)  # an unknown name or a bad --urdf fails here, before --out is touched

    settings = SimulationSettings(
        timestep_s=args.sim_step,
        cycles=args.cycles,
        kp=args.kp,
        kd=args.kd,
        friction=args.friction,
        contact_solref=(max(0.004, 2 * args.sim_step), 1.0),
        force_split=args.force_split,
        **({"transition_s": args.transition_s} if args.transition_s is not None else {}),
    )
    force_split_from_args(args)  # --transition-s only with the smooth split
    out: Path = args.out
    # the paper's cases as compare-gaits runs them: the robot's searched sets where it has them
    cases = load_cases(args.cases, refused=REFUSED_FIELDS) if args.cases else robot_paper_cases(args.robot)[0]
    for case in cases:
        with for_case(case.name):
            check_bounds(case.params.Tc, settings.cycles, args.sim_step, args.replay_step)
    if not args.no_animation:
        # at call time: keeps reports.animation out of the start-up of heubr-simulate
        from heubr_gait.reports.animation import check_animation_frames

        check_animation_frames([settings.cycles * case.params.Tc for case in cases], args.fps)
    names = [*REPORTS, *([] if args.no_figures else ["figures"]), *([] if args.no_animation else ["simulation.html"])]
    names += [] if args.robot.has_committed_urdf else [args.robot.urdf_file]
    with OutputFolder(out, PROG, names) as folder:  # locked for the run; nothing replaced until it succeeds
        return _simulate(args, cases, settings, folder)


def check_bounds(Tc: float, cycles: int, sim_step: float, replay_step: float) -> None:
    """Refuse a case whose simulation or replay would exceed the documented bounds (before any work)."""
    check_samples_per_cycle(Tc, sim_step, field="--sim-step")
    steps = cycles * Tc / sim_step
    if not steps <= MAX_SIM_STEPS_PER_CASE:
        raise TooMuchWork(
            "--sim-step",
            sim_step,
            f"cycles * Tc / sim_step = {cycles} * {Tc:g} / {sim_step:g} = {steps:.3g} MuJoCo steps > "
            f"{MAX_SIM_STEPS_PER_CASE}",
            fix=f"use --sim-step >= {cycles * Tc / MAX_SIM_STEPS_PER_CASE:.3g} s or fewer --cycles",
        )
    replay = Tc / replay_step
    if not replay <= MAX_REPLAY_STEPS_PER_CASE:
        raise TooMuchWork(
            "--replay-step",
            replay_step,
            f"Tc / replay_step = {Tc:g} / {replay_step:g} = {replay:.3g} RK4 steps > {MAX_REPLAY_STEPS_PER_CASE}",
            fix=f"use --replay-step >= {Tc / MAX_REPLAY_STEPS_PER_CASE:.3g} s",
        )


def _tracking(run: Any) -> dict[str, Any]:
    """What the force-split comparison reports of one MuJoCo run."""
    return {
        "fell": run.fell,
        "cycles_walked": run.cycles_walked,
        "feedforward_share": run.feedforward_share,
        "rms_joint_error_rad": run.rms_joint_error_rad,
        "max_base_drift_m": run.max_base_drift_m,
    }


def _params_record(params: Any) -> dict[str, Any]:
    """The case's gait parameters as used (``dt`` left out: the simulation has its own steps)."""
    record = dataclasses.asdict(params)
    record.pop("dt", None)
    if record.get("Th") is None:
        record["Th"] = params.th
    return record


def _simulate(args: argparse.Namespace, cases: list, settings: Any, folder: Any) -> int:
    # at call time: keeps simulation.mujoco out of the start-up of heubr-simulate
    from heubr_gait.simulation.mujoco import simulate_case

    # at call time: keeps simulation.replay out of the start-up of heubr-simulate
    from heubr_gait.simulation.replay import replay_cycle

    progress = Progress(args.quiet)
    compile_kernels(progress)  # the cold-start line and one per kernel, when the cache lacks any
    out, stage = folder.path, folder.stage
    robot = robot_in_folder(args.robot, stage)  # --urdf or a toe split: its planar URDF goes with the outputs
    records, runs = [], []
    for case in cases:
        with for_case(case.name):
            progress(f"{case.name}: strict replay (RK4, {args.replay_step:g} s)")
            rep = replay_cycle(
                case.gait,
                case.params,
                step_s=args.replay_step,
                friction=args.friction,
                robot=robot,
                force_split=settings.distribution(),
            )
            progress(f"{case.name}: replay max joint error {rep.max_abs_joint_error_rad:.2e} rad")
            progress(f"{case.name}: MuJoCo, {settings.cycles} cycles")
            sim = simulate_case(case.name, case.gait, case.params, settings, robot=robot)
        diagnosis = None
        if sim.fell:
            progress(f"{case.name}: fell; diagnostic re-run with the joint limits off")

            diag_settings = dataclasses.replace(settings, enforce_joint_limits=False)
            with for_case(case.name):
                diagnosis = simulate_case(case.name, case.gait, case.params, diag_settings, robot=robot)
        mj = sim.to_dict()
        mj["verdict"] = mujoco_verdict(sim, diagnosis)
        if diagnosis is not None:
            mj["diagnosis_without_joint_limits"] = {
                k: v for k, v in diagnosis.to_dict().items() if k not in ("settings", "pd_gains")
            }
        progress(f"{case.name}: {mj['verdict']}")
        other_split = "min-torque" if settings.force_split == "smooth" else "smooth"
        progress(f"{case.name}: MuJoCo with the {other_split!r} force split, for comparison")

        with for_case(case.name):
            other_settings = dataclasses.replace(settings, force_split=other_split)
            other = simulate_case(case.name, case.gait, case.params, other_settings, robot=robot)
        records.append(
            {
                "name": case.name,
                "gait": case.gait,
                "params": _params_record(case.params),
                "replay": rep.to_dict(),
                "mujoco": mj,
                "by_force_split": {
                    settings.force_split: _tracking(sim),
                    other_split: _tracking(other),
                },
            }
        )
        runs.append(sim)
    figure_paths: list[str] = []
    if not args.no_figures:
        progress("figures")
        figure_paths = [f"figures/{p.name}" for p in write_figures(runs, stage / "figures")]
    if not args.no_animation:
        progress("simulation.html")
        write_side_by_side_html(robot, stage / "simulation.html", runs, fps=args.fps)
    report = {
        "model": {**robot.report_model(), "title": robot.title},
        "settings": {
            "replay_step_s": args.replay_step,
            "sim_step_s": settings.timestep_s,
            "cycles": settings.cycles,
            "kp": settings.kp,
            "kd": settings.kd,
            "toe_gain_scale": settings.toe_gain_scale,
            "friction": settings.friction,
            "force_split": settings.force_split,
            "force_distribution": settings.distribution().description,
        },
        "cases": records,
        "figures": figure_paths,
        "runtime_s": progress.elapsed_s,
    }
    write_atomic(stage / "simulation.md", report_markdown(report, figure_paths))
    write_atomic(stage / "simulation.json", dumps_strict(report, indent=2) + "\n")
    folder.publish(last="simulation.json")
    progress(f"done: {out / 'simulation.md'}")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heubr-simulate``: parse ``argv`` (``sys.argv`` if None), run; the exit status."""
    args = build_parser().parse_args(argv)
    return run_main(PROG, run, args)


if __name__ == "__main__":
    raise SystemExit(main())
