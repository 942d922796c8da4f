"""Pieces shared by the command-line tools: the parser, exit codes, error mapping, signals, progress lines.

What comes from outside is validated in :mod:`heubr_gait.inputs.validation` (numbers, case
files, bounds); outputs go through :mod:`heubr_gait.io.files` (atomic writes, the
output folder's ownership, lock and publishing).

Exit status of every command: 0 done; 1 the run failed for an outside reason (a
full disk, a killed worker process); 2 bad command line, parameters or output
folder; 3 a case cannot be walked; 130 (Ctrl-C) and 143 (SIGTERM) interrupted.
Whatever the status, the previous outputs are kept unless the run succeeded.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import BrokenExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

from heubr_gait.cli.startup import record_exit
from heubr_gait.compiled.cache import private_temp_folder, writable
from heubr_gait.dynamics.distributions import (
    DEFAULT_FORCE_DISTRIBUTION,
    DEFAULT_TRANSITION_S,
    FORCE_DISTRIBUTIONS,
    force_distribution,
)
from heubr_gait.dynamics.distributions.smooth import MAX_TRANSITION_S
from heubr_gait.exceptions import CaseCannotWalk, HeubrGaitError, InvalidParameter, PlanningFailure
from heubr_gait.inputs.validation import finite_float, float_in_range, int_in_range, nonnegative_float, positive_float
from heubr_gait.io.files import Interrupted, interrupt, outputs_published, published_path
from heubr_gait.io.interrupts import state
from heubr_gait.robots import DEFAULT_ROBOT, register, robot, robot_names
from heubr_gait.robots.base import Robot, private_urdf_folder
from heubr_gait.robots.toe import DEFAULT_BALL_FRACTION, DEFAULT_TOE_RANGE_RAD, ToeSplit
from heubr_gait.version import __version__

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_CANNOT_WALK = 0, 1, 2, 3

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_CANNOT_WALK",
    "EXIT_FAILED",
    "EXIT_OK",
    "Interrupted",
    "OneLineParser",
    "Progress",
    "add_standard_arguments",
    "exit_code",
    "fail",
    "for_case",
    "int_in_range",
    "nonnegative_float",
    "out_folder",
    "positive_float",
    "run_main",
    "stderr_line",
    "version",
]


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (exit 2), like every other bad input."""

    def error(self, message: str) -> NoReturn:
        """Exit 2 with ``message`` on one line of stderr."""
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {' '.join(message.split())} (see --help)\n")


def stderr_line(text: str) -> bool:
    """Print ``text`` on stderr; False once stderr is a closed pipe (``| head -3``), from then on the null device.

    The run goes on and writes its outputs: a reader that stops reading the progress lines is no failure.
    """
    try:
        print(text, file=sys.stderr, flush=True)
        return True
    except (BrokenPipeError, ValueError):  # ValueError: sys.stderr closed
        try:
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, sys.stderr.fileno())  # also for the text left in the buffer and for child processes
            os.close(null)
        except (OSError, ValueError):
            sys.stderr = open(os.devnull, "w")  # noqa: SIM115 (the process's stderr from now on)
        return False


class Progress:
    """Progress lines on stderr, ``[elapsed s] message``; silent when ``quiet``."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.start = time.perf_counter()

    def __call__(self, message: str) -> None:
        """Print ``message`` after the elapsed time [s], unless quiet (or stderr a closed pipe: then quiet)."""
        if not self.quiet:
            self.quiet = not stderr_line(f"[{self.elapsed_s:6.1f} s] {message}")

    @property
    def elapsed_s(self) -> float:
        """Seconds since the start [s]."""
        return time.perf_counter() - self.start


def version() -> str:
    """The package's version (:data:`heubr_gait.version.__version__`: the installed distribution's)."""
    return __version__


def add_standard_arguments(parser: argparse.ArgumentParser, quiet: str = "no progress lines on stderr") -> None:
    """``--version`` (``heubr_gait X.Y.Z``) and ``-q/--quiet``, the same on every command."""
    parser.add_argument("--version", action="version", version=f"heubr_gait {version()}")
    parser.add_argument("-q", "--quiet", action="store_true", help=quiet)


def out_folder(text: str) -> Path:
    """``--out DIR``: a non-empty path (an empty one would be the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} is not a folder name; name one, for example --out out")
    return Path(text)


def fail(prog: str, code: int, message: str) -> int:
    """Print the error as one line on stderr (whitespace runs collapsed) and return the exit code."""
    stderr_line(f"{prog}: error: {' '.join(message.split())}")
    return code


