"""Markdown tables, the one way every report, study and comparison writes them.

`head(columns)` gives a table's header line and its rule, `row(cells)` one line; each cell is written
as str() gives it (format numbers before). Pipes inside a cell are the caller's to avoid.
"""

from __future__ import annotations

from typing import Iterable, Sequence


def row(cells: Iterable[object]) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def head(columns: Sequence[str]) -> list[str]:
    return [row(columns), "|" + "---|" * len(columns)]


def table(columns: Sequence[str], rows: Iterable[Iterable[object]]) -> list[str]:
    """Header, rule and one line per row."""
    return [*head(columns), *(row(r) for r in rows)]
