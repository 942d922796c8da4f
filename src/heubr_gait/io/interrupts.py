"""SIGINT and SIGTERM during a run: :class:`Interrupted`, held while a step must not be cut short.

The handler that :mod:`heubr_gait.cli.common` installs calls :func:`interrupt`. While an output folder is
being set up, published or released (:func:`held`), the signal waits and is raised when the step is
done; :attr:`Interrupted.outputs_published` says whether the run's new outputs were in place by then, so
the message can say which outputs the folder holds. :data:`state` is the process's record.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived during a run (a BaseException: nothing on the way catches it by mistake).

    Attributes:
        signum: the signal's number.
        outputs_published: the run's new outputs were in place when it came (it came during the final moves,
            which were completed first, or after them).
    """

    def __init__(self, signum: int, outputs_published: bool = False) -> None:
        super().__init__(f"signal {signum}")
        self.signum = signum
        self.outputs_published = outputs_published


@dataclass
class SignalState:
    """What this process knows of the signals of its run.

    Attributes:
        holding: how many steps that a signal must not cut short are running.
        pending: the signal that came during such a step (raised when it is done).
        received: the signal the run received (reset when an output folder is entered): publish refuses to
            run after one, even if the :class:`Interrupted` it raised was swallowed on the way (raised inside
            a finaliser, for example).
        published: the run's last publish completed (reset when an output folder is entered).
    """

    holding: int = 0
    pending: int | None = None
    received: int | None = None
    published: bool = False


state = SignalState()
"""The process's signal record."""


def interrupt(signum: int) -> None:
    """What a signal handler calls: raise :class:`Interrupted`, or hold the signal until the step running is done.

    While an output folder is being set up, published (:meth:`~heubr_gait.io.files.OutputFolder.publish`) or
    released, the signal is held; it is raised when that step is done.
    """
    if state.holding:
        state.pending = signum
        return
    state.received = signum
    raise Interrupted(signum, outputs_published=state.published)


def outputs_published() -> bool:
    """Whether the last publish of this process completed (what an interrupt's message must say)."""
    return state.published


@contextlib.contextmanager
def held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM (:func:`interrupt`) until the block is done, then raise the one that came."""
    state.holding += 1
    try:
        yield
    finally:
        state.holding -= 1
        if state.holding == 0 and state.pending is not None:
            signum, state.pending = state.pending, None
            state.received = signum
            raise Interrupted(signum, outputs_published=state.published)
