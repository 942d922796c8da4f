"""A command's first moment: until its run installs its own handling, SIGINT and SIGTERM end it in one line.

Imported first by ``heubr_gait/__init__.py``, before numpy, Pinocchio and the compiled kernels load (a
second or more). When the process is one of the package's commands (its console script, ``python -m
heubr_gait.cli.<tool>`` or the ``scripts/`` wrapper of one), a signal that comes while those load (or after
the run, before the process exits) prints ``<command>: interrupted; previous outputs kept`` (or "the new
outputs are complete" once a run published them) and exits 130 (SIGINT) or 143 (SIGTERM), instead of a
``KeyboardInterrupt`` traceback. Nothing is held then: the output folder is taken only inside the run, whose
handler (:func:`heubr_gait.cli.common.run_main`) replaces this one. A library import changes nothing. Before
this module runs the interpreter is still starting up (``site``, the console script's own first line): a signal
then is Python's to handle.
"""

from __future__ import annotations

import atexit
import os
import signal
import sys
from typing import Any

COMMANDS = {
    "heubr-compare-gaits": "heubr-compare-gaits",
    "heubr-simulate": "heubr-simulate",
    "heubr-envelope": "heubr-envelope",
    "heubr-make-urdf": "heubr-make-urdf",
    "heubr_gait.cli.compare": "heubr-compare-gaits",
    "heubr_gait.cli.simulate": "heubr-simulate",
    "heubr_gait.cli.envelope": "heubr-envelope",
    "heubr_gait.cli.robots": "compare_robots",
    "heubr_gait.cli.make_urdf": "heubr-make-urdf",
    "compare_gaits.py": "heubr-compare-gaits",
    "simulate.py": "heubr-simulate",
    "envelope.py": "heubr-envelope",
    "compare_robots.py": "compare_robots",
    "make_urdf.py": "heubr-make-urdf",
    "cost_frontier.py": "cost_frontier",
    "sample_parameter_sets.py": "sample_parameter_sets.py",
    "update_frontier_archive.py": "update_frontier_archive.py",
}
"""How a command is started (console script, ``-m`` module, ``scripts/`` file) -> the name its messages use."""


def command_name(argv: list[str] | None = None, orig_argv: list[str] | None = None) -> str | None:
    """The package's command this process runs, or None (a library use, a test runner)."""
    argv = sys.argv if argv is None else argv
    orig = list(getattr(sys, "orig_argv", [])) if orig_argv is None else orig_argv
    for i, word in enumerate(orig[:-1]):
        if word == "-m":
            return COMMANDS.get(orig[i + 1]) if orig[i + 1].startswith("heubr_gait.cli.") else None
    first = argv[0] if argv else ""
    base = os.path.basename(first)
    if base.startswith("heubr-"):
        return COMMANDS.get(base)
    folder = os.path.dirname(os.path.abspath(first))
    checkout = os.path.join(os.path.dirname(folder), "src", "heubr_gait", "__init__.py")
    if base.endswith(".py") and os.path.basename(folder) == "scripts" and os.path.isfile(checkout):
        return COMMANDS.get(base)  # a scripts/ wrapper of a source checkout
    return None


def _published() -> bool:
    interrupts = sys.modules.get("heubr_gait.io.interrupts")  # None, or still loading when the signal came:
    state = getattr(interrupts, "state", None)  # then it has no state yet, and nothing was published
    return bool(getattr(state, "published", False))


def _handler(prog: str) -> Any:
    def handler(signum: int, frame: Any) -> None:
        what = "the new outputs are complete" if _published() else "previous outputs kept"
        os.write(2, f"{prog}: interrupted; {what}\n".encode())
        os._exit(128 + signum)

    return handler


def guard(prog: str | None) -> bool:
    """Install the one-line exit for SIGINT and SIGTERM if ``prog`` is a command and nothing else handles them."""
    if prog is None:
        return False
    handler = _handler(prog)
    installed = False
    for signum, default in ((signal.SIGINT, signal.default_int_handler), (signal.SIGTERM, signal.SIG_DFL)):
        try:
            if signal.getsignal(signum) is default:
                signal.signal(signum, handler)
                installed = True
        except ValueError:  # not the main thread: leave it
            return False
    if installed:
        atexit.register(_end_before_teardown)  # registered first, so it runs last of the exit hooks
    return installed


_exit_status: list[int] = []
"""The exit status the command's run returned (:func:`record_exit`), once it has."""


def record_exit(status: int) -> int:
    """Note ``status``, the status the command's run returns (the process ends with it); returns it."""
    _exit_status[:] = [status]
    return status


def _end_before_teardown() -> None:
    """End a command's process once every other exit hook has run, before the interpreter tears itself down.

    Python restores the default signal handlers while it finalizes: a Ctrl-C then would kill the process
    without a word (exit -2) after the outputs were published. Ending here with the recorded status leaves no
    such moment: until ``os._exit`` the one-line handler is in place. A run that recorded no status (an
    argparse error, a traceback) ends the usual way.
    """
    if not _exit_status:
        return
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing more to say
            pass
    os._exit(_exit_status[0])


guard(command_name())
