"""``heubr-compare-gaits``: the paper's section IV comparison, its figures, time series and an offline animation.

With no arguments it runs the paper's four cases (A_D0.3, A_D0.5, B_D0.5, C_D0.5) and writes into ``out/``::

    report.json  report.md  <case>/timeseries.csv  figures/*.png  animation.html

Exit status as every command's (:mod:`heubr_gait.cli.common`): 0 done, 1 an outside failure, 2 bad input,
3 a case cannot be walked, 130/143 interrupted. Every input is checked before the output folder is
touched; the outputs are staged and published only when the run succeeds, ``report.json`` last, under
:class:`heubr_gait.io.files.OutputFolder`'s rules (``docs/outputs.md``).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from heubr_gait.analysis.comparison import run_case, with_force_split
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
    out_folder,
    positive_float,
    robot_from_args,
    run_main,
)
from heubr_gait.cli.helptext import OUT_FOLDER_RULE, epilog
from heubr_gait.compiled import compile_kernels
from heubr_gait.dynamics.distributions import FORCE_DISTRIBUTIONS, force_distribution
from heubr_gait.gaits import gait_letters
from heubr_gait.inputs.validation import (
    MAX_SAMPLES_PER_RUN,
    case_folder,
    check_samples_per_cycle,
    check_total,
    fps_arg,
    friction_arg,
)
from heubr_gait.io.files import OutputFolder, write_atomic

PROG = "heubr-compare-gaits"
REPORTS = ("report.json", "report.md")


def build_parser() -> argparse.ArgumentParser:
    """The ``heubr-compare-gaits`` command line (options, help, exit status)."""
    parser = OneLineParser(
        prog=PROG,
        description="Reproduce section IV of the HEUBR_1 toe-joint gait paper: plan gaits A, B, C, compute "
        "joint torques and the ZMP, check the paper's comparisons, and write report, time series, figures "
        "and an offline meshcat animation.",
        epilog=epilog("Exit status: 0 done, 2 bad command line or parameters, 3 a case cannot be walked."),
    )
    parser.add_argument(
        "--out",
        type=out_folder,
        default=Path("out"),
        metavar="DIR",
        help=f"output folder (default: out/); {OUT_FOLDER_RULE}",
    )
    parser.add_argument(
        "--cases",
        type=Path,
        metavar="FILE",
        help="TOML file of cases: one [name] table per case with gait = "
        f"{'|'.join(repr(g) for g in gait_letters())} and any gait "
        "parameters (D, H, Tc, beta, mu, Th, x_h1, x_h3, varphi1, psi1, phi1, gamma, clearance, dt, ...); "
        "names: letters, digits, _ . - (not starting with . or -), at most 64; a case's own dt is honoured; "
        "default: the paper's four cases",
    )
    parser.add_argument(
        "--dt",
        type=positive_float,
        default=1e-3,
        metavar="S",
        help="sampling step of the time series [s] of every case that gives no dt (default 0.001); at most "
        "100000 samples per cycle and 400000 per run",
    )
    parser.add_argument(
        "--friction",
        type=friction_arg,
        default=0.8,
        metavar="MU",
        help="Coulomb friction coefficient of the ground for the force split, in (0, 10] (default 0.8)",
    )
    parser.add_argument(
        "--fps", type=fps_arg, default=30.0, help="frames per second of the animation, 1 to 240 (default 30)"
    )
    add_force_split_arguments(parser)
    parser.add_argument("--no-animation", action="store_true", help="skip animation.html")
    parser.add_argument("--no-figures", action="store_true", help="skip figures/*.png")
    parser.add_argument(
        "--serve",
        action="store_true",
        help="after writing, keep a live meshcat viewer open (prints its URL; Ctrl-C to quit); "
        "never the default, so the default works on a headless machine",
    )
    parser.add_argument(
        "--envelope",
        type=Path,
        metavar="FILE",
        help="an envelope.json written by heubr-envelope: adds the paper's 'larger walking step and quicker "
        "walking speed' claims (C against A and B) to the report",
    )
    parser.add_argument(
        "--no-robustness",
        action="store_true",
        help="skip the robustness of the claims over the committed admissible parameter sets (measured only for "
        "the paper's four cases, about 5 s)",
    )
    add_robot_arguments(parser)  # the robustness is measured for heubr1 only
    add_standard_arguments(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    """Validate every input, compute the cases and write the outputs into ``--out``; the exit status."""
    # Imports here keep --help fast and let bad input fail before the heavy modules load.
    # at call time: keeps analysis.cases out of the start-up of heubr-compare-gaits
    from heubr_gait.analysis.cases import (
        load_cases,
        paper_cases,
    )

    # at call time: keeps studies.robot_sets out of the start-up of heubr-compare-gaits
    from heubr_gait.studies.robot_sets import robot_paper_cases

    args.robot = robot_from_args(args)  # an unknown name or a bad toe split fails here, before --out is touched
    out: Path = args.out
    # Every input is validated, and the work bounded, before the output folder is touched.
    defaults = {"dt": args.dt}
    if args.cases:
        cases = load_cases(args.cases, defaults=defaults)
    elif args.robot.name == "heubr1":
        cases = paper_cases(defaults)
    else:  # the robot's searched gaits, else the paper's cases scaled to its leg (docs/robots.md)
        cases, _ = robot_paper_cases(args.robot, defaults)
    total = 0
    for case in cases:
        case_folder(out, case.name)
        with for_case(case.name):
            total += check_samples_per_cycle(case.params.Tc, case.params.dt)
    check_total(
        "samples",
        total,
        MAX_SAMPLES_PER_RUN,
        "the samples of all cases of one run",
        "use a coarser --dt or fewer cases",
    )
    if not args.no_animation:
        # at call time: keeps reports.animation out of the start-up of heubr-compare-gaits
        from heubr_gait.reports.animation import check_animation_frames

        check_animation_frames([case.params.Tc for case in cases], args.fps)
    if args.envelope is not None:  # a bad envelope file fails before any work
        # at call time: keeps analysis.claims out of the start-up of heubr-compare-gaits
        from heubr_gait.analysis.claims import load_envelope_gaits

        load_envelope_gaits(args.envelope)
    args.split = force_split_from_args(args)
    names = [*REPORTS, *(case.name for case in cases)]
    names += [] if args.no_figures else ["figures"]
    names += [] if args.no_animation else ["animation.html"]
    names += [] if args.robot.has_committed_urdf else [args.robot.urdf_file]
    with OutputFolder(out, PROG, names) as folder:  # locked for the run; nothing replaced until it succeeds
        return _compute(args, cases, folder)


def _compute(args: argparse.Namespace, cases: list, folder) -> int:
    # at call time: keeps reports.compare out of the start-up of heubr-compare-gaits
    from heubr_gait.reports.compare import (
        timeseries_text,
        write_report,
    )

    progress = Progress(args.quiet)
    compile_kernels(progress)  # the cold-start line and one per kernel, when the cache lacks any
    out, stage = folder.path, folder.stage
    robot = args.robot
    if not robot.has_committed_urdf:  # a toe split of the user's: its planar URDF goes with the report
        robot = robot.with_urdf_in(stage)
    results = []
    for case in cases:
        progress(f"{case.name}: planning gait {case.gait} and inverse dynamics (dt = {case.params.dt:g} s)")
        with for_case(case.name):
            # Sampled at the case's own dt, which is what report.json states for it.
            result = run_case(case, dt=case.params.dt, friction=args.friction, robot=robot, force_split=args.split)
        dyn = result.dynamics
        progress(
            f"{case.name}: {'stable' if dyn.stable else 'UNSTABLE'}, min ZMP margin "
            f"{dyn.min_margin_m * 1000:.1f} mm, {dyn.n_invalid} invalid splits"
        )
        write_atomic(case_folder(stage, case.name) / "timeseries.csv", timeseries_text(result))
        results.append(result)
    figure_paths: list[str] = []
    if not args.no_figures:
        progress("figures")
        # at call time: keeps reports.figures out of the start-up of heubr-compare-gaits
        from heubr_gait.reports.figures import write_figures

        figure_paths = [f"figures/{p.name}" for p in write_figures(results, stage / "figures", robot=robot)]
    if not args.no_animation:
        progress("animation.html")
        # at call time: keeps reports.animation out of the start-up of heubr-compare-gaits
        from heubr_gait.reports.animation import (
            AnimationTrack,
            write_animation_html,
        )

        tracks = [
            AnimationTrack(
                r.case.name,
                r.cycle.t,
                r.cycle.q,
                r.dynamics.zmp_x,
                r.dynamics.support_min_x,
                r.dynamics.support_max_x,
                robot=r.robot.name,
            )
            for r in results
        ]
        write_animation_html(stage / "animation.html", tracks, fps=args.fps, robot=robot)
    claims, robustness = _claims(results, args, robot, progress)
    # at call time: keeps studies.verdicts out of the start-up of heubr-compare-gaits
    from heubr_gait.studies.verdicts import searches_at_steps

    searches = searches_at_steps(results, progress)  # what the robot can do at the step of a case that fails
    progress("report")
    write_report(stage, results, args.friction, figure_paths, claims, robustness, searches)
    # Move into place, report.json last.
    folder.publish(last="report.json")
    progress(f"done: {out / 'report.md'}")
    if args.serve:
        _serve(results, robot)
    return EXIT_OK


def _claims(results, args: argparse.Namespace, robot, progress: Progress):
    """The claims of ``results`` (also under the other force split), with their robustness for the paper's cases."""
    # at call time: keeps analysis.claims out of the start-up of heubr-compare-gaits
    from heubr_gait.analysis.claims import (
        attach_force_split_verdicts,
        attach_robustness,
        evaluate_claims,
    )

    claims = evaluate_claims({r.case.name: r for r in results})
    verdicts = {args.split.name: claims}
    for other in sorted(set(FORCE_DISTRIBUTIONS) - {args.split.name}):
        progress(f"the claims under the {other!r} force split")
        method = force_distribution(other)
        verdicts[other] = evaluate_claims({r.case.name: with_force_split(r, method) for r in results})
    claims = attach_force_split_verdicts(claims, verdicts)
    if args.envelope is not None:
        # at call time: keeps analysis.claims out of the start-up of heubr-compare-gaits
        from heubr_gait.analysis.claims import (
            envelope_claims,
            load_envelope_gaits,
        )

        claims += envelope_claims(load_envelope_gaits(args.envelope), args.envelope.name)
    if args.cases or args.no_robustness or robot.name != "heubr1":  # the admissible sets are HEUBR_1's
        return claims, None
    # at call time: keeps studies.parameter_sets out of the start-up of heubr-compare-gaits
    from heubr_gait.studies.parameter_sets import load_parameter_sets

    # at call time: keeps studies.robustness out of the start-up of heubr-compare-gaits
    from heubr_gait.studies.robustness import (
        ROBUSTNESS_DT_S,
        claims_over_sets,
        robustness_info,
    )

    sets = load_parameter_sets()
    progress(f"robustness: the claims over {sets.n_sets} admissible parameter sets at {ROBUSTNESS_DT_S * 1000:g} ms")
    per_set = claims_over_sets(sets, ROBUSTNESS_DT_S, args.friction, robot, progress, args.split)
    return attach_robustness(claims, per_set), robustness_info(sets, ROBUSTNESS_DT_S)


def _serve(results, robot) -> None:  # pragma: no cover - interactive
    # at call time: keeps pinocchio.visualize out of the start-up of heubr-compare-gaits
    from pinocchio.visualize import MeshcatVisualizer

    viz = MeshcatVisualizer(robot.model, robot.collision_model, robot.visual_model)
    viz.initViewer(open=False)
    viz.loadViewerModel()
    print(f"meshcat viewer: {viz.viewer.url()}  (Ctrl-C to quit)", file=sys.stderr)
    try:
        while True:
            for r in results:
                for k in range(0, len(r.cycle.t), 33):
                    viz.display(r.cycle.q[k])
                    time.sleep(0.033)
    except KeyboardInterrupt:
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heubr-compare-gaits``: parse ``argv`` (``sys.argv`` if None), run; the exit status."""
    args = build_parser().parse_args(argv)
    return run_main(PROG, run, args)


if __name__ == "__main__":
    raise SystemExit(main())
