"""What the command-line tests share: the general arms' preset names,
running ``hydroarm.cli.main`` in-process, and reading the CSVs it writes."""

from __future__ import annotations

import contextlib
import csv
import io

import numpy as np

from hydroarm.cli import main

EXC = "compact-excavator"
CRANE = "patu-655-crane"


def run_cli(*argv: str, stdin: str = ""):
    """(exit status, stdout, stderr) of one run; argparse's usage errors,
    which it writes to sys.stderr, land in stderr too."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = main(list(argv), stdin=io.StringIO(stdin), stdout=out, stderr=err)
    return rc, out.getvalue(), err.getvalue()


def read_csv(path):
    """(header, rows of strings) of a CSV file."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def numeric(path):
    """(header, rows as a float array) of a CSV file."""
    header, body = read_csv(path)
    return header, np.array([[float(v) for v in row] for row in body])
