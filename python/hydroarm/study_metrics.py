"""The metrics of a design study (:mod:`hydroarm.study`): functions of one arm to named numbers.

A metric is a name in :data:`METRICS` and its options. Each computes a few
values per design, the columns ``{label}.{key}`` of the study's table
(``label`` is the metric's name unless given):

``peak_force``
    ``{cylinder}``: the largest absolute force (N) of each cylinder along a
    trajectory; ``model = "rigid"`` (default: :meth:`hydroarm.Arm.inverse_dynamics`)
    or ``"hydraulic"`` (the rigid force plus friction,
    :meth:`hydroarm.Arm.hydraulic_inverse_dynamics`).
``peak_pressure``
    ``{cylinder}``: the largest pressure of the loaded chamber (Pa, absolute)
    of each cylinder along a trajectory; ``pump``: the pump's largest
    pressure (Pa); ``over_relief``: the number of states where a chamber is
    above its cylinder's relief pressure.
``min_transmission_angle``
    ``{triangle}`` and ``min``: the smallest acute transmission angle
    min(abs(μ), π − abs(μ)) (rad; π/2 is best, 0 a dead point) of each triangle
    (:attr:`hydroarm.Arm.triangle_names`) over the trajectory
    (``over = "trajectory"``, default) or over a grid of ``samples`` strokes
    per cylinder on the stroke box (``over = "strokes"``, slew 0; states that
    do not assemble are left out).
``workspace``
    ``max_reach``, ``max_height``, ``max_depth`` (m) and ``area`` (m², of the
    envelope) of the tool point's workspace in the arm's plane
    (:func:`hydroarm.workspace.workspace` with ``samples`` per stroke,
    default 15, and ``edge_samples``, default 101).
``lift_capacity``
    ``p{i}`` (kg): the rated lift capacity (ISO 10567,
    :meth:`hydroarm.Arm.lift_capacity`) at each of ``points`` = [[reach,
    height], …] (m), with ``slew`` (rad, default 0) and ``pitch`` (rad,
    default free); ``min``: the least of them.
``breakout_force``
    ``force`` (N, what the machine can apply, every limit counted),
    ``hydraulic`` (N, ISO 6015's calculated force) and ``limit`` (text) of
    :meth:`hydroarm.Arm.digging_force` with ``cylinder`` (name or index;
    default the last, the bucket's) and ``direction`` (+1 extends), at the
    pose ``q``, or at the pose that puts the tool point at ``target`` = [x,
    y, z] (m) with ``pitch`` (rad) (the solution nearest mid-travel), by
    default mid-travel of every stroke, slew 0.

Trajectories (option ``trajectory`` of the first three; ``samples``, default
1000, for the built-in ones):

- ``"paper"``: the paper's path in q (:func:`hydroarm.paper.fk_inputs` on
  [0, 10] s, exact rates): the same strokes for every design; an arm with the
  paper's coordinates only. The default for such arms.
- ``"paper_tool"``: the paper's tool-point path E(t) (:func:`hydroarm.paper.ik_path`),
  solved for each design by :meth:`hydroarm.Arm.ik_path`; the rates by
  central differences (:func:`hydroarm.trajectory.central_differences`).
- ``"demo"``: :func:`hydroarm.trajectory.demo_trajectory` of each design
  (a quintic move over the design's own stroke box, ``duration`` s). The
  default of the other arms.
- a dict ``{"t": […], "q": [[…], …]}``: q(t) given, the same for every
  design; or ``{"t": […], "targets": [[x, y, z], …], "pitches": […]}``
  (``pitches`` optional): tool-point targets, solved for each design. Rates
  by ``derivatives`` = ``"central"`` (default) or ``"spline"``.

A design for which a metric cannot be computed (a state that does not
assemble, a target out of reach) raises a ``ValueError`` (every
:class:`hydroarm.HydroarmError` is one); the study records its message as
the design's ``reason``. :func:`register` adds a metric.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Tuple

import numpy as np

__all__ = ["METRICS", "Metric", "MetricSpec", "register", "metric_spec", "trajectory_states"]

#: ``errors=`` for "raise the error of the lowest failing state" that takes
#: the batch path directly: an equal string that is not the interned
#: ``"raise"`` skips Arm's single-state fast path (documented in
#: :mod:`hydroarm.arm`), which a batch never takes anyway.
_RAISE = "".join(("rai", "se"))


class MetricError(ValueError):
    """A metric's options that do not fit (an unknown option, a wrong value); raised before a study starts."""


