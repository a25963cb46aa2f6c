"""What every command of the command line shares (private module): the
errors with their exit statuses, the arm of ``--arm``/``--params``, option
parsers and the output folder. :mod:`hydroarm.cli` and the commands in
their own modules (:mod:`hydroarm.cli_chart`, :mod:`hydroarm.cli_study`)
import it; it imports none of them."""

from __future__ import annotations

import argparse
import difflib
import math
import os
from typing import Any, Callable, Optional

import numpy as np

PROG = "hydroarm"


class CliError(Exception):
    """An error of the command line's own (bad input file, bad option value): exit status 1."""


class UsageError(CliError):
    """A command-line option that does not fit the arm (e.g. the wrong count of numbers): exit status 2."""


# ------------------------------------------------------------------ helpers

class ArmChoice:
    """The arm a command runs on, and words for reports on where it came from."""

    def __init__(self, arm: Any, source: str, option: str) -> None:
        self.arm = arm
        self.source = source  # e.g. "the preset `compact-excavator`"
        self.option = option  # e.g. "--arm compact-excavator" ("" for the default)


def _load_arm(args: argparse.Namespace) -> ArmChoice:
    """The arm of ``--arm NAME|FILE`` (before or after the command) or ``--params FILE``; default the paper's."""
    import hydroarm

    given = [(opt, v) for opt, v in (("--arm", getattr(args, "global_arm", None)), ("--arm", getattr(args, "arm", None)),
                                     ("--params", getattr(args, "params", None))) if v is not None]
    if len({v for _, v in given}) > 1:
        raise UsageError("give the arm once: " + " and ".join(f"{o} {v}" for o, v in given))
    if not given:
        return ArmChoice(hydroarm.Arm(), "the paper's arm (the embedded default parameters)", "")
    opt, spec = given[0]
    # the file's name only: a report must not carry machine paths
    base = os.path.basename(spec)
    if opt == "--arm" and spec in hydroarm.PRESETS:
        return ArmChoice(hydroarm.Arm.preset(spec), f"the preset `{spec}`", f"--arm {spec}")
    if opt == "--params" or os.path.exists(spec) or os.path.splitext(spec)[1].lower() in (".toml", ".json"):
        arm = hydroarm.Arm.from_file(spec)  # FileNotFoundError: "no such file"
        kind = "parameter file" if opt == "--params" else "file"
        # what the file may get wrong without being invalid (a body with no
        # mass, lengths in mm): said once, on stderr, before any result
        err = getattr(args, "stderr_stream", None)
        for w in arm.warnings if err is not None else ():
            err.write(f"{PROG} {args.command}: warning: {base}: {w}\n")
        return ArmChoice(arm, f"the {kind} `{base}`", f"{opt} {base}")
    close = difflib.get_close_matches(spec, hydroarm.PRESETS, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise CliError(
        f"--arm {spec!r} is neither a preset ({', '.join(hydroarm.PRESETS)}) nor a file (.toml or .json){hint}"
    )


def _floats(text: str, n: Optional[int], what: str) -> np.ndarray:
    parts = [p for p in text.replace(";", ",").split(",") if p.strip()]
    want = "comma-separated numbers" if n is None else f"{n} comma-separated numbers"
    if (n is not None and len(parts) != n) or not parts:
        raise argparse.ArgumentTypeError(f"{what} needs {want}, got {text!r}")
    try:
        v = np.array([float(p) for p in parts])
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what} needs {want}, got {text!r}") from None
    if not np.all(np.isfinite(v)):
        raise argparse.ArgumentTypeError(f"{what} must be finite, got {text!r}")
    return v


def _numbers(what: str) -> Callable[[str], np.ndarray]:
    def conv(text: str) -> np.ndarray:
        return _floats(text, None, what)

    conv.__name__ = what
    return conv


def _per_coordinate(v: Optional[np.ndarray], arm: Any, what: str) -> Optional[np.ndarray]:
    """Checks that an option's numbers are one per coordinate of the arm."""
    if v is None or len(v) == arm.n:
        return v
    raise UsageError(
        f"{what} needs {arm.n} numbers for {arm.name} ({', '.join(arm.coordinate_names)}), got {len(v)}: "
        + ",".join(f"{x:g}" for x in v)
    )


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (v > 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def _count(text: str, least: int = 2) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < least:
        raise argparse.ArgumentTypeError(f"expected at least {least}, got {v}")
    return v


def _count4(text: str) -> int:
    return _count(text, 4)


def _out_dir(out: str) -> None:
    """Fails early if ``out`` exists and is not a folder."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise CliError(f"{out} is not a folder")


def _make_dir(out: str) -> None:
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise CliError(f"cannot create the output folder {out}: {e.strerror}") from None
