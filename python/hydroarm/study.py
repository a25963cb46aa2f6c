"""Design studies: vary parameters of an arm's description, evaluate metrics per design, get a table.

A **parameter** is one number of the arm, named by a path into its
description (:attr:`hydroarm.Arm.description`, docs/model.md §2): keys
joined by dots, a list entry by its index, a link (or any entry of a list
of tables with a ``name``) by its name or index::

    links.boom.points.D.0                     x of point D on the boom, m
    links.1.cylinder.closed_length            the stick cylinder's closed length, m
    links.boom.cylinder.stroke.1              the boom cylinder's upper stroke limit, m
    links.stick.cylinder.hydraulics.bore      the stick cylinder's bore, m
    links.bucket.mass                         kg
    links.bucket.linkage.rocker_length        m
    base.points.C.1                           y of point C on the base, m
    hydraulics.supply_pressure                Pa

The path must name a number that the description has (an optional field
left at its default is not in the description: give it in the base arm's
description first). For an arm of the paper's flat parameters (the
``my-hoan-2019`` preset, :mod:`hydroarm.paper`) a parameter may also be a
flat name such as ``l22``; the model's rules l10 + l11 = l1 and
l23 + l21 = l2 are kept by moving the partner that is not varied
(``l23`` alone moves cylinder 2's pin H along the boom: ``l21 = l2 − l23``;
``l11`` alone moves A: ``l10 = l1 − l11``). Flat parameters are applied first,
then paths.

**Samples** are an ``(N, P)`` array, one row per design, one column per
parameter: :func:`grid` (every combination of per-parameter values),
:func:`random_samples` and :func:`latin_hypercube` (seeded, uniform within
bounds).

**Metrics** are :mod:`hydroarm.study_metrics`' (peak cylinder force and
pressure along a trajectory, minimum transmission angle, workspace reach,
depth and area, lift capacity, breakout force).

:func:`run_study` evaluates every design and returns a pandas DataFrame: one
row per design (``design``, the parameters, each metric's columns
``{label}.{key}``, ``ok``, ``reason``). A design that does not assemble,
breaks a rule of the model, or cannot follow its trajectory is a row with
``ok = False``, NaN values and the error's message as ``reason``.

**Where it runs.** Designs are evaluated in chunks of ``chunk_size``
consecutive designs, by the same function whichever way, so the tables are
identical to the bit: locally on ``workers`` processes (default: one per
core this process may use; a study that one design's time says will take
less than :data:`LOCAL_PROCESS_SECONDS`, or ``workers=1``, in this process;
threads do not help: a design's Python work around its native calls holds
the GIL), or, with ``client=`` a ``distributed.Client``, one Dask task per
chunk on the cluster's workers (the base arm is scattered to every worker
once). The default chunk size comes from timing one design: chunks of about
:data:`CHUNK_SECONDS` of work (≥ 0.1 s keeps Dask's per-task overhead, about
a millisecond, under 1 %), but at least one chunk per worker. Give
``chunk_size`` when designs differ much in cost (a mix of failing and
working ones) or for more, smaller chunks and a better balance at the end
(docs/studies.md).

pandas (and tqdm for the progress bar) are the optional extra
``hydroarm[study]``; Dask is ``hydroarm[dask]``.
"""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .study_metrics import METRICS, MetricError, MetricSpec, metric_spec

__all__ = [
    "CHUNK_SECONDS",
    "StudyError",
    "Parameter",
    "parameter",
    "build_design",
    "grid",
    "random_samples",
    "latin_hypercube",
    "run_study",
    "default_chunk_size",
    "LOCAL_PROCESS_SECONDS",
    "optimize_design",
    "METRICS",
]

#: The work per chunk that the default chunk size aims at, s.
CHUNK_SECONDS = 0.2

#: A local study estimated (from one design) to take less than this, s, runs
#: in this process; a longer one on a pool of worker processes (starting
#: one costs about half a second: it imports numpy and hydroarm).
LOCAL_PROCESS_SECONDS = 10.0


class StudyError(MetricError):
    """A study that cannot start: a bad parameter path, samples of the wrong
    shape, a metric or option that does not fit (a ``ValueError``)."""


# ------------------------------------------------------------------ parameters