@dataclass(frozen=True)
class Metric:
    """A metric of :data:`METRICS`.

    Attributes:
        name: its name.
        options: every option with its default (``None``: required, or no default).
        keys: ``(arm, options) -> list of keys``: the columns it fills (the
            same for every design of one base arm).
        compute: ``(arm, options, cache) -> dict key -> float or str``;
            ``cache`` is a dict shared by the metrics of one design (e.g. a
            trajectory's states).
        text: the keys that hold text, not numbers.
    """

    name: str
    options: Dict[str, Any]
    keys: Callable[[Any, Dict[str, Any]], List[str]]
    compute: Callable[[Any, Dict[str, Any], Dict[str, Any]], Dict[str, Any]]
    text: Tuple[str, ...] = ()


#: Every metric by name.
METRICS: Dict[str, Metric] = {}


def register(metric: Metric) -> Metric:
    """Adds (or replaces) a metric of :data:`METRICS`; returns it."""
    METRICS[metric.name] = metric
    return metric


@dataclass(frozen=True)
class MetricSpec:
    """One metric of a study with its options (every option given, defaults
    filled in) and the :class:`Metric` itself, so that a worker process or a
    Dask worker runs the same functions (a metric registered in the calling
    process only, too)."""

    name: str
    label: str
    options_json: str  # the options as canonical JSON: hashable and picklable
    metric: Metric

    @property
    def options(self) -> Dict[str, Any]:
        return json.loads(self.options_json)


def metric_spec(spec: Any) -> MetricSpec:
    """A :class:`MetricSpec` from a name (``"workspace"``), a pair
    ``(name, {options})`` or a dict ``{"name": …, "label": …, option: …}``.

    Raises:
        MetricError: an unknown metric or option (the message lists the valid ones).
    """
    if isinstance(spec, MetricSpec):
        return spec
    if isinstance(spec, str):
        name, opts = spec, {}
    elif isinstance(spec, (tuple, list)) and len(spec) == 2 and isinstance(spec[0], str):
        name, opts = spec[0], dict(spec[1] or {})
    elif isinstance(spec, dict):
        opts = dict(spec)
        name = opts.pop("name", None)
        if not isinstance(name, str):
            raise MetricError(f"a metric as a dict needs a 'name' (one of {', '.join(METRICS)}), got {spec!r}")
    else:
        raise MetricError(f"a metric is a name, (name, options) or a dict with 'name'; got {spec!r}")
    if name not in METRICS:
        raise MetricError(f"unknown metric {name!r}; the metrics are: {', '.join(METRICS)}")
    m = METRICS[name]
    label = opts.pop("label", name)
    if not isinstance(label, str) or not label:
        raise MetricError(f"metric {name}: label must be a non-empty string, got {label!r}")
    unknown = [k for k in opts if k not in m.options]
    if unknown:
        raise MetricError(f"metric {name}: unknown option{'s' if len(unknown) > 1 else ''} "
                          f"{', '.join(map(repr, unknown))}; its options are: {', '.join(m.options) or 'none'}")
    full = dict(m.options)
    full.update(opts)
    try:
        text = json.dumps(_plain(full), sort_keys=True)
    except TypeError as e:
        raise MetricError(f"metric {name}: options must be numbers, strings, lists and dicts ({e})") from None
    return MetricSpec(name, label, text, m)


