"""``hydroarm study SPEC.toml --out DIR``: a design study from a spec file (docs/studies.md).

Writes ``study.csv`` (one row per design: ``design``, the parameters, the
metrics' columns, ``ok``, ``reason``) and ``report.md`` (the spec in words,
time per design, each metric's range over the working designs, failures by
reason). Locally by default (``--workers N`` processes, default every
core); on a Dask cluster with ``--scheduler ADDRESS``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import time
from typing import Any, Dict, List, TextIO, Tuple

import numpy as np

__all__ = ["add_parser", "cmd_study", "load_spec", "spec_study"]

_SAMPLERS = ("grid", "random", "lhs")
_TOP_KEYS = ("arm", "sampler", "n", "seed", "chunk_size", "parameters", "metrics")


def _spec_error(msg: str) -> Exception:
    from .cli_common import CliError

    return CliError(msg)


def load_spec(path: str) -> Dict[str, Any]:
    """Reads a study spec, TOML (``.toml``) or JSON (``.json``)."""
    name = os.path.basename(path)
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except FileNotFoundError:
        raise FileNotFoundError(2, "No such file or directory", path) from None
    except OSError as e:
        raise _spec_error(f"cannot read {name}: {e.strerror}") from None
    if path.lower().endswith(".json"):
        try:
            return json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as e:
            raise _spec_error(f"{name}: not valid JSON: {e}") from None
    try:
        import tomllib  # type: ignore[import-not-found]
    except ImportError:  # Python < 3.11
        try:
            import tomli as tomllib  # type: ignore[import-not-found,no-redef]
        except ImportError:
            raise _spec_error("reading a TOML spec needs Python >= 3.11 or the package tomli; "
                              "or give the spec as .json") from None
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise _spec_error(f"{name}: not valid TOML: {e}") from None


def spec_study(spec: Dict[str, Any], folder: str = ".", arm: Any = None) -> Tuple[Any, List[str], List[Any], np.ndarray, Dict[str, Any]]:
    """``(base arm, parameter names, metric specs, samples (N, P), words)`` of a spec (see docs/studies.md).

    ``arm``: use this arm instead of the spec's. ``words``: what the report
    says about the spec (the arm's source, the sampler, the parameters' ranges).
    """
    import hydroarm

    from . import study

    unknown = [k for k in spec if k not in _TOP_KEYS]
    if unknown:
        raise _spec_error(f"the spec has unknown key(s) {', '.join(unknown)}; its keys are: {', '.join(_TOP_KEYS)}")
    source = "the `--arm` option"
    if arm is None:
        name = spec.get("arm", "my-hoan-2019")
        if not isinstance(name, str):
            raise _spec_error(f"arm must be a preset's name or a file, got {name!r}")
        if name in hydroarm.PRESETS:
            arm, source = hydroarm.Arm.preset(name), f"the preset `{name}`"
        else:
            arm = hydroarm.Arm.from_file(os.path.join(folder, name))
            source = f"the file `{os.path.basename(name)}`"
    plist = spec.get("parameters")
    if not isinstance(plist, list) or not plist or not all(isinstance(p, dict) for p in plist):
        raise _spec_error("the spec needs [[parameters]] tables, each with path and range (or values)")
    sampler = spec.get("sampler", "lhs")
    if sampler not in _SAMPLERS:
        raise _spec_error(f"sampler must be one of {', '.join(_SAMPLERS)}, got {sampler!r}")
    names, bounds, axes = [], [], []
    for i, p in enumerate(plist):
        bad = [k for k in p if k not in ("path", "range", "values", "steps")]
        if bad or not isinstance(p.get("path"), str):
            raise _spec_error(f"parameters[{i}]: needs path (a string) and range = [low, high] or values = [...] "
                              f"(grid), optionally steps (grid over range){'; unknown: ' + ', '.join(bad) if bad else ''}")
        names.append(p["path"])
        if sampler == "grid":
            if "values" in p:
                axes.append(np.asarray(p["values"], dtype=float))
            elif "range" in p and "steps" in p:
                lo, hi = (float(v) for v in p["range"])
                axes.append(np.linspace(lo, hi, int(p["steps"])))
            else:
                raise _spec_error(f"parameters[{i}] ({p['path']}): a grid needs values = [...] or range and steps")
        else:
            r = p.get("range")
            if not (isinstance(r, list) and len(r) == 2):
                raise _spec_error(f"parameters[{i}] ({p['path']}): sampler {sampler} needs range = [low, high]")
            bounds.append([float(r[0]), float(r[1])])
    if sampler == "grid":
        X = study.grid(axes)
        how = f"a grid of {' × '.join(str(len(a)) for a in axes)} = {len(X)} designs"
    else:
        n = spec.get("n")
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise _spec_error(f"sampler {sampler} needs n, the number of designs (a whole number >= 1), got {n!r}")
        seed = spec.get("seed", 0)
        X = (study.latin_hypercube if sampler == "lhs" else study.random_samples)(bounds, n, seed)
        how = f"{n} designs, {'a Latin hypercube' if sampler == 'lhs' else 'uniform random'} (seed {seed})"
    mlist = spec.get("metrics")
    if not isinstance(mlist, list) or not mlist:
        raise _spec_error("the spec needs [[metrics]] tables, each with name and its options")
    words = {"source": source, "sampler": how, "ranges": [(nm, float(np.min(X[:, j])), float(np.max(X[:, j])))
                                                         for j, nm in enumerate(names)]}
    return arm, names, list(mlist), X, words


def _failures(df: Any) -> List[Tuple[str, int, str]]:
    """``(kind, count, an example message)`` of the failing designs, by
    kind: the reason's ``label: ErrorClass`` and its message with the
    numbers taken out."""
    groups: Dict[str, List[Any]] = {}
    for r in df.loc[~df["ok"], "reason"]:
        head = ": ".join(r.split(": ")[:2])
        body = re.sub(r"-?\d+(\.\d+)?(e-?\d+)?", "#", r[len(head):])
        groups.setdefault(head + body, [head, 0, r])[1] += 1
    return sorted(((g[0], g[1], g[2]) for g in groups.values()), key=lambda g: -g[1])


def write_report(df: Any, path: str, spec_name: str, arm: Any, words: Dict[str, Any], command: str) -> None:
    """report.md of a study: what was varied, time per design, metric ranges, failures by reason."""
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    import hydroarm

    st = df.attrs["study"]
    n = len(df)
    ok = df[df["ok"]]
    lines = [
        f"# Design study `{spec_name}`",
        "",
        f"hydroarm {hydroarm.__version__}: `{command}`. The arm: {arm.name} ({words['source']}); {words['sampler']}.",
        "",
        "| parameter | sampled from | to |",
        "|---|---|---|",
    ]
    lines += [f"| `{nm}` | {lo:.6g} | {hi:.6g} |" for nm, lo, hi in words["ranges"]]
    where = "this machine" if st["where"] == "local" else "a Dask cluster"
    lines += [
        "",
        "## Time",
        "",
        f"{n} designs in {st['wall_s']:.2f} s on {where} ({st['workers']} worker{'s' if st['workers'] != 1 else ''}): "
        f"**{1e3 * st['seconds_per_design']:.3f} ms per design** (one design alone: "
        f"{1e3 * st['seconds_one_design']:.3f} ms); {st['chunks']} chunks of up to {st['chunk_size']} designs; "
        f"the workers were busy {100 * st['utilisation']:.0f} % of the time.",
        "",
        "## Metrics over the working designs",
        "",
        f"{len(ok)} of {n} designs work.",
        "",
        "| column | min | median | max |",
        "|---|---|---|---|",
    ]
    skip = {"design", "ok", "reason"} | {nm for nm, _, _ in words["ranges"]}
    for c in df.columns:
        if c in skip or not is_numeric_dtype(df[c]) or is_bool_dtype(df[c]):
            continue
        v = ok[c].to_numpy(dtype=float)
        v = v[np.isfinite(v)]
        if len(v):
            lines.append(f"| `{c}` | {np.min(v):.6g} | {np.median(v):.6g} | {np.max(v):.6g} |")
        else:
            lines.append(f"| `{c}` | – | – | – |")
    lines += ["", "## Failures", ""]
    fails = _failures(df)
    if not fails:
        lines.append("None: every design assembled and every metric was computed.")
    else:
        lines += ["| designs | kind | an example |", "|---|---|---|"]
        lines += [f"| {cnt} | {kind} | {ex.replace('|', '/')} |" for kind, cnt, ex in fails]
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


def cmd_study(args: argparse.Namespace, stdout: TextIO, stderr: TextIO) -> int:
    from . import study
    from .cli_common import CliError, _make_dir, _out_dir

    t0 = time.perf_counter()
    spec = load_spec(args.spec)
    arm = None
    if getattr(args, "global_arm", None):
        from .cli_common import _load_arm

        arm = _load_arm(args).arm
    base, names, metrics, X, words = spec_study(spec, os.path.dirname(os.path.abspath(args.spec)), arm)
    _out_dir(args.out)
    chunk = args.chunk_size if args.chunk_size is not None else spec.get("chunk_size")
    progress = False if args.quiet else None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise CliError("--scheduler needs Dask: pip install hydroarm[dask]") from None
        with Client(args.scheduler) as client:
            df = study.run_study(base, names, metrics, X, client=client, chunk_size=chunk, progress=progress)
    else:
        df = study.run_study(base, names, metrics, X, chunk_size=chunk, workers=args.workers, progress=progress)
    _make_dir(args.out)
    csv_path = os.path.join(args.out, "study.csv")
    try:
        df.to_csv(csv_path, index=False)  # floats as repr: they read back to the bit
    except OSError as e:
        raise CliError(f"cannot write {csv_path}: {e.strerror}") from None
    spec_name = os.path.basename(args.spec)
    command = f"hydroarm study {spec_name} --out DIR" + (" --scheduler ADDRESS" if args.scheduler else "")
    write_report(df, os.path.join(args.out, "report.md"), spec_name, base, words, command)
    if not args.quiet:
        st = df.attrs["study"]
        stdout.write(f"{len(df)} designs of {base.name}: {int(df['ok'].sum())} work; "
                     f"{1e3 * st['seconds_per_design']:.3f} ms per design ({st['where']}, {st['workers']} "
                     f"worker{'s' if st['workers'] != 1 else ''}); "
                     f"wrote study.csv, report.md to {args.out} in {time.perf_counter() - t0:.1f} s\n")
    return 0


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Adds ``study`` to the command line's subparsers."""
    from .cli_common import _count

    sp = sub.add_parser("study", help="a design study: vary an arm's parameters, metrics per design (study.csv)",
                        description="Runs the design study of SPEC (TOML or JSON; docs/studies.md): the arm, the "
                        "parameters (paths into its description, or the paper's flat names) with their ranges, "
                        "the sampler (grid, random, lhs) and the metrics. Writes study.csv (one row per design; "
                        "designs that fail are rows with ok = False and the reason) and report.md. Runs on this "
                        "machine's cores, or with --scheduler on a Dask cluster (pip install hydroarm[dask]); the "
                        "results are the same either way.")
    sp.add_argument("spec", metavar="SPEC.toml", help="the study's spec (.toml or .json)")
    sp.add_argument("--out", "-o", required=True, metavar="DIR", help="output folder (created if missing)")
    sp.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler's address (e.g. tcp://host:8786)")
    sp.add_argument("--workers", type=lambda s: _count(s, 1), metavar="N",
                    help="local worker processes (default: every core; 1: in this process)")
    sp.add_argument("--chunk-size", type=lambda s: _count(s, 1), metavar="N",
                    help="designs per chunk (default: the spec's chunk_size, else about 0.2 s of work each)")
    sp.add_argument("--quiet", "-q", action="store_true", help="no progress bar, no summary")
    sp.set_defaults(func=cmd_study)
    return sp
