"""The words every command's ``--help`` shares: its options explain themselves, the docs are named once, last.

A wheel holds no ``docs/`` folder, so no option's help sends the reader there; the epilog ends with one
sentence naming the page of the source repository that says more (:func:`more_in_docs`).
"""

from __future__ import annotations

OUT_FOLDER_RULE = (
    "created if missing; it must be new, empty or written by earlier heubr_gait runs (a folder holding other "
    "files is refused); a run writes only its own names, and a failed run keeps the previous outputs"
)
"""What ``--out DIR`` accepts, in every command that writes a folder."""


def more_in_docs(page: str = "cli.md") -> str:
    """``"More in the repository's docs/cli.md."``: the one pointer to the documentation a ``--help`` gives."""
    return f"More in the repository's docs/{page}."


def epilog(exit_status: str, page: str = "cli.md") -> str:
    """A command's epilog: its exit statuses, then :func:`more_in_docs` of ``page``."""
    return f"{exit_status} {more_in_docs(page)}"