def _plain(x: Any) -> Any:
    """numpy arrays and scalars as lists and Python numbers (for JSON)."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    return x


# ------------------------------------------------------------------ trajectories

_FIXED: Dict[str, Tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def _derivatives(t: np.ndarray, q: np.ndarray, how: str) -> Tuple[np.ndarray, np.ndarray]:
    from .trajectory import central_differences, spline_derivatives

    if how == "central":
        return central_differences(t, q)
    if how == "spline":
        return spline_derivatives(t, q)
    raise MetricError(f"derivatives must be 'central' or 'spline', got {how!r}")


def _default_trajectory(arm: Any) -> str:
    from . import paper

    return "paper" if paper.has_paper_coordinates(arm) else "demo"


def check_trajectory(arm: Any, traj: Any) -> None:
    """Checks a trajectory option against the base arm before a study (MetricError)."""
    from . import paper

    if traj is None:
        return
    if isinstance(traj, str):
        if traj not in ("paper", "paper_tool", "demo"):
            raise MetricError(f"unknown trajectory {traj!r}; the built-in ones are: paper, paper_tool, demo "
                              "(or a dict with t and q, or t and targets)")
        if traj in ("paper", "paper_tool") and not paper.has_paper_coordinates(arm):
            raise MetricError(f"trajectory {traj!r} is the paper's path, for an arm with the paper's coordinates "
                              f"{paper.COORDINATES}; {arm.name!r} has {tuple(arm.coordinate_names)}")
        return
    if not isinstance(traj, dict) or "t" not in traj or (("q" in traj) == ("targets" in traj)):
        raise MetricError("a trajectory given as a dict needs 't' and either 'q' (one row of the arm's "
                          "coordinates per time) or 'targets' (one [x, y, z] per time)")
    t = np.asarray(traj["t"], dtype=float)
    rows = np.asarray(traj["q"] if "q" in traj else traj["targets"], dtype=float)
    width = arm.n if "q" in traj else 3
    if t.ndim != 1 or len(t) < 4 or rows.shape != (len(t), width):
        raise MetricError(f"trajectory: t must be (N,) with N >= 4 and {'q' if 'q' in traj else 'targets'} "
                          f"({len(t)}, {width}); got {t.shape} and {rows.shape}")
    unknown = [k for k in traj if k not in ("t", "q", "targets", "pitches")]
    if unknown:
        raise MetricError(f"trajectory: unknown key(s) {', '.join(unknown)}; the keys are t, q, targets, pitches")


def trajectory_states(arm: Any, opts: Dict[str, Any], cache: Dict[str, Any]) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(q, qd, qdd)``, each ``(N, n)``, of the metric options' trajectory for ``arm`` (see the module's text).

    A trajectory that is the same for every design (``"paper"``, a given q)
    is computed once per process; one solved per design once per design
    (``cache``).

    Raises:
        ReachError: a target of the path the design cannot reach.
    """
    from . import paper
    from .trajectory import demo_trajectory

    traj = opts.get("trajectory")
    if traj is None:
        traj = _default_trajectory(arm)
    samples = int(opts.get("samples") or 1000)
    how = opts.get("derivatives") or "central"
    key = json.dumps([traj, samples, how, opts.get("duration")], sort_keys=True)
    if key in cache:
        return cache[key]
    if traj == "paper" or (isinstance(traj, dict) and "q" in traj):
        if key not in _FIXED:
            if traj == "paper":
                t = np.linspace(0.0, float(paper.T_END), samples)
                _FIXED[key] = tuple(np.ascontiguousarray(a) for a in paper.fk_inputs(t))  # type: ignore[assignment]
            else:
                t = np.asarray(traj["t"], dtype=float)
                q = np.ascontiguousarray(traj["q"], dtype=float)
                _FIXED[key] = (q,) + _derivatives(t, q, how)  # type: ignore[assignment]
        out = _FIXED[key]
    elif traj == "demo":
        tr = demo_trajectory(arm, samples, opts.get("duration"))
        out = (tr.q, tr.qd, tr.qdd)
    else:
        if traj == "paper_tool":
            t = np.linspace(0.0, float(paper.T_END), samples)
            targets, pitches = paper.ik_path(t), None
        else:
            t = np.asarray(traj["t"], dtype=float)
            targets = np.asarray(traj["targets"], dtype=float)
            pitches = traj.get("pitches")
        q = arm.ik_path(targets, pitches=pitches)
        out = (q,) + _derivatives(t, q, how)
    cache[key] = out
    return out


def _cylinders(arm: Any, opts: Dict[str, Any]) -> List[int]:
    """Indices of the option ``cylinders`` (names or indices; default all)."""
    names = list(arm.cylinder_names)
    want = opts.get("cylinders")
    if want is None:
        return list(range(len(names)))
    if isinstance(want, (str, int)):
        want = [want]
    out = []
    for c in want:
        if isinstance(c, int) and not isinstance(c, bool) and -len(names) <= c < len(names):
            out.append(c % len(names))
        elif c in names:
            out.append(names.index(c))
        else:
            raise MetricError(f"cylinder {c!r} is not one of {arm.name}'s: {', '.join(names)} (or 0 … {len(names) - 1})")
    return out


# ------------------------------------------------------------------ the metrics

_TRAJ_OPTS = {"trajectory": None, "samples": 1000, "derivatives": "central", "duration": None}


