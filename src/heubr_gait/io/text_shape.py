"""How deeply an input text nests and how long its keys are, counted on the text before a parser runs.

A TOML or JSON parser's time and memory may grow with the square of the nesting depth (a dotted key
``a.a.a... = 1`` of thousands of parts), so a file's size alone does not bound the work of reading it.
:func:`check_text_shape` counts the depth on the tokens of the text (strings and comments skipped) and
refuses more than :data:`MAX_NESTING_DEPTH` levels or a key longer than :data:`MAX_KEY_CHARS` characters.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

MAX_NESTING_DEPTH = 32
"""Most levels of tables, arrays and dotted keys in a case, limit or envelope file (counted on the text)."""
MAX_KEY_CHARS = 256
"""Longest key in a case, limit or envelope file [characters]."""


_TOML_TOKEN = re.compile(
    r'"""(?:\\.|[^\\])*?"{3,5}'  # multi-line basic string
    r"|'''.*?'{3,5}"  # multi-line literal string
    r'|"(?:[^"\\\n]|\\.)*"'  # basic string
    r"|'[^'\n]*'"  # literal string
    r"|#[^\n]*"  # comment
    r"|[A-Za-z0-9_\-]+"  # a bare key, or a number, date or word in a value
    r"|[\[\]{},=.\n]",
    re.S,
)
_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}:,]')


def _too_deep(depth: int) -> str:
    return (
        f"nested too deeply: {depth} levels of tables, arrays or dotted keys, more than the bound "
        f"{MAX_NESTING_DEPTH}; flatten the nesting"
    )


def _key_chars(token: str) -> int:
    return len(token) - 2 if token[0] in "\"'" else len(token)


def _too_long(token: str) -> str | None:
    n = _key_chars(token)
    if n <= MAX_KEY_CHARS:
        return None
    return f"has a key of {n} characters, more than the bound {MAX_KEY_CHARS}; shorten it"


@dataclass
class _TomlScan:
    """The state of :func:`_toml_shape` between two tokens of a TOML text."""

    deepest: int = 1
    header: int = 0  # tables below the root of the current [header]
    in_header: bool = False
    key_mode: bool = True  # reading a key (before '=') rather than a value
    dots: int = 0  # dots of the key or header being read
    level: int = 1  # tables around the key being read
    # the open inline tables and arrays, each with the level outside it
    stack: list[tuple[str, int]] = field(default_factory=list)

    def new_line(self) -> None:
        if not self.stack:
            self.key_mode, self.dots, self.level = True, 0, 1 + self.header

    def header_token(self, tok: str) -> str | None:
        c = tok[0]
        if c == "]":
            self.in_header, self.header = False, self.dots + 1
            self.key_mode, self.dots, self.level = True, 0, 1 + self.header
        elif c == ".":
            self.dots += 1
            self.deepest = max(self.deepest, self.dots + 2)
        elif c != "[":
            return _too_long(tok)
        return None

    def key_token(self, tok: str) -> str | None:
        c = tok[0]
        if c == "[" and not self.stack:
            self.in_header, self.dots = True, 0
        elif c == ".":
            self.dots += 1
            self.deepest = max(self.deepest, self.level + self.dots)
        elif c == "=":
            self.key_mode, self.level, self.dots = False, self.level + self.dots, 0
        elif c == "}" and self.stack:  # an empty inline table
            self.level = self.stack.pop()[1]
            self.key_mode = False
        elif c not in ",]{[":
            return _too_long(tok)
        return None

    def value_token(self, tok: str) -> None:
        c = tok[0]
        if c in "[{":
            self.stack.append((c, self.level))
            self.level += 1
            self.deepest = max(self.deepest, self.level)
            self.key_mode, self.dots = c == "{", 0
        elif c in "]}" and self.stack:
            self.level = self.stack.pop()[1]
        elif c == "," and self.stack and self.stack[-1][0] == "{":
            self.key_mode, self.dots, self.level = True, 0, self.stack[-1][1] + 1


def _toml_shape(text: str) -> str | None:
    """Why a TOML text is nested too deeply or has too long a key (counted on its tokens), or None.

    The depth of a value is the number of tables and arrays around it: the root table, one per dotted
    part of its table header (``[a.b]``) and of its key (``x.y = 1``), one per enclosing inline table
    or array.
    """
    scan = _TomlScan()
    for m in _TOML_TOKEN.finditer(text):
        tok = m.group()
        if tok[0] == "#":
            continue
        if tok[0] == "\n":
            scan.new_line()
            continue
        if scan.in_header:
            problem = scan.header_token(tok)
        elif scan.key_mode:
            problem = scan.key_token(tok)
        else:
            problem = None
            scan.value_token(tok)
        if problem is not None:
            return problem
    return _too_deep(scan.deepest) if scan.deepest > MAX_NESTING_DEPTH else None


def _json_shape(text: str) -> str | None:
    """Why a JSON text is nested too deeply or has too long a key (counted on its tokens), or None."""
    depth = deepest = 0
    last = ""
    for m in _JSON_TOKEN.finditer(text):
        tok = m.group()
        if tok in ("[", "{"):
            depth += 1
            deepest = max(deepest, depth)
        elif tok in ("]", "}"):
            depth -= 1
        elif tok == ":" and last.startswith('"') and _too_long(last):
            return _too_long(last)
        last = tok
    return _too_deep(deepest) if deepest > MAX_NESTING_DEPTH else None


def check_text_shape(text: str, syntax: str) -> str | None:
    """Why an input text (``syntax``: ``"toml"`` or ``"json"``) would be too much work for its parser, or None.

    Counted on the text before a parser runs (a parser's time and memory may grow with the square of the
    depth): at most :data:`MAX_NESTING_DEPTH` levels of nesting, keys of at most :data:`MAX_KEY_CHARS`
    characters.
    """
    return _json_shape(text) if syntax == "json" else _toml_shape(text)
