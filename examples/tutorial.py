"""The tutorial of docs/tutorial.md as one script: a gait C of your own, checked, made feasible, compared.

Run it from any folder (it writes into ``tutorial_out/`` there, or the folder given)::

    python examples/tutorial.py [OUT_DIR]

It plans gait C at a step and cycle time of our choosing, checks the motion against HEUBR_1's joint
limits, searches the free parameters for a cycle within every limit, compares that cycle with gait A at
the same step and cycle time, plots the knee torques to a PNG file and writes the offline animation page.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # draw to files, no window
import matplotlib.pyplot as plt  # noqa: E402

import heubr_gait as hg  # noqa: E402

D, TC = 0.45, 1.6  # our step [m] and cycle time [s]


def main(out: Path) -> int:
    """Run the tutorial's steps, writing its figures into the folder ``out``; 0 when done."""
    out.mkdir(parents=True, exist_ok=True)

    # 1. Plan a gait C of our own: gait C's defaults with our step, cycle time and a 10 ms step.
    mine = hg.gait_parameters("C", {"D": D, "Tc": TC, "dt": 0.01})
    first = hg.run_case(hg.Case("my_C", "C", mine))  # plan_cycle + cycle_dynamics
    print(f"1. my_C: stable {first.dynamics.stable}, least ZMP margin {1000 * first.dynamics.min_margin_m:.1f} mm")

    # 2. Check it against the limits every gait must respect (the URDF's joint limits, 10 mm ZMP margin).
    limits = hg.limits_from_urdf()
    check = hg.check_case_result(first, limits)
    worst = ", ".join(f"{name} {ratio:.2f}" for name, ratio in check.worst(3))
    print(f"2. within the limits: {check.feasible}; binding: {check.binding}; most used: {worst}")

    # 3. Search gait C's free parameters at the same D and Tc for a cycle within every limit.
    found = hg.search_feasible("C", D, TC, limits)
    if not found.feasible:
        print(f"3. no feasible gait C found at D = {D} m, Tc = {TC} s (binding: {found.binding})", file=sys.stderr)
        return 1
    c = hg.run_case(hg.Case("C_feasible", "C", found.params))  # found.params: a GaitParameters at 1 ms
    assert hg.check_case_result(c, limits).feasible
    p = found.params
    print(f"3. feasible gait C: H = {p.H:.3f} m, beta = {p.beta:.3f}, gamma = {p.gamma:.3f} rad, "
          f"least ZMP margin {1000 * c.dynamics.min_margin_m:.1f} mm ({found.evaluations} candidates)")

    # 4. Gait A (flat feet, no toe motion) at the same step and cycle time, searched the same way.
    found_a = hg.search_feasible("A", D, TC, limits)
    a = hg.run_case(hg.Case("A_feasible", "A", found_a.params))
    print(f"4. gait A feasible: {found_a.feasible}")
    for quantity, kind, unit in (("torque", "knee", "N m"), ("angle", "ankle", "rad"), ("velocity", "ankle", "rad/s")):
        pa, pc = a.peak_of_kind(quantity, kind), c.peak_of_kind(quantity, kind)
        print(f"   peak {kind} {quantity}: A {pa:.3f} {unit}, C {pc:.3f} {unit} ({100 * (pc / pa - 1):+.1f} %)")

    # 5. Plot the knee torques of both gaits over the cycle.
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for ax, joint in zip(axes, ("left_knee_joint", "right_knee_joint"), strict=True):
        j = hg.JOINT_NAMES.index(joint)
        for result in (a, c):
            ax.plot(result.cycle.t, result.dynamics.tau[:, j], label=result.case.name)
        ax.set_ylabel(f"{joint} [N m]")
        ax.legend()
    axes[-1].set_xlabel("t [s]")
    fig.savefig(out / "knee_torque.png", dpi=100)
    plt.close(fig)
    print(f"5. {out / 'knee_torque.png'}")

    # 6. The animation page: both cycles in turn, opens from disk in a browser (no server, no network).
    tracks = [
        hg.AnimationTrack(
            r.case.name, r.cycle.t, r.cycle.q, r.dynamics.zmp_x, r.dynamics.support_min_x, r.dynamics.support_max_x
        )
        for r in (a, c)
    ]
    page = hg.write_animation_html(out / "animation.html", tracks)
    print(f"6. {page}")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "tutorial_out")))