def _peak_force_keys(arm: Any, o: Dict[str, Any]) -> List[str]:
    check_trajectory(arm, o["trajectory"])
    if o["model"] not in ("rigid", "hydraulic"):
        raise MetricError(f"peak_force: model must be 'rigid' or 'hydraulic', got {o['model']!r}")
    return [arm.cylinder_names[j] for j in _cylinders(arm, o)]


def _hydraulic(arm: Any, o: Dict[str, Any], cache: Dict[str, Any]) -> Dict[str, Any]:
    q, qd, qdd = trajectory_states(arm, o, cache)
    key = "hydraulic:" + json.dumps([o["trajectory"], o["samples"], o["derivatives"], o["duration"]])
    if key not in cache:
        cache[key] = arm.hydraulic_inverse_dynamics(q, qd, qdd, errors=_RAISE)
    return cache[key]


def _peak_force(arm: Any, o: Dict[str, Any], cache: Dict[str, Any]) -> Dict[str, Any]:
    cyl = _cylinders(arm, o)
    if o["model"] == "hydraulic":
        f = _hydraulic(arm, o, cache)["force"]
    else:
        q, qd, qdd = trajectory_states(arm, o, cache)
        f = arm.inverse_dynamics(q, qd, qdd, errors=_RAISE)[:, arm.n - arm.links:]
    peak = np.max(np.abs(f), axis=0)
    return {arm.cylinder_names[j]: float(peak[j]) for j in cyl}


register(Metric("peak_force", dict(_TRAJ_OPTS, cylinders=None, model="rigid"), _peak_force_keys, _peak_force))


def _peak_pressure_keys(arm: Any, o: Dict[str, Any]) -> List[str]:
    check_trajectory(arm, o["trajectory"])
    if not arm.has_hydraulics:
        raise MetricError(f"peak_pressure needs hydraulic data; {arm.name!r} has none (docs/model.md §10)")
    return [arm.cylinder_names[j] for j in _cylinders(arm, o)] + ["pump", "over_relief"]


def _peak_pressure(arm: Any, o: Dict[str, Any], cache: Dict[str, Any]) -> Dict[str, Any]:
    h = _hydraulic(arm, o, cache)
    peak = np.max(h["p_loaded"], axis=0)
    out: Dict[str, Any] = {arm.cylinder_names[j]: float(peak[j]) for j in _cylinders(arm, o)}
    out["pump"] = float(np.max(h["pump_pressure"]))
    out["over_relief"] = float(np.count_nonzero(np.any(h["over_relief"], axis=1)))
    return out


register(Metric("peak_pressure", dict(_TRAJ_OPTS, cylinders=None), _peak_pressure_keys, _peak_pressure))


def _mta_keys(arm: Any, o: Dict[str, Any]) -> List[str]:
    if o["over"] not in ("trajectory", "strokes"):
        raise MetricError(f"min_transmission_angle: over must be 'trajectory' or 'strokes', got {o['over']!r}")
    if o["over"] == "trajectory":
        check_trajectory(arm, o["trajectory"])
    return list(arm.triangle_names) + ["min"]


def _acute(mu: np.ndarray) -> np.ndarray:
    a = np.abs(mu)
    return np.minimum(a, math.pi - a)


def _mta(arm: Any, o: Dict[str, Any], cache: Dict[str, Any]) -> Dict[str, Any]:
    if o["over"] == "trajectory":
        q = trajectory_states(arm, o, cache)[0]
        mu = arm.transmission_angles(q, errors=_RAISE)
    else:
        from .workspace import _full_q, stroke_box

        m = int(o["stroke_samples"])
        box = stroke_box(arm)
        axes = [np.linspace(lo, hi, m) for lo, hi in box]
        s = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, arm.links)
        mu, status = arm.transmission_angles(_full_q(arm, s), errors="nan")
        mu = mu[np.asarray(status) == ""]
        if len(mu) == 0:
            raise ValueError("min_transmission_angle: no state of the stroke grid assembles")
    low = np.min(_acute(mu), axis=0)
    out = {name: float(v) for name, v in zip(arm.triangle_names, low)}
    out["min"] = float(np.min(low))
    return out


register(Metric("min_transmission_angle", dict(_TRAJ_OPTS, over="trajectory", stroke_samples=11), _mta_keys, _mta))


def _workspace_keys(arm: Any, o: Dict[str, Any]) -> List[str]:
    if int(o["samples"]) < 2 or int(o["edge_samples"]) < 2:
        raise MetricError("workspace: samples and edge_samples must be at least 2")
    return ["max_reach", "max_height", "max_depth", "area"]