def exit_code(error: HeubrGaitError) -> int:
    """The exit status of an error: 3 for a planning failure (the case cannot be walked), else 2 (bad input)."""
    return EXIT_CANNOT_WALK if isinstance(error, PlanningFailure) else EXIT_BAD_INPUT


_NUMBA_FOLDER = os.sep + "numba" + os.sep
_RETRY_S = 0.01
"""A signal that lands in numba's Python code is sent again after this long [s] (it must not be raised there)."""


def _inside_numba(frame: Any) -> bool:
    """Whether the signal came while numba's Python code runs for a compiled kernel (called back from it).

    An exception raised there is lost by the kernel that called it: the call then fails with a
    ``SystemError`` ("returned a result with an exception set") instead of the interrupt. numba's
    compiler, which a first call runs from the dispatcher (``numba/core/dispatcher.py``), passes an
    exception on: a signal there is raised at once (a cold compile takes seconds).
    """
    outermost = None
    while frame is not None:
        if _NUMBA_FOLDER in frame.f_code.co_filename:
            outermost = frame.f_code.co_filename
        frame = frame.f_back
    return outermost is not None and not outermost.endswith(os.path.join("numba", "core", "dispatcher.py"))


def _later(signum: int) -> None:
    """Send ``signum`` to this process again in :data:`_RETRY_S` seconds (from a timer thread)."""
    timer = threading.Timer(_RETRY_S, os.kill, (os.getpid(), signum))
    timer.daemon = True
    timer.start()


def _lost_interrupt(error: BaseException) -> Interrupted | None:
    """The :class:`Interrupted` a ``SystemError`` ("returned a result with an exception set") was caused by."""
    seen: BaseException | None = error
    for _ in range(20):
        if seen is None or isinstance(seen, Interrupted):
            return seen
        seen = seen.__cause__ or seen.__context__
    return None


def interrupted_line(prog: str, published: bool) -> str:
    """The one line of an interrupted run: true to what the output folder holds."""
    if published:
        return f"{prog}: interrupted; the new outputs are complete"
    return f"{prog}: interrupted; previous outputs kept"