#: Pairs of the paper's flat parameters tied by a rule (``a + b = total``):
#: varying one alone moves the other.
_FLAT_PAIRS = {"l10": ("l11", "l1"), "l11": ("l10", "l1"), "l21": ("l23", "l2"), "l23": ("l21", "l2")}


@dataclass(frozen=True)
class Parameter:
    """A parameter resolved against a base arm: ``name`` as given, ``keys``
    the description's keys and list indices down to the number (empty for a
    flat parameter of the paper's arm), ``value`` its value in the base arm."""

    name: str
    keys: Tuple[Union[str, int], ...]
    value: float

    @property
    def flat(self) -> bool:
        return not self.keys


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def parameter(base: Any, name: str) -> Parameter:
    """Resolves a parameter name (a path or a flat name, see the module's text) against ``base``.

    Raises:
        StudyError: the path does not lead to a number of the description
            (the message names the first bad segment and lists the valid
            keys there), or a flat name on an arm that has no flat parameters.
    """
    from . import paper

    if not isinstance(name, str) or not name:
        raise StudyError(f"a parameter is a path such as links.boom.mass, got {name!r}")
    if name in paper.PARAMETER_NAMES:
        flat = base.params
        if flat is None:
            raise StudyError(f"{name!r} is a flat parameter of the paper's arm; {base.name!r} is a description: "
                             "name the number by its path instead (e.g. links.boom.points.C.0)")
        if not _is_number(flat[name]):
            raise StudyError(f"{name!r} is not a number ({flat[name]!r}) and cannot be varied")
        return Parameter(name, (), float(flat[name]))
    node: Any = base.description
    keys: List[Union[str, int]] = []
    where = "the description"
    for seg in name.split("."):
        if isinstance(node, dict):
            if seg not in node:
                hint = ""
                if where == "the description":
                    hint = (f"; or a flat parameter of the paper's arm ({', '.join(paper.PARAMETER_NAMES[:4])}, …)"
                            if base.params is not None else "")
                raise StudyError(f"parameter {name!r}: {where} has no key {seg!r}; its keys are: "
                                 f"{', '.join(node)}{hint} (an optional field at its default is not in "
                                 "the description: set it in the base arm first)")
            keys.append(seg)
            node = node[seg]
        elif isinstance(node, list):
            names = [e.get("name") for e in node if isinstance(e, dict)]
            if seg.lstrip("-").isdigit() and -len(node) <= int(seg) < len(node):
                i = int(seg) % len(node)
            elif seg in names:
                i = names.index(seg)
            else:
                valid = f"0 … {len(node) - 1}" + (f" or a name: {', '.join(str(n) for n in names if n)}"
                                                   if any(names) else "")
                raise StudyError(f"parameter {name!r}: {where} is a list of {len(node)}; {seg!r} is not an "
                                 f"entry of it (an index {valid})")
            keys.append(i)
            node = node[i]
        else:
            raise StudyError(f"parameter {name!r}: {where} is the value {node!r}, which has no {seg!r}")
        where = ".".join(str(k) for k in keys)
    if not _is_number(node):
        kind = "a table" if isinstance(node, dict) else "a list" if isinstance(node, list) else repr(node)
        more = f" (keys: {', '.join(node)})" if isinstance(node, dict) else (
            f" (entries 0 … {len(node) - 1})" if isinstance(node, list) else "")
        raise StudyError(f"parameter {name!r} is {kind}{more}, not a number")
    return Parameter(name, tuple(keys), float(node))


def _parameters(base: Any, names: Sequence[str]) -> List[Parameter]:
    if isinstance(names, str):
        names = [names]
    out = [parameter(base, n) for n in names]
    seen = set()
    for p in out:
        if p.name in seen:
            raise StudyError(f"parameter {p.name!r} is given twice")
        seen.add(p.name)
    return out


def build_design(base: Any, params: Sequence[Parameter], values: Sequence[float]) -> Any:
    """The arm of one design: ``base`` with each parameter set to its value.

    Raises:
        ParameterError, ParameterFileError: the design breaks a rule of the
            model (e.g. a loop that closes nowhere in its stroke range).
    """
    from . import paper
    from .arm import Arm

    arm = base
    flat = {p.name: float(v) for p, v in zip(params, values) if p.flat}
    if flat:
        full = dict(base.params)
        full.update(flat)
        for name, (partner, total) in _FLAT_PAIRS.items():
            if name in flat and partner not in flat and total not in flat:
                full[partner] = full[total] - flat[name]
        arm = paper.arm(**full)
    tree = [(p, float(v)) for p, v in zip(params, values) if not p.flat]
    if tree:
        d = arm.description
        for p, v in tree:
            node = d
            for k in p.keys[:-1]:
                node = node[k]
            node[p.keys[-1]] = v
        arm = Arm.from_dict(d)
    return arm


