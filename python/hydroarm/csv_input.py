"""Numeric CSV input of the command line: one reader for every command.

A file is rows of numbers, an optional header row of column names first,
``#`` comments and blank lines ignored. The separator is the first line's:
a semicolon, a comma, a tab, or else blanks (numbers with decimal commas
are refused, saying so). Where a header is given its
names say what each column is — in any order, a unit allowed after the
name (``x_m``, ``boom_cylinder_m``, ``t_s``) — and a name the command does
not know, a name given twice or a column it needs and does not find is an
error that lists the columns it expects. Without a header the columns are
taken by position, in the order the command's help gives.

Errors are :class:`CsvError` (a ``ValueError``) naming the file, the line
and what was seen.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

__all__ = ["CsvError", "Column", "Table", "parse_table", "map_columns", "TIME_NAMES"]

#: Names a time column may have.
TIME_NAMES = ("t", "time")


class CsvError(ValueError):
    """A CSV file the command cannot read: the message names the file and line."""


@dataclass
class Column:
    """A column a command reads: its name, its unit (``m``, ``rad``, ``s``,
    ``rad_per_s``, …; written after the name, ``x_m``), other names it may
    go by, and whether it may be left out."""

    name: str
    unit: str
    aliases: Tuple[str, ...] = ()
    optional: bool = False

    @property
    def label(self) -> str:
        """The column as the command writes it: ``x_m``."""
        return f"{self.name}_{self.unit}" if self.unit else self.name

    def names(self) -> List[str]:
        """Every header name that is this column (lower case)."""
        out = []
        for base in (self.name,) + self.aliases:
            out.append(base.lower())
            if self.unit:
                out.append(f"{base}_{self.unit}".lower())
        return out


@dataclass
class Table:
    """A parsed file: its name (for messages), header (``None`` if it has
    none), the numbers ``(rows, columns)`` and each row's line number (from 1)."""

    name: str
    header: Optional[List[str]]
    data: np.ndarray
    lines: np.ndarray
    separator: str = ","
    extra: Dict[str, str] = field(default_factory=dict)


def _separator(line: str) -> Tuple[Optional[str], str]:
    """The separator of a data line and how to name it."""
    # a semicolon first: a line with both is a semicolon file with decimal commas
    for sep, words in ((";", "semicolons"), (",", "commas"), ("\t", "tabs")):
        if sep in line:
            return sep, words
    return None, "blanks"


def parse_table(text: str, name: str) -> Table:
    """Splits ``text`` into an optional header row and rows of finite numbers
    (every row as wide as the first)."""
    header: Optional[List[str]] = None
    rows: List[List[float]] = []
    lines: List[int] = []
    sep: Optional[str] = None
    sep_words = ""
    for lineno, line in enumerate(text.splitlines(), 1):
        s = line.split("#", 1)[0].strip()
        if not s:
            continue
        if not rows and header is None:
            sep, sep_words = _separator(s)
        cells = [c.strip() for c in s.split(sep)] if sep is not None else s.split()
        try:
            vals = [float(c) for c in cells]
        except ValueError:
            if header is None and not rows:
                header = cells
                continue
            if sep == ";" and any("," in c for c in cells):
                raise CsvError(f"{name} line {lineno}: numbers with decimal commas ({s!r}); write decimal points "
                               "(1.5, not 1,5)") from None
            raise CsvError(f"{name} line {lineno}: not a row of numbers: {line.strip()!r} "
                           f"(columns separated by {sep_words})") from None
        if not all(math.isfinite(v) for v in vals):
            raise CsvError(f"{name} line {lineno}: NaN or infinite value")
        if rows and len(vals) != len(rows[0]):
            raise CsvError(f"{name} line {lineno}: {len(vals)} columns, the rows before have {len(rows[0])} "
                           f"(columns separated by {sep_words})")
        rows.append(vals)
        lines.append(lineno)
    if not rows:
        raise CsvError(f"{name}: no data rows")
    width = len(rows[0])
    if header is not None and len(header) != width:
        raise CsvError(f"{name}: the header has {len(header)} columns ({', '.join(header)}), the rows {width} "
                       f"(columns separated by {sep_words})")
    return Table(name, header, np.array(rows, dtype=float), np.array(lines, dtype=int),
                 separator=sep_words)


def map_columns(table: Table, columns: Sequence[Column], what: str) -> List[Optional[int]]:
    """For each of ``columns``, the index of the table's column that is it
    (``None`` for an optional column not given), read from the header by
    name. Refuses a header name that is none of them, one given twice and
    a required column missing, naming the expected columns (``what``: whose
    columns they are, e.g. ``"ik input of patu-655-crane"``)."""
    assert table.header is not None
    expected = ", ".join(c.label + (" (optional)" if c.optional else "") for c in columns)
    found: List[Optional[int]] = [None] * len(columns)
    for i, cell in enumerate(table.header):
        key = cell.strip().lower()
        hit = [j for j, c in enumerate(columns) if key in c.names()]
        if not hit:
            # the likeliest meant: a column not yet found whose name starts
            # with this one (``boom`` for ``boom_cylinder``), else the closest
            free = [c for c, f in zip(columns, found) if f is None]
            close = [n for c in free for n in c.names() if n.startswith(key) or key.startswith(n + "_")][:1] or \
                difflib.get_close_matches(key, [n for c in columns for n in c.names()], n=1, cutoff=0.5)
            # a known name with another unit (z_mm): the longest name it starts with
            unit_hint, longest = "", 0
            for c in columns:
                for base in (c.name,) + c.aliases:
                    if key.startswith(base.lower() + "_") and c.unit and len(base) > longest:
                        longest = len(base)
                        unit_hint = f" (its unit {key[len(base) + 1:]!r}: {c.name} is in {c.unit})"
            guess = ""
            if close:
                c = next(c for c in columns if close[0] in c.names())
                guess = f"; expected {c.name!r} (or {c.label!r})"
            raise CsvError(f"{table.name}: column {i + 1} is {cell.strip()!r}{unit_hint}{guess}: the columns of "
                           f"{what} are {expected}, in any order")
        j = hit[0]
        if found[j] is not None:
            raise CsvError(f"{table.name}: columns {found[j] + 1} and {i + 1} are both {columns[j].label}: the "
                           f"columns of {what} are {expected}, in any order")
        found[j] = i
    missing = [c.label for c, f in zip(columns, found) if f is None and not c.optional]
    if missing:
        raise CsvError(f"{table.name}: no column {', '.join(missing)}: the columns of {what} are {expected}, "
                       "in any order")
    return found