@contextmanager
def _signals() -> Iterator[None]:
    """Turn SIGINT and SIGTERM into :class:`Interrupted` for the run, so that its clean-up runs.

    A worker process forked during the run inherits the handler: there SIGINT
    (a Ctrl-C reaches the whole process group) is ignored and SIGTERM ends the
    worker at once; the run itself ends its workers before it unwinds. A signal
    that lands inside numba's Python code (called from a compiled kernel) is not
    raised there but sent again a moment later, so the kernel returns first.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    main_pid = os.getpid()

    def handler(signum: int, frame: Any) -> None:
        if os.getpid() != main_pid:
            if signum == signal.SIGTERM:
                os._exit(128 + signum)
            return
        if _inside_numba(frame):
            _later(signum)
            return
        # at call time: keeps multiprocessing out of the start-up of heubr-compare-gaits (and every command)
        import multiprocessing

        for child in multiprocessing.active_children():
            child.terminate()
        interrupt(signum)

    def unraisable(info: Any) -> None:
        # The Interrupted raised in a finaliser is lost, not printed: the signal is recorded and the run's
        # publish refuses after it (heubr_gait.io.files.interrupt), so it still ends in one line.
        if not isinstance(info.exc_value, Interrupted):
            previous_hook(info)

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    previous_hook, sys.unraisablehook = sys.unraisablehook, unraisable
    try:
        yield
    finally:
        sys.unraisablehook = previous_hook
        for s, h in previous.items():
            signal.signal(s, h)


def _matplotlib_config_folder() -> None:
    """Give matplotlib a private temporary folder (``MPLCONFIGDIR``) when its own is not writable.

    matplotlib would otherwise make one itself and warn in several lines on every run (a read-only HOME);
    numba's cache fallback already says in one line that the home folder cannot be written.
    """
    if os.environ.get("MPLCONFIGDIR"):
        return

    home = Path(os.environ.get("HOME") or Path.home())
    config = Path(os.environ.get("XDG_CONFIG_HOME") or home / ".config") / "matplotlib"
    cache = Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache") / "matplotlib"
    if writable(config) and writable(cache):
        return
    folder = private_temp_folder("heubr_gait-matplotlib")
    if folder is not None:
        os.environ["MPLCONFIGDIR"] = str(folder)


def run_main(prog: str, run: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    """Call ``run(args)`` and turn our errors (and the operating system's) into one line and an exit status.

    The status is recorded (:func:`heubr_gait.cli.startup.record_exit`): a command's process ends with it
    before the interpreter's teardown, so a signal after the run still gets its one line.
    """
    return record_exit(_run_main(prog, run, args))


def _run_main(prog: str, run: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    state.received, state.published = None, False
    try:
        _matplotlib_config_folder()
        with _signals():
            return run(args)
    except Interrupted as e:  # the line says whether the new outputs are in place (it came during or after the moves)
        print(interrupted_line(prog, e.outputs_published or outputs_published()), file=sys.stderr)
        return 128 + e.signum
    except KeyboardInterrupt:
        print(interrupted_line(prog, outputs_published()), file=sys.stderr)
        return 128 + signal.SIGINT
    except SystemError as e:
        lost = _lost_interrupt(e)  # a signal raised inside Python code that compiled code called
        if lost is None:
            raise
        print(interrupted_line(prog, lost.outputs_published or outputs_published()), file=sys.stderr)
        return 128 + lost.signum
    except HeubrGaitError as e:
        return fail(prog, exit_code(e), str(e))
    except BrokenExecutor:
        reason = "a worker process died (killed, or out of memory); previous outputs kept; run again"
        return fail(prog, EXIT_FAILED, reason)
    except OSError as e:  # a full disk, a folder made read-only during the run, ...
        where = f"cannot write {published_path(e.filename)!r}: " if e.filename else ""
        return fail(prog, EXIT_FAILED, f"{where}{e.strerror or e}; previous outputs kept")


@contextmanager
def for_case(name: str) -> Iterator[None]:
    """Name the case in the errors raised inside: bad parameters stay bad input, planning failures cannot walk."""
    try:
        yield
    except InvalidParameter as e:
        raise e.at(f"case {name}") from e
    except CaseCannotWalk:
        raise
    except PlanningFailure as e:
        raise CaseCannotWalk(name, str(e)) from e


def add_force_split_arguments(parser: argparse.ArgumentParser, transition: bool = True) -> None:
    """Add ``--force-split {min-torque,smooth}`` and (if ``transition``) ``--transition-s S``.

    ``--transition-s``: the smooth split's transition time [s].
    """
    parser.add_argument(
        "--force-split",
        choices=sorted(FORCE_DISTRIBUTIONS),
        default=DEFAULT_FORCE_DISTRIBUTION,
        help="how the ground reaction is split between the contact points: 'min-torque' (least squared driving "
        "torques; load stays on a contact until it lifts off) or 'smooth' (the same QP with contact transitions: "
        "normal forces ramp to zero before lift-off and from zero after touchdown); "
        f"default {DEFAULT_FORCE_DISTRIBUTION}",
    )
    if not transition:
        return
    parser.add_argument(
        "--transition-s",
        type=float_in_range(0.0, MAX_TRANSITION_S, "s", lower_open=True),
        default=None,
        metavar="S",
        help=f"transition time of the smooth split [s], in (0, {MAX_TRANSITION_S:g}] "
        f"(default {DEFAULT_TRANSITION_S:g}); only with --force-split smooth",
    )


def force_split_from_args(args: argparse.Namespace):
    """The :class:`~heubr_gait.dynamics.distributions.ForceDistribution` the command line asks for.

    Raises:
        InvalidParameter: ``--transition-s`` with a split that has no transition.
    """
    if args.transition_s is not None:
        if args.force_split != "smooth":
            raise InvalidParameter(
                "--transition-s",
                args.transition_s,
                f"only the smooth split has one, not {args.force_split!r}",
                fix="add --force-split smooth or drop --transition-s",
            )
        return force_distribution("smooth", transition_s=args.transition_s)
    return force_distribution(args.force_split)


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--robot NAME``, ``--urdf FILE``, ``--robot-spec FILE`` and the toe split (robots without a toe).

    The toe split: ``--ball-fraction``, ``--toe-mass-fraction``, ``--toe-range``, ``--toe-velocity``,
    ``--toe-effort``.
    """
    parser.add_argument(
        "--robot",
        default=DEFAULT_ROBOT,
        help=f"the robot whose planar sagittal model walks: {', '.join(robot_names())} (default {DEFAULT_ROBOT})",
    )
    parser.add_argument(
        "--urdf",
        metavar="FILE",
        default=None,
        help="a biped's 3D URDF, reduced automatically to the sagittal toe-joint model instead of --robot (hip, "
        "knee and ankle pitch joints found by their axes, every other joint locked); its planar URDF is written "
        "into the output folder",
    )
    parser.add_argument(
        "--robot-spec",
        metavar="FILE",
        default=None,
        help="with --urdf: a TOML file giving what the URDF does not say (joint names, foot body, sole, toe split)",
    )
    toe = parser.add_argument_group(
        "toe split (talos, g1: robots without a toe of their own)",
        "Where the sole is split into foot and toe, what the toe weighs and what its joint may do. Any of these "
        "makes a planar URDF other than the committed one; it is written into the output folder.",
    )
    toe.add_argument(
        "--ball-fraction",
        type=finite_float,
        metavar="F",
        help=f"the ball point's distance from the heel over the sole length, in (0, 1) "
        f"(default {DEFAULT_BALL_FRACTION:.4f}, HEUBR_1's ratio)",
    )
    toe.add_argument(
        "--toe-mass-fraction",
        type=finite_float,
        metavar="F",
        help="the toe's share of the foot's mass, in (0, 1) (default: its share of the sole length, a sole of "
        "uniform density)",
    )
    toe.add_argument(
        "--toe-range",
        type=finite_float,
        metavar="RAD",
        help=f"toe position limit [rad]: the range is +-RAD (default {DEFAULT_TOE_RANGE_RAD:g})",
    )
    toe.add_argument(
        "--toe-velocity", type=finite_float, metavar="RAD_S", help="toe velocity limit [rad/s] (default: the ankle's)"
    )
    toe.add_argument(
        "--toe-effort", type=finite_float, metavar="NM", help="toe effort limit [N m] (default: half the ankle's)"
    )


def robot_in_folder(robot: Robot, folder: Path | None = None) -> Robot:
    """``robot`` with its planar URDF written into ``folder`` if it has no committed one, registered by name.

    A robot of ``--urdf`` or a toe option: its planar URDF goes into the run's output (staging) folder, or,
    without ``folder``, into a private temporary folder of the process (removed at exit); it is registered
    (:func:`heubr_gait.robots.register`) so that the worker processes forked for the run rebuild it by name.
    """
    if robot.has_committed_urdf:
        return robot
    return register(robot.with_urdf_in(folder if folder is not None else private_urdf_folder()))


def robot_from_args(args: argparse.Namespace):
    """The :class:`~heubr_gait.robots.Robot` of ``--robot`` (or ``--urdf``, ``--robot-spec``) and the toe options.

    Raises:
        UnknownRobot: an unknown ``--robot``.
        InvalidParameter: a toe option out of range, for HEUBR_1, or a toe mass rule leaving a non-positive mass;
            ``--robot-spec`` without ``--urdf``, ``--urdf`` with another ``--robot`` than the default.
        ReductionError: the foot without its toe would not be a physical body; ``--urdf`` is not this model.
        ModelLoadError: ``--urdf`` or ``--robot-spec`` cannot be read.
    """
    given = {
        "ball_fraction": args.ball_fraction,
        "toe_mass_fraction": args.toe_mass_fraction,
        "toe_range_rad": args.toe_range,
        "toe_velocity_radps": args.toe_velocity,
        "toe_effort_nm": args.toe_effort,
    }
    urdf, spec = getattr(args, "urdf", None), getattr(args, "robot_spec", None)
    if spec is not None and urdf is None:
        raise InvalidParameter("--robot-spec", spec, "applies to a robot of --urdf only", fix="add --urdf FILE")
    if urdf is not None and args.robot != DEFAULT_ROBOT:
        raise InvalidParameter("--urdf", urdf, f"is another robot than --robot {args.robot}", fix="give one of them")
    if all(v is None for v in given.values()):
        return robot(urdf=urdf, spec=spec) if urdf is not None else robot(args.robot)
    options = ("--ball-fraction", "--toe-mass-fraction", "--toe-range", "--toe-velocity", "--toe-effort")
    flags = dict(zip(given, options, strict=True))
    try:
        toe = ToeSplit(
            ball_fraction=DEFAULT_BALL_FRACTION if args.ball_fraction is None else args.ball_fraction,
            toe_mass_fraction=args.toe_mass_fraction,
            toe_range_rad=DEFAULT_TOE_RANGE_RAD if args.toe_range is None else args.toe_range,
            toe_velocity_radps=args.toe_velocity,
            toe_effort_nm=args.toe_effort,
        )
    except InvalidParameter as e:  # name the option the user typed, not the field
        raise InvalidParameter(flags.get(e.field, e.field), e.value, e.bound, e.where, e.fix) from None
    return robot(urdf=urdf, spec=spec, toe=toe) if urdf is not None else robot(args.robot, toe)
