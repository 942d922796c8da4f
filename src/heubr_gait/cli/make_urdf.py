"""``heubr-make-urdf``: write a robot's planar URDF.

HEUBR_1's comes from :mod:`heubr_gait.robots.params`, the others' from their reduction.

``--out FILE`` names a regular file (replaced atomically) or a new path; a
folder, a device, a FIFO, a link or an empty path is refused in one line. With
no ``--out`` the file goes to the package's ``src/heubr_gait/data/robots/`` (the repository's
``robots/`` links to it), which only a source checkout has: an installed package needs ``--out``.

Exit status: 0 written; 1 the file could not be written (a full disk, ...); 2 bad command line, robot,
toe split or output path.
"""

from __future__ import annotations

import argparse
import os
import stat
import sys
from collections.abc import Sequence
from pathlib import Path

from heubr_gait.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_OK,
    OneLineParser,
    _signals,
    add_robot_arguments,
    add_standard_arguments,
    fail,
    interrupted_line,
    robot_from_args,
)
from heubr_gait.cli.helptext import epilog
from heubr_gait.exceptions import HeubrGaitError, InvalidParameter, OutputError
from heubr_gait.io.files import Interrupted, write_atomic
from heubr_gait.io.interrupts import held, state
from heubr_gait.robots.base import Robot

PROG = "heubr-make-urdf"


def source_checkout() -> Path | None:
    """The repository holding this package's source (``src/heubr_gait``, ``pyproject.toml``, ``robots/``), if any."""
    package = Path(__file__).resolve().parents[1]
    root = package.parents[1]
    if package.parent.name == "src" and (root / "pyproject.toml").is_file() and (root / "robots").is_dir():
        return root
    return None


def build_parser() -> argparse.ArgumentParser:
    """The ``heubr-make-urdf`` command line (options, help, exit status)."""
    parser = OneLineParser(
        prog=PROG,
        description="Write a robot's planar URDF: HEUBR_1's from heubr_gait.robots.params, the others' (or --urdf "
        "FILE's) from their reduction (with the toe split of the options below).",
        epilog=epilog(
            "Exit status: 0 written, 1 the file could not be written, 2 bad command line, robot, toe split or "
            "output path."
        ),
    )
    add_robot_arguments(parser)
    parser.add_argument(
        "--out",
        metavar="FILE",
        default=None,
        help="output URDF file: a new path or a regular file, replaced atomically (default, in a source checkout "
        "only: the package's src/heubr_gait/data/robots/<robot>_sagittal.urdf, which robots/<robot>_sagittal.urdf "
        "links to; required with --urdf or a toe option, which make a URDF other than the committed one)",
    )
    add_standard_arguments(parser, "print nothing (the path written is printed otherwise)")
    return parser


def output_path(robot: Robot, text: str | None) -> Path:
    """Where to write: ``--out`` if it is a regular file or a new path, else the checkout's committed URDF.

    The committed URDF is the package's copy (``src/heubr_gait/data/robots/``, which a wheel carries); the
    checkout's ``robots/<file>`` is a relative symbolic link to it, so it is never written itself.

    Raises:
        OutputError: an empty path, or something other than a regular file at it, or a folder missing above it.
        InvalidParameter: no ``--out`` with a custom toe split, or outside a source checkout.
    """
    if text is None:
        if not robot.has_committed_urdf:
            raise InvalidParameter(
                "--out",
                None,
                "a robot of --urdf or a toe split other than the default would overwrite a committed URDF",
                fix="give --out FILE",
            )
        root = source_checkout()
        if root is None:
            raise InvalidParameter(
                "--out", None, "the default, the package's data/robots/ folder, exists only in a source checkout",
                fix="give --out FILE",
            )
        return root / "src" / "heubr_gait" / "data" / robot.urdf_relative_path  # robots/<file> links to it
    if not text.strip():
        raise OutputError(text, "is empty; name a file, for example --out robot.urdf")
    path = Path(text)
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        st = None
    except OSError as e:
        raise OutputError(text, f"cannot be examined ({e.strerror or e}); name another file") from e
    if st is not None and not stat.S_ISREG(st.st_mode):
        kind = (
            "a folder"
            if stat.S_ISDIR(st.st_mode)
            else "a symbolic link"
            if stat.S_ISLNK(st.st_mode)
            else "a FIFO"
            if stat.S_ISFIFO(st.st_mode)
            else "a device"
            if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
            else "not a regular file"
        )
        raise OutputError(text, f"is {kind}; name a regular file or a new path (only regular files are written)")
    if not path.parent.is_dir():
        raise OutputError(text, f"its folder {str(path.parent)!r} does not exist; create it first")
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heubr-make-urdf``: write the robot's URDF, print its path; the exit status."""
    args = build_parser().parse_args(argv)
    state.received, state.published = None, False
    try:
        with _signals():
            r = robot_from_args(args)
            path = output_path(r, args.out)
            text = r.urdf_text()
            with held():  # a signal waits until the file is written
                write_atomic(path, text)
                state.published = True
    except Interrupted as e:
        print(interrupted_line(PROG, e.outputs_published or state.published), file=sys.stderr)
        return 128 + e.signum
    except HeubrGaitError as e:
        return fail(PROG, EXIT_BAD_INPUT, str(e))
    except OSError as e:
        return fail(PROG, EXIT_FAILED, f"cannot write {str(e.filename or args.out)!r}: {e.strerror or e}")
    if not args.quiet:
        print(path)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