# ------------------------------------------------------------------ samplers

def grid(values: Sequence[Sequence[float]]) -> np.ndarray:
    """Every combination of per-parameter values: ``(∏ len(values[j]), P)``,
    the last parameter varying fastest."""
    axes = [np.asarray(v, dtype=float).reshape(-1) for v in values]
    if not axes or any(len(a) == 0 for a in axes):
        raise StudyError("grid: every parameter needs at least one value")
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))


def _bounds(bounds: Any) -> np.ndarray:
    b = np.asarray(bounds, dtype=float)
    if b.ndim != 2 or b.shape[1] != 2 or not np.all(np.isfinite(b)) or np.any(b[:, 0] > b[:, 1]):
        raise StudyError(f"bounds must be [[low, high], …] with low <= high, one pair per parameter; got {bounds!r}")
    return b


def random_samples(bounds: Any, n: int, seed: Optional[int] = 0) -> np.ndarray:
    """``(n, P)`` designs uniform in the box ``bounds`` (``(P, 2)``: low, high), numpy's PCG64 seeded by ``seed``."""
    b = _bounds(bounds)
    u = np.random.default_rng(seed).random((int(n), len(b)))
    return b[:, 0] + u * (b[:, 1] - b[:, 0])


def latin_hypercube(bounds: Any, n: int, seed: Optional[int] = 0) -> np.ndarray:
    """``(n, P)`` designs of a Latin hypercube in the box ``bounds`` (``(P, 2)``).

    Each parameter's range is cut into ``n`` equal strata and each stratum
    holds exactly one design, at a uniform random place inside it; the
    strata are paired across parameters by independent random permutations
    (numpy's PCG64 seeded by ``seed``).
    """
    b = _bounds(bounds)
    n = int(n)
    if n < 1:
        raise StudyError(f"latin_hypercube: n must be at least 1, got {n}")
    rng = np.random.default_rng(seed)
    u = np.empty((n, len(b)))
    for j in range(len(b)):
        u[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return b[:, 0] + u * (b[:, 1] - b[:, 0])


# ------------------------------------------------------------------ evaluation

@dataclass(frozen=True)
class _Plan:
    """What every chunk needs besides the base arm (picklable)."""

    params: Tuple[Parameter, ...]
    metrics: Tuple[MetricSpec, ...]


def _evaluate(base: Any, plan: _Plan, values: np.ndarray) -> Tuple[Dict[str, Any], str]:
    """One design: ``({column: value}, reason)``; reason ``""`` where every metric was computed."""
    try:
        arm = build_design(base, plan.params, values)
    except ValueError as e:
        return {}, f"design: {type(e).__name__}: {e}"
    out: Dict[str, Any] = {}
    cache: Dict[str, Any] = {}
    for spec in plan.metrics:
        try:
            vals = spec.metric.compute(arm, spec.options, cache)
        except ValueError as e:
            return out, f"{spec.label}: {type(e).__name__}: {e}"
        for k, v in vals.items():
            out[f"{spec.label}.{k}"] = v
    return out, ""


def _evaluate_chunk(base: Any, plan: _Plan, start: int, rows: np.ndarray) -> Dict[str, Any]:
    """Designs ``start … start + len(rows) − 1``: their values by column, reasons, and the chunk's timing.

    The function every path runs (this process, local worker processes and Dask tasks alike)."""
    t0 = time.perf_counter()
    results = [_evaluate(base, plan, r) for r in np.asarray(rows, dtype=float)]
    return {
        "start": start,
        "values": [r[0] for r in results],
        "reasons": [r[1] for r in results],
        "busy_s": time.perf_counter() - t0,
        "worker": os.getpid(),
    }


def _columns(base: Any, plan: _Plan) -> Tuple[List[str], set]:
    cols: List[str] = []
    text: set = set()
    for spec in plan.metrics:
        try:
            keys = spec.metric.keys(base, spec.options)
        except MetricError as e:
            raise StudyError(str(e)) from None
        for k in keys:
            c = f"{spec.label}.{k}"
            if c in cols:
                raise StudyError(f"column {c!r} twice: give the metrics different labels")
            cols.append(c)
            if k in spec.metric.text:
                text.add(c)
    return cols, text


def default_chunk_size(seconds_per_design: float, n: int, workers: int, target: float = CHUNK_SECONDS) -> int:
    """Designs per chunk: about ``target`` s of work each, and at least one chunk per worker."""
    per = max(1, math.ceil(target / max(seconds_per_design, 1e-9)))
    return max(1, min(per, math.ceil(n / max(1, workers))))


def _local_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))  # type: ignore[attr-defined]
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _progress_bar(progress: Any, total: int, estimate_s: float) -> Any:
    """A tqdm bar over designs, or None: ``progress`` True (always, if tqdm is
    installed), False (never), None (when the study should take more than
    2 s and stderr is a terminal)."""
    if progress is False or (progress is None and (estimate_s < 2.0 or not sys.stderr.isatty())):
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit="design", desc="hydroarm study", disable=None if progress is None else False)


