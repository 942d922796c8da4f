#!/usr/bin/env python3
"""Draw the HEUBR_1 sagittal model (zero configuration and a double-support stance) to docs/img/model.png."""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from heubr_gait.reports.plotting import draw_ground, draw_stick_figure, stick_points  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "img" / "model.png", help="output PNG")
    args = parser.parse_args(argv)
    fig, ax = plt.subplots(figsize=(5, 5))
    q = np.zeros(11)
    q[1] = 1.0894342  # hip height with the soles on the ground
    draw_ground(ax, -0.4, 0.5)
    draw_stick_figure(ax, q)
    pts = stick_points(q)
    labels = {
        "trunk": "hip (trunk frame)",
        "left_knee_joint": "knee",
        "left_ankle_joint": "ankle",
        "left_heel": "heel",
        "left_ball": "ball / toe joint",
        "left_tip": "tip",
    }
    for name, text in labels.items():
        x, z = pts[name]
        offset = (8, -14) if name == "left_tip" else (8, 4)
        ax.annotate(text, (x, z), xytext=offset, textcoords="offset points", fontsize=8)
        ax.plot(x, z, "ko", ms=3)
    ax.set_xlabel("x [m] (walking direction)")
    ax.set_ylabel("z [m]")
    ax.set_title("HEUBR_1 sagittal model: 9 links, 8 joints")
    ax.set_aspect("equal")
    ax.set_xlim(-0.4, 0.6)
    fig.tight_layout()
    from heubr_gait.io.files import write_figure

    write_figure(fig, args.out, dpi=110)
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
