#!/usr/bin/env python3
"""Print the table of docs/robots.md: every biped of example-robot-data, reduced or refused (and why).

For a reduced one: its mass, pitch joints and signs, sole (heel, front from the ankle, depth below it) and where
it comes from, the toe's mass, and the joint limits' source. Run: ``python scripts/reduced_robots_table.py``.
"""

from __future__ import annotations

from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.robots import robot
from heubr_gait.robots.automatic import reduce_urdf
from heubr_gait.robots.reduction import example_robot_data_dir

NAMED = {
    "talos": "talos_data/robots/talos_reduced_box.urdf",
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "romeo": "romeo_description/urdf/romeo.urdf",
    "alexander": "alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf",
    "simple_humanoid": "simple_humanoid_description/urdf/simple_humanoid.urdf",
    "human": "human_description/robots/human.urdf",
}
OTHERS = (
    "icub_description/robots/icub_reduced.urdf",
    "icub_description/robots/icub.urdf",
    "bolt_description/robots/bolt.urdf",
    "cassie_description/robots/cassie.sdf",
    "alex_description/urdf/alex_nub_hands.urdf",
)


def main() -> None:
    print(
        "| robot | file | mass [kg] | hip, knee, ankle pitch ((-): about -y, negated) "
        "| sole: heel, front, depth [m] | sole from | toe [kg] |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, source in NAMED.items():
        sag = robot(name).reduce()
        joints = ", ".join(
            sag.source_joints[f"left_{k}_joint"] + (" (-)" if sag.joint_signs.get(f"left_{k}_joint", 1) < 0 else "")
            for k in ("hip", "knee", "ankle")
        )
        heel_x, heel_z = sag.contacts["left_heel"]
        front = sag.contacts["left_ball"][0] + sag.contacts["left_tip"][0]
        print(
            f"| {name} | `{source}` | {sag.total_mass:.6g} | {joints} | {heel_x:.4f}, {front:.4f}, {-heel_z:.4f} | "
            f"{sag.sole_source} | {sag.links['left_toe'].mass:.4g} |"
        )
    print()
    print("| file | refused: the reduction's message |")
    print("|---|---|")
    for source in OTHERS:
        try:
            reduce_urdf(example_robot_data_dir() / source)
            print(f"| `{source}` | (reduced) |")
        except HeubrGaitError as e:
            print(f"| `{source}` | {e} |")


if __name__ == "__main__":
    main()