def _workspace(arm: Any, o: Dict[str, Any], cache: Dict[str, Any]) -> Dict[str, Any]:
    from .workspace import workspace

    ws = workspace(arm, samples=int(o["samples"]), edge_samples=int(o["edge_samples"]))
    x, z = ws.boundary[:, 0], ws.boundary[:, 1]
    area = 0.5 * abs(float(np.sum(x[:-1] * z[1:] - x[1:] * z[:-1])))
    out = {k: float(ws.extremes[k]["value"]) for k in ("max_reach", "max_height", "max_depth")}
    out["area"] = area
    return out


register(Metric("workspace", {"samples": 15, "edge_samples": 101}, _workspace_keys, _workspace))


def _lift_keys(arm: Any, o: Dict[str, Any]) -> List[str]:
    pts = o["points"]
    try:
        p = np.asarray(pts, dtype=float)
    except (TypeError, ValueError):
        p = np.zeros((0, 0))
    if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0 or not np.all(np.isfinite(p)):
        raise MetricError(f"lift_capacity: points must be [[reach, height], …] in m, got {pts!r}")
    return [f"p{i}" for i in range(len(p))] + ["min"]


def _lift(arm: Any, o: Dict[str, Any], cache: Dict[str, Any]) -> Dict[str, Any]:
    p = np.asarray(o["points"], dtype=float)
    slew, pitch = float(o["slew"]), o["pitch"]
    r, status = arm.lift_capacity(p[:, 0], p[:, 1], slew=slew, pitch=pitch, errors="nan")
    bad = [i for i, s in enumerate(np.asarray(status).reshape(-1)) if s]
    if bad:
        i = bad[0]
        where = f"point {i} (reach {p[i, 0]:g} m, height {p[i, 1]:g} m)"
        try:  # the failing point alone, for its error's message
            arm.lift_capacity(p[i, 0], p[i, 1], slew=slew, pitch=pitch, errors=_RAISE)
        except ValueError as e:
            raise type(e)(f"{where}: {e}") from None
        raise ValueError(f"{where}: {status[i]}")
    cap = np.asarray(r["capacity"], dtype=float)
    out = {f"p{i}": float(c) for i, c in enumerate(cap)}
    out["min"] = float(np.min(cap))
    return out


register(Metric("lift_capacity", {"points": None, "slew": 0.0, "pitch": None}, _lift_keys, _lift))


def _breakout_keys(arm: Any, o: Dict[str, Any]) -> List[str]:
    if o["cylinder"] is not None:
        _cylinders(arm, {"cylinders": [o["cylinder"]]})
    if o["direction"] not in (1, -1):
        raise MetricError(f"breakout_force: direction must be 1 (extend) or -1 (retract), got {o['direction']!r}")
    if o["q"] is not None and o["target"] is not None:
        raise MetricError("breakout_force: give the pose q or the tool point target (with pitch), not both")
    if o["q"] is not None and np.shape(o["q"]) != (arm.n,):
        raise MetricError(f"breakout_force: q needs {arm.n} numbers ({', '.join(arm.coordinate_names)})")
    if o["target"] is not None and np.shape(o["target"]) != (3,):
        raise MetricError("breakout_force: target is the tool point [x, y, z] in m")
    return ["force", "hydraulic", "limit"]


def _mid_pose(arm: Any) -> np.ndarray:
    from .workspace import _full_q, stroke_box

    box = stroke_box(arm)
    return _full_q(arm, 0.5 * (box[:, 0] + box[:, 1]))[0]


def _breakout(arm: Any, o: Dict[str, Any], cache: Dict[str, Any]) -> Dict[str, Any]:
    if o["q"] is not None:
        q = np.asarray(o["q"], dtype=float)
    elif o["target"] is not None:
        q = arm.ik_near(np.asarray(o["target"], dtype=float), _mid_pose(arm), o["pitch"], errors=_RAISE)
    else:
        q = _mid_pose(arm)
    cyl = arm.links - 1 if o["cylinder"] is None else _cylinders(arm, {"cylinders": [o["cylinder"]]})[0]
    r = arm.digging_force(q, cyl, direction=int(o["direction"]), errors=_RAISE)
    return {"force": float(r["force"]), "hydraulic": float(r["hydraulic"]), "limit": str(r["limit"])}


register(Metric("breakout_force", {"cylinder": None, "direction": 1, "q": None, "target": None, "pitch": None},
                _breakout_keys, _breakout, text=("limit",)))
