"""heubr-simulate's reports: simulation.md, the figures of each MuJoCo walk and the side-by-side meshcat page.

They read the runs and the report dict that :mod:`heubr_gait.cli.simulate` assembles from
:mod:`heubr_gait.simulation` (``docs/outputs.md``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.gaits import in_words, toe_driven_letters, toe_locked_letters
from heubr_gait.io.files import make_folder, write_atomic, write_figure
from heubr_gait.robots.params import JOINT_NAMES

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot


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
    # at call time: keeps matplotlib out of the start-up of heubr-simulate
    from matplotlib.figure import Figure


    make_folder(folder)
    paths = []
    for run in runs:
        fig = Figure(figsize=(9, 8), dpi=100)
        plot_case(run, fig)
        fig.tight_layout()
        paths.append(write_figure(fig, folder / f"{run.name}_mujoco.png"))
    return paths


# ---------------------------------------------------------------- meshcat page
def write_side_by_side_html(robot: Robot, path: Path, runs: Sequence[Any], fps: float = 30.0) -> Path:
    """One offline page: planned robot (translucent grey) and simulated robot, same place, case after case."""
    # at call time: keeps reports.animation out of the start-up of heubr-simulate
    from heubr_gait.reports.animation import (
        find_remote_fetches,
        meshcat_viewer,
    )

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        # at call time: keeps meshcat out of the start-up of heubr-simulate
        import meshcat.animation

        # at call time: keeps pinocchio.visualize out of the start-up of heubr-simulate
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
        f"the start of each contact phase (every declared discontinuity is one), locked toes "
        f"({', '.join(toe_locked_letters())}) as joint "
        "constraints, no constraint stabilisation. **MuJoCo**: the URDF with a planar base, contact spheres at "
        "heel, ball and tip found by the engine, friction as in the plan, feedforward (plan torques) plus a "
        "joint PD, joint position and effort limits of the URDF in force.\n"
    )
    s = report["settings"]
    out.append(
        f"Replay step {s['replay_step_s']:g} s. MuJoCo step {s['sim_step_s']:g} s, {s['cycles']} cycles, "
        f"PD kp = {s['kp']:g} N m/rad, kd = {s['kd']:g} N m s/rad on hip, knee and ankle "
        f"(toe joints of gait {in_words(toe_driven_letters())}: {s['toe_gain_scale']:g} times these), "
        f"friction {s['friction']:g}. "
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