def _plan(base_arm: Any, parameters: Any, metrics: Any) -> "_Plan":
    """The checked parameters and metric specs of a study (a StudyError names what is wrong)."""
    params = tuple(_parameters(base_arm, parameters))
    try:
        specs = tuple(metric_spec(m) for m in metrics)
    except MetricError as e:
        raise StudyError(str(e)) from None
    return _Plan(params, specs)


def run_study(
    base_arm: Any,
    parameters: Sequence[str],
    metrics: Sequence[Any],
    samples: Any,
    *,
    client: Any = None,
    chunk_size: Optional[int] = None,
    workers: Optional[int] = None,
    progress: Optional[bool] = None,
) -> Any:
    """Evaluates ``metrics`` for every design of ``samples``; a pandas DataFrame, one row per design.

    Args:
        base_arm: the :class:`hydroarm.Arm` the designs vary.
        parameters: ``P`` parameter names (paths into the description or
            the paper's flat names; see the module's text).
        metrics: metric specs: names, ``(name, {options})`` pairs or dicts
            with ``name`` (:mod:`hydroarm.study_metrics`).
        samples: ``(N, P)`` parameter values, one row per design
            (:func:`grid`, :func:`random_samples`, :func:`latin_hypercube`).
        client: a ``distributed.Client``: evaluate the chunks as Dask tasks
            on its cluster; ``None``: locally.
        chunk_size: designs per chunk; default from timing one design
            (:func:`default_chunk_size`).
        workers: local worker processes (default: the cores this process
            may use; 1: this process); ignored with ``client`` (the
            cluster's threads count).
        progress: a tqdm progress bar: ``None`` (default) when the study
            should take more than 2 s and stderr is a terminal; True, False.

    Returns:
        A DataFrame with the columns ``design`` (0 … N − 1), the
        parameters, each metric's ``{label}.{key}``, ``ok`` and ``reason``
        (``""`` or ``"<label or design>: <ErrorClass>: <message>"``). Its
        ``attrs["study"]`` holds the run's timing: ``wall_s``, ``busy_s``
        (the chunks' own time, summed), ``chunks``, ``chunk_size``,
        ``workers``, ``utilisation`` (busy / (wall × workers)),
        ``seconds_per_design``, ``where`` (``"local"`` or ``"dask"``).

    Raises:
        StudyError: a bad parameter, metric or option, or samples of the wrong shape.
        ImportError: pandas is not installed (``pip install hydroarm[study]``).
    """
    try:
        import pandas as pd
    except ImportError as e:
        raise ImportError(f"hydroarm.study.run_study returns a pandas DataFrame: pip install hydroarm[study] ({e})") from None

    plan = _plan(base_arm, parameters, metrics)
    params = plan.params
    cols, text = _columns(base_arm, plan)
    X = np.asarray(samples, dtype=float)
    if X.ndim == 1 and len(params) == 1:
        X = X[:, None]
    if X.ndim != 2 or X.shape[1] != len(params):
        raise StudyError(f"samples must be (N, {len(params)}): one row per design, one column per parameter "
                         f"({', '.join(p.name for p in params)}); got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        i = int(np.nonzero(~np.all(np.isfinite(X), axis=1))[0][0])
        raise StudyError(f"samples: design {i} has a value that is not finite: {X[i].tolist()}")
    n = len(X)
    t_start = time.perf_counter()
    if client is not None:
        nworkers = max(1, sum(client.nthreads().values()))
    else:
        nworkers = max(1, int(workers) if workers is not None else _local_workers())
    t_one = 0.0
    if n:
        _evaluate(base_arm, plan, X[0])  # warms the per-process caches (a fixed trajectory)
        t0 = time.perf_counter()
        _evaluate(base_arm, plan, X[0])
        t_one = time.perf_counter() - t0
    size = int(chunk_size) if chunk_size is not None else default_chunk_size(t_one, n, nworkers)
    if size < 1:
        raise StudyError(f"chunk_size must be at least 1, got {chunk_size}")
    starts = list(range(0, n, size))
    bar = _progress_bar(progress, n, t_one * n / nworkers)
    done: List[Dict[str, Any]] = []
    used = nworkers
    try:
        if client is not None:
            done = _run_dask(client, base_arm, plan, X, starts, size, bar)
        elif nworkers == 1 or len(starts) == 1 or t_one * n < LOCAL_PROCESS_SECONDS:
            used = 1
            for s in starts:
                done.append(_evaluate_chunk(base_arm, plan, s, X[s:s + size]))
                if bar is not None:
                    bar.update(len(done[-1]["reasons"]))
        else:
            used = min(nworkers, len(starts))
            done = _run_processes(used, base_arm, plan, X, starts, size, bar)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t_start
    done.sort(key=lambda r: r["start"])
    values = [v for r in done for v in r["values"]]
    reasons = [s for r in done for s in r["reasons"]]
    data: Dict[str, Any] = {"design": np.arange(n)}
    for j, p in enumerate(params):
        data[p.name] = X[:, j]
    for c in cols:
        if c in text:
            data[c] = [v.get(c, "") for v in values]
        else:
            data[c] = np.array([v.get(c, np.nan) for v in values], dtype=float)
    data["ok"] = np.array([not r for r in reasons], dtype=bool)
    data["reason"] = reasons
    df = pd.DataFrame(data)
    busy = float(sum(r["busy_s"] for r in done))
    df.attrs["study"] = {
        "where": "dask" if client is not None else "local",
        "designs": n,
        "wall_s": wall,
        "busy_s": busy,
        "chunks": len(starts),
        "chunk_size": size,
        "workers": used,
        "utilisation": busy / (wall * used) if wall > 0 else float("nan"),
        "seconds_per_design": wall / n if n else float("nan"),
        "seconds_one_design": t_one,
    }
    return df


def _run_processes(workers: int, base: Any, plan: _Plan, X: np.ndarray, starts: List[int], size: int,
                   bar: Any) -> List[Dict[str, Any]]:
    """The chunks on a pool of ``workers`` local processes (started fresh,
    "spawn": the native module's thread pool does not survive a fork)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as ex:
        futures = [ex.submit(_evaluate_chunk, base, plan, s, X[s:s + size]) for s in starts]
        return _gather(futures, as_completed, bar, lambda: [f.cancel() for f in futures])


def _run_dask(client: Any, base: Any, plan: _Plan, X: np.ndarray, starts: List[int], size: int, bar: Any) -> List[Dict[str, Any]]:
    """The chunks as Dask tasks: the base arm scattered to every worker once, one task per chunk."""
    from distributed import as_completed

    base_f = client.scatter(base, broadcast=True, hash=False)
    futures = [client.submit(_evaluate_chunk, base_f, plan, s, X[s:s + size], pure=False) for s in starts]
    return _gather(futures, as_completed, bar, lambda: client.cancel(futures))


def _gather(futures: List[Any], as_completed: Any, bar: Any, cancel: Any) -> List[Dict[str, Any]]:
    """The chunks' results as they complete (either executor's futures), the
    progress bar advanced per design; what is left is cancelled on the way out."""
    out = []
    try:
        for fut in as_completed(futures):
            r = fut.result()
            out.append(r)
            if bar is not None:
                bar.update(len(r["reasons"]))
    finally:
        cancel()
    return out


def optimize_design(*args: Any, **kwargs: Any) -> Any:
    """:func:`hydroarm.study_optimize.optimize_design` (scipy.optimize over a study's parameters)."""
    from .study_optimize import optimize_design as impl

    return impl(*args, **kwargs)
