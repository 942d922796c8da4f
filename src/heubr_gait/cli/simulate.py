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
are checked and the work per case bounded (:mod:`heubr_gait.io.inputs`; a case file may not give ``dt``) before
the output folder is touched; the folder's rules: :class:`heubr_gait.io.files.OutputFolder`, ``docs/cli.md``.
"""

from __future__ import annotations

import argparse
import math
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
from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.io.inputs import MIN_STEP_S, float_in_range, fps_arg, friction_arg
from heubr_gait.io.jsonio import dumps_strict

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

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


# ---------------------------------------------------------------- verdicts
def mujoco_verdict(run: Any, diagnosis: Any | None) -> str:
    """One sentence: did it walk, and if not, why (fall, limit, slip, saturation)."""
    d = run.to_dict()
    if not run.fell:
        text = f"walked {d['cycles']} cycles without falling"
    else:
        text = f"fell at t = {run.fall_time_s:.3f} s ({run.fall_reason}) after {d['cycles']} whole cycles"
    causes = []
    if run.limit_hits:
        causes.append(
            "joint limits reached: "
            + ", ".join(f"{j} at t = {t:.3f} s" for j, t in sorted(run.limit_hits.items(), key=lambda x: x[1]))
        )
    if run.saturated:
        causes.append(
            "torque at the effort limit: " + ", ".join(f"{j} ({n} samples)" for j, n in run.saturated.items())
        )
    if diagnosis is not None:
        dd = diagnosis.to_dict()
        causes.append(
            f"with the joint limits off the same case {'walks' if not diagnosis.fell else 'still falls'} "
            f"({dd['cycles']} cycles, feedforward share {dd['feedforward_share']:.3f}, RMS error "
            f"{dd['rms_joint_error_rad']:.4f} rad)" + (": the joint limit is the cause" if not diagnosis.fell else "")
        )
    return text + (". " + "; ".join(causes) if causes else "") + "."


# ---------------------------------------------------------------- figures
def plot_case(run: Any, fig: Any) -> Any:
    """Planned versus simulated joint angles, torques and ZMP of one MuJoCo run, on ``fig`` (3 axes)."""
    import numpy as np

    from heubr_gait.robots.params import JOINT_NAMES

    axes = fig.subplots(3, 1, sharex=True)
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
    t = run.t
    for j in range(4):  # left leg; the right is the same shifted by Tc
        name = JOINT_NAMES[j].replace("_joint", "")
        axes[0].plot(t, run.q_plan[:, 3 + j], "--", color=colors[j], lw=1.0)
        axes[0].plot(t, run.q_sim[:, 3 + j], "-", color=colors[j], lw=1.0, label=name)
        axes[1].plot(t, run.tau_ff[:, j], "--", color=colors[j], lw=1.0)
        axes[1].plot(t, run.tau_applied[:, j], "-", color=colors[j], lw=1.0, label=name)
    axes[0].set_ylabel("angle [rad]")
    axes[0].legend(loc="upper right", fontsize=7, ncol=4)
    axes[0].set_title(
        f"{run.name}: MuJoCo (solid) vs plan (dashed), kp = {run.settings.kp:g}, kd = {run.settings.kd:g}, "
        f"feedforward share {run.feedforward_share:.2f}",
        fontsize=9,
    )
    axes[1].set_ylabel("torque [N m]\napplied vs plan")
    axes[2].plot(t, run.zmp_plan, "--", color="k", lw=1.0, label="plan ZMP")
    cop = np.where(np.isfinite(run.cop_sim), run.cop_sim, np.nan)
    axes[2].plot(t, cop, "-", color="tab:red", lw=0.8, label="simulated CoP")
    axes[2].plot(t, run.q_plan[:, 0], "--", color="tab:gray", lw=1.0, label="plan hip x")
    axes[2].plot(t, run.q_sim[:, 0], "-", color="tab:gray", lw=1.0, label="simulated hip x")
    if run.fell:
        for ax in axes:
            ax.axvline(run.fall_time_s, color="r", lw=1.5)
    axes[2].set_ylabel("x [m]")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(loc="upper left", fontsize=7, ncol=2)
    for ax in axes:
        ax.grid(alpha=0.3)
    return axes


def write_figures(runs: Sequence[Any], folder: Path) -> list[Path]:
    """``folder/<case>_mujoco.png`` for every run."""
    from matplotlib.figure import Figure

    from heubr_gait.io.files import make_folder, write_figure

    make_folder(folder)
    paths = []
    for run in runs:
        fig = Figure(figsize=(9, 8), dpi=100)
        plot_case(run, fig)
        fig.tight_layout()
        paths.append(write_figure(fig, folder / f"{run.name}_mujoco.png"))
    return paths


# ---------------------------------------------------------------- meshcat page
def write_side_by_side_html(path: Path, runs: Sequence[Any], robot: Robot, fps: float = 30.0) -> Path:
    """One offline page: planned robot (translucent grey) and simulated robot, same place, case after case."""
    import warnings

    import numpy as np

    from heubr_gait.io.files import write_atomic
    from heubr_gait.viz.animation import find_remote_fetches, meshcat_viewer

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat.animation
        from pinocchio.visualize import MeshcatVisualizer

    x_all = np.concatenate([r.q_plan[:, 0] for r in runs] + [r.q_sim[:, 0] for r in runs])
    x_center = 0.5 * (float(x_all.min()) + float(x_all.max()))
    span = float(x_all.max() - x_all.min())
    with meshcat_viewer() as viewer:
        for key in ("top_color", "bottom_color"):
            viewer["/Background"].set_property(key, [1.0, 1.0, 1.0])
        shift = np.eye(4)
        shift[:3, 3] = (-x_center, 0.0, -0.75)
        viewer["walk"].set_transform(shift)
        viewer["/Grid"].set_transform(shift)
        viewer["/Axes"].set_property("visible", False)
        distance = max(1.1, (0.5 * span + 0.6) / (4.0 / 3.0)) / math.tan(0.5 * math.radians(75.0))
        viewer["/Cameras/default/rotated/<object>"].set_property("position", [0.0, 0.3, distance])
        scene = viewer["walk"]
        vizs = []
        for node, color in (("planned", [0.55, 0.55, 0.55, 0.35]), ("simulated", None)):
            viz = MeshcatVisualizer(robot.model, None, robot.visual_model)
            viz.initViewer(viewer=scene, open=False)
            viz.loadViewerModel(rootNodeName=node, visual_color=color)
            vizs.append(viz)
        anim = meshcat.animation.Animation(default_framerate=fps)
        frame_no = 0
        try:
            for r in runs:
                times = np.arange(0.0, float(r.t[-1]), 1.0 / fps)
                idx = np.clip(np.searchsorted(r.t, times), 0, len(r.t) - 1)
                for i in list(idx) + [len(r.t) - 1] * int(0.5 * fps):
                    with anim.at_frame(scene, frame_no) as target:
                        for viz, q in zip(vizs, (r.q_plan[i], r.q_sim[i]), strict=True):
                            viz.viewer = target
                            viz.display(q)
                    frame_no += 1
        finally:
            for viz in vizs:
                viz.viewer = scene
        for viz, q in zip(vizs, (runs[0].q_plan[0], runs[0].q_sim[0]), strict=True):
            viz.display(q)
        viewer.set_animation(anim, play=True, repetitions=math.inf)
        html: str = viewer.static_html()
    remote = find_remote_fetches(html)
    if remote:
        raise HeubrGaitError(f"the meshcat page would fetch remote resources, first: {remote[0]!r}")
    return write_atomic(path, html)


# ---------------------------------------------------------------- report
def _fmt(x: float, spec: str = ".3g") -> str:
    return format(x, spec) if isinstance(x, (int, float)) and math.isfinite(x) else "n/a"


def report_markdown(report: dict[str, Any], figures: Sequence[str]) -> str:
    """simulation.md."""
    model = report.get("model", {})
    title = f": {model['title']}" if model.get("title") else ""
    out = [f"# Simulation{title}: the planned torques drive physics\n"]
    if model:
        out.append(
            f"Robot: **{model['title']}** (`{model['robot']}`, `{model['urdf']}`, {model['total_mass_kg']:.3f} kg); "
            "limits per joint: "
            + ", ".join(f"`{j}` {src}" for j, src in model["limits_source"].items())
            + " (`urdf`: the robot's own, `assumed`: ours, docs/robots.md).\n"
        )
    out.append(
        "Two checks per case. **Strict replay**: the plan's contact set of each phase as rigid bilateral "
        "point contacts, the plan's torques evaluated at every RK4 stage, restart from the planned state at "
        "the start of each contact phase (every declared discontinuity is one), locked toes (A, B) as joint "
        "constraints, no constraint stabilisation. **MuJoCo**: the URDF with a planar base, contact spheres at "
        "heel, ball and tip found by the engine, friction as in the plan, feedforward (plan torques) plus a "
        "joint PD, joint position and effort limits of the URDF in force.\n"
    )
    s = report["settings"]
    out.append(
        f"Replay step {s['replay_step_s']:g} s. MuJoCo step {s['sim_step_s']:g} s, {s['cycles']} cycles, "
        f"PD kp = {s['kp']:g} N m/rad, kd = {s['kd']:g} N m s/rad on hip, knee and ankle "
        f"(toe joints of gait C: {s['toe_gain_scale']:g} times these), friction {s['friction']:g}. "
        f"Feedforward share = rms(ff) / (rms(ff) + rms(pd)) over the driving joints. Run time "
        f"{report['runtime_s']:.1f} s.\n"
    )
    out.append("## Strict replay\n")
    out.append(
        "| case | max joint error [rad] | worst joint | at t [s] | horizon [s] | longest phase [s] | "
        "contact drift [m] | foot force error [N] |"
    )
    out.append("|---|---|---|---|---|---|---|---|")
    for c in report["cases"]:
        r = c["replay"]
        out.append(
            f"| {c['name']} | {r['max_abs_joint_error_rad']:.2e} | {r['worst_joint']} | {r['worst_time_s']:.3f} | "
            f"{r['horizon_s']:g} | {r['longest_phase_s']:g} | {r['max_contact_drift_m']:.1e} | "
            f"{r['max_force_error_n']:.1e} |"
        )
    out.append("\n## MuJoCo\n")
    out.append(
        "| case | cycles | fell | RMS joint error [rad] | max joint error [rad] | max base drift [m] | "
        "feedforward share | RMS Fz error [N] | RMS Fx error [N] | RMS CoP - plan ZMP [m] |"
    )
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    for c in report["cases"]:
        m = c["mujoco"]
        out.append(
            f"| {c['name']} | {m['cycles']} / {m['cycles_requested']} | {'**yes**' if m['fell'] else 'no'} | "
            f"{_fmt(m['rms_joint_error_rad'], '.4f')} | {_fmt(m['max_abs_joint_error_rad'], '.3f')} | "
            f"{_fmt(m['max_base_drift_m'], '.3f')} | {_fmt(m['feedforward_share'], '.3f')} | "
            f"{_fmt(m['rms_vertical_force_error_n'], '.1f')} | {_fmt(m['rms_horizontal_force_error_n'], '.1f')} | "
            f"{_fmt(m['rms_cop_minus_plan_zmp_m'], '.3f')} |"
        )
    out.append("\n### The planned torques under each force split\n")
    out.append("| case | force split | walked | feedforward share | RMS joint error [rad] | max base drift [m] |")
    out.append("|---|---|---|---|---|---|")
    for c in report["cases"]:
        for split, m in c.get("by_force_split", {}).items():
            walked = f"fell, {m['cycles_walked']} cycles" if m["fell"] else f"{m['cycles_walked']} cycles"
            out.append(
                f"| {c['name']} | {split} | {walked} | {_fmt(m['feedforward_share'], '.3f')} | "
                f"{_fmt(m['rms_joint_error_rad'], '.4f')} | {_fmt(m['max_base_drift_m'], '.3f')} |"
            )
    out.append("\n### Verdicts\n")
    for c in report["cases"]:
        out.append(f"- **{c['name']}**: {c['mujoco']['verdict']}")
        slips = c["mujoco"]["slips"]
        if slips:
            listed = ", ".join(f"{e['point']} at {e['time_s']:.3f} s ({e['speed_mps']:.2f} m/s)" for e in slips[:8])
            more = f" and {len(slips) - 8} more" if len(slips) > 8 else ""
            out.append(f"  Loaded contacts sliding (first per point and cycle): {listed}{more}.")
    out.append(
        "\nA slip listed within a few hundredths of a second of a lift-off (t = Td + k Tc) or a touchdown "
        "(t = k Tc) is a foot leaving or landing slightly early or late in the soft contact, not a stance "
        "foot sliding.\n"
    )
    if figures:
        out.append("## Figures\n")
        out.extend(f"![{Path(f).stem}]({f})\n" for f in figures)
    return "\n".join(out) + "\n"


def run(args: argparse.Namespace) -> int:
    """Validate every input, simulate the cases and write the outputs into ``--out``; the exit status."""
    from heubr_gait.analysis.cases import load_cases
    from heubr_gait.analysis.robot_sets import robot_paper_cases
    from heubr_gait.io.files import OutputFolder
    from heubr_gait.simulation.mujoco import SimulationSettings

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
        from heubr_gait.viz.animation import check_animation_frames

        check_animation_frames([settings.cycles * case.params.Tc for case in cases], args.fps)
    names = [*REPORTS, *([] if args.no_figures else ["figures"]), *([] if args.no_animation else ["simulation.html"])]
    names += [] if args.robot.has_committed_urdf else [args.robot.urdf_file]
    with OutputFolder(out, PROG, names) as folder:  # locked for the run; nothing replaced until it succeeds
        return _simulate(args, cases, settings, folder)


def check_bounds(Tc: float, cycles: int, sim_step: float, replay_step: float) -> None:
    """Refuse a case whose simulation or replay would exceed the documented bounds (before any work)."""
    from heubr_gait.exceptions import TooMuchWork
    from heubr_gait.io.inputs import MAX_REPLAY_STEPS_PER_CASE, MAX_SIM_STEPS_PER_CASE, check_samples_per_cycle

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
    import dataclasses

    record = dataclasses.asdict(params)
    record.pop("dt", None)
    if record.get("Th") is None:
        record["Th"] = params.th
    return record


def _simulate(args: argparse.Namespace, cases: list, settings: Any, folder: Any) -> int:
    from heubr_gait.compiled import compile_kernels
    from heubr_gait.io.files import write_atomic
    from heubr_gait.simulation.mujoco import simulate_case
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
            import dataclasses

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
        import dataclasses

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
        write_side_by_side_html(stage / "simulation.html", runs, robot, fps=args.fps)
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
