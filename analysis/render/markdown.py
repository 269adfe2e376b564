r"""Markdown tables, the one way every report, study and comparison writes them.

`head(columns)` gives a table's header line and its rule, `row(cells)` one line; each cell is written
as str() gives it (format numbers before), a pipe inside it escaped (GitHub's tables read `\|` as a
character; analysis.render.page splits rows with `cells`).
"""

from __future__ import annotations

import re
from typing import Iterable, Sequence

_UNESCAPED_PIPE = re.compile(r"(?<!\\)\|")


def row(cells: Iterable[object]) -> str:
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def cells(line: str) -> list[str]:
    """A table line's cells, as row() wrote them (escaped pipes are part of a cell)."""
    inner = line.strip()[1:-1] if line.strip().endswith("|") else line.strip()[1:]
    return [c.strip().replace("\\|", "|") for c in _UNESCAPED_PIPE.split(inner)]


def head(columns: Sequence[str]) -> list[str]:
    return [row(columns), "|" + "---|" * len(columns)]


def table(columns: Sequence[str], rows: Iterable[Iterable[object]]) -> list[str]:
    """Header, rule and one line per row."""
    return [*head(columns), *(row(r) for r in rows)]
