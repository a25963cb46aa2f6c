"""Designers' maps of an arm: force, pressure and pin-load maps over its plane,
load charts (lift capacity, ISO 10567) and digging-force curves (ISO 6015).

Every number of the model comes from :class:`hydroarm.Arm`: the maps from
:meth:`~hydroarm.Arm.ik`, :meth:`~hydroarm.Arm.hydraulic_inverse_dynamics`
(or :meth:`~hydroarm.Arm.gravity` without hydraulic data),
:meth:`~hydroarm.Arm.pin_forces` and :meth:`~hydroarm.Arm.transmission_angles`
at rest; the load charts from ``Arm.lift_capacity``; the digging curves from
``Arm.digging_force``. What is here is the grid, the choice of one IK
solution per point, the maxima and the CSV files.

Grids: ``reach`` ``(R,)`` (m, the tool point's distance from the slew axis,
or x for a fixed base) and ``height`` ``(H,)`` (m, above the world origin:
the foot of the slew axis). Every map array is ``(H, R)`` (a row per
height, a column per reach, as ``matplotlib``'s ``contourf(reach, height,
Z)`` takes it), with trailing axes where a point has several values.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .errors import OptionError
from .workspace import Workspace, stroke_box, workspace as _workspace

__all__ = [
    "SLEWS",
    "carrier_of",
    "ForceMap",
    "LoadChart",
    "DiggingCurve",
    "force_map",
    "load_chart",
    "digging_curves",
    "write_force_map_csv",
    "write_load_chart_csv",
    "write_digging_csv",
]

#: The default slew angles of a load chart (rad, the arm plane's angle in the
#: carrier's frame): over the front and over the (left) side.
SLEWS: Dict[str, float] = {"front": 0.0, "side": math.pi / 2}

#: Pitches (rad) tried per point where the pitch is free (three links): a
#: coarse sweep, then a pattern search around the best.
_PITCH_SWEEP = 48
_PITCH_ROUNDS = 6

Progress = Optional[Callable[[int], Any]]
#: Points per native call of a load chart with a progress bar.
_BLOCK = 4096


def carrier_of(arm: Any) -> Optional[Dict[str, Any]]:
    """The arm's carrier (the description's ``[carrier]``: mass, com, tipping
    lines, ground friction) as ``Arm.carrier`` gives it, or ``None``."""
    c = getattr(arm, "carrier", None)
    return c() if callable(c) else c


def _option_error(name: str, value: Any, message: str) -> OptionError:
    err = OptionError(message)
    err.name, err.value = name, repr(value)
    return err


def _axis(v: Any, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.size < 1 or not np.all(np.isfinite(a)):
        raise _option_error(name, v, f"{name} must be one or more finite numbers (m), got {v!r}")
    return a


def _plane(arm: Any, ws: Optional[Workspace]) -> Tuple[Workspace, float, np.ndarray]:
    """The workspace, the side of the slew axis the arm works on (:func:`_side`)
    and the envelope in (reach, height): ρ · side, h."""
    ws = ws if ws is not None else _workspace(arm)
    side = _side(arm, ws)
    return ws, side, ws.boundary * np.array([side, 1.0])


# ------------------------------------------------------------------ force map

@dataclass
class ForceMap:
    """Holding forces, chamber pressures, pin loads and transmission angles
    over a reach × height grid at rest with a payload (:func:`force_map`).

    Every array is ``(H, R)`` (then a trailing axis), NaN where the point is
    not reachable (``reachable`` False) or the arm cannot take the pose.

    Attributes:
        arm_name: the arm's name.
        reach, height: ``(R,)``, ``(H,)`` the grid's axes, m.
        slew: the direction of the tool point from the slew axis, rad.
        payload: the payload at the tool point, kg.
        pitch: the tool pitch asked for (rad), or ``None`` (free; see :func:`force_map`).
        cylinders, pins, triangles: the names along the trailing axes of the
            per-cylinder arrays, of ``pin_load``'s keys and of ``mu``.
        q: ``(H, R, n)`` the pose at each point (rad, m).
        tool_pitch: ``(H, R)`` its tool pitch, rad.
        force: ``(H, R, K)`` each cylinder's holding force, N (positive pushes:
            cap side loaded).
        p_a, p_b: ``(H, R, K)`` the chamber pressures, Pa absolute, meter-in
            holding (docs/model.md §10.3); NaN without hydraulic data.
        p_loaded: ``(H, R, K)`` the loaded chamber's pressure, Pa.
        loaded_chamber: ``(H, R, K)`` ``"a"``, ``"b"`` (``""`` unreachable).
        pressure_ratio: ``(H, R, K)`` ``p_loaded`` over the relief pressure.
        relief: ``(K,)`` relief pressures, Pa (NaN without hydraulic data).
        pin_load: pin name → ``(H, R)`` the magnitude of the pin's force, N.
        mu: ``(H, R, T)`` transmission angles, rad (docs/model.md §3.2).
        reachable: ``(H, R)`` bool.
        status: ``(H, R)`` ``""`` or the name of the error at that point
            (``"ReachError"`` where IK found no pose).
        boundary: ``(B, 2)`` the workspace envelope in the plane (reach, height), m.
    """

    arm_name: str
    reach: np.ndarray
    height: np.ndarray
    slew: float
    payload: float
    pitch: Optional[float]
    cylinders: Tuple[str, ...]
    pins: Tuple[str, ...]
    triangles: Tuple[str, ...]
    q: np.ndarray
    tool_pitch: np.ndarray
    force: np.ndarray
    p_a: np.ndarray
    p_b: np.ndarray
    p_loaded: np.ndarray
    loaded_chamber: np.ndarray
    pressure_ratio: np.ndarray
    relief: np.ndarray
    pin_load: Dict[str, np.ndarray]
    mu: np.ndarray
    reachable: np.ndarray
    status: np.ndarray
    boundary: np.ndarray


def _side(arm: Any, ws: Workspace) -> float:
    """+1 if the arm works in front of the slew axis (its plane's ρ > 0 at
    maximum reach), −1 behind it (the paper's arm)."""
    return 1.0 if ws.extremes["max_reach"]["x"] >= 0 else -1.0


def _targets(arm: Any, R: np.ndarray, H: np.ndarray, slew: float, side: float) -> np.ndarray:
    """World targets (N, 3): the tool point at ``reach`` from the slew axis in
    the direction ``slew`` (a fixed base: along x on the arm's side), at ``height``."""
    if arm.slews:
        return np.column_stack([R * math.cos(slew), R * math.sin(slew), H])
    return np.column_stack([side * R, np.zeros_like(R), H])


def _plane_angle(arm: Any, slew: float, side: float) -> float:
    """The arm plane's slew angle that puts the tool point in the direction
    ``slew``: the same for an arm that works in front of its slew axis, turned
    half round for one that works behind it."""
    return slew if side > 0 else slew + math.pi


def _mid(arm: Any, slew: float) -> np.ndarray:
    """q at the slew angle with every stroke at mid-travel (of :func:`stroke_box`)."""
    q = np.zeros(arm.n)
    if arm.slews:
        q[0] = slew
    q[arm.n - arm.links:] = stroke_box(arm).mean(axis=1)
    return q


def _stroke_cost(arm: Any, Q: np.ndarray) -> np.ndarray:
    """Σ over the strokes of ((d − mid) / half-travel)²: 0 at mid-travel, K at a
    corner of the stroke box; NaN rows give inf."""
    box = stroke_box(arm)
    mid, half = box.mean(axis=1), 0.5 * (box[:, 1] - box[:, 0])
    c = np.sum(((Q[..., arm.n - arm.links:] - mid) / half) ** 2, axis=-1)
    return np.where(np.isnan(c), np.inf, c)


def _solve(arm: Any, T: np.ndarray, pitch: Any, slew: float) -> Tuple[np.ndarray, np.ndarray]:
    """The IK solution nearest mid-travel (:meth:`hydroarm.Arm.ik_near`) of
    each target, kept if its plane is at the slew angle ``slew`` (not turned
    half round): ``(q (N, n), cost (N,))``, NaN / inf where there is none."""
    q, _ = arm.ik_near(T, _mid(arm, slew), pitch, errors="nan")
    q = np.asarray(q, dtype=float).reshape(len(T), arm.n)
    if arm.slews:
        q[~(np.cos(q[:, 0] - slew) > 0.0)] = np.nan
    return q, _stroke_cost(arm, q)


def _poses(arm: Any, R: np.ndarray, H: np.ndarray, slew: float, pitch: Optional[float],
           side: float) -> np.ndarray:
    """One pose per plane point (N, n), NaN where none (see :func:`force_map`)."""
    T = _targets(arm, R, H, slew, side)
    slew = _plane_angle(arm, slew, side)
    if pitch is not None or arm.links != 3:
        return _solve(arm, T, pitch, slew)[0]
    # three links, pitch free: the closed form over a sweep of pitches, then
    # a pattern search on each point's pitch for the strokes nearest mid-travel
    N = len(T)
    sweep = np.linspace(-math.pi, math.pi, _PITCH_SWEEP, endpoint=False)
    q, cost = _solve(arm, np.repeat(T, len(sweep), axis=0), np.tile(sweep, N), slew)
    cost = cost.reshape(N, len(sweep))
    j = np.argmin(cost, axis=1)
    best_cost = cost[np.arange(N), j]
    best_q = q.reshape(N, len(sweep), arm.n)[np.arange(N), j]
    best_p = sweep[j]
    h = 2 * math.pi / _PITCH_SWEEP
    live = np.nonzero(np.isfinite(best_cost))[0]
    for _ in range(_PITCH_ROUNDS):
        h *= 0.5
        if len(live) == 0:
            break
        for sign in (-1.0, 1.0):
            p = best_p[live] + sign * h
            qn, cn = _solve(arm, T[live], p, slew)
            better = cn < best_cost[live]
            idx = live[better]
            best_cost[idx], best_q[idx], best_p[idx] = cn[better], qn[better], p[better]
    return best_q


def force_map(arm: Any, reach: Any, height: Any, *, payload: float = 0.0, slew: float = 0.0,
              pitch: Optional[float] = None, workspace: Optional[Workspace] = None,
              progress: Progress = None) -> ForceMap:
    """Holding forces, chamber pressures, pin loads and transmission angles
    over the grid ``reach`` × ``height`` in the arm's plane, at rest
    (q̇ = q̈ = 0) with ``payload`` kg at the tool point.

    The pose at each point: the IK solution nearest mid-travel
    (:meth:`hydroarm.Arm.ik_near` from every stroke at mid-travel) with the
    tool point at ``reach`` from the slew axis in the direction ``slew`` (as
    ``Arm.lift_capacity``'s: 0 over the front of the carrier, π/2 over its
    left side), at ``height``. The arm's plane is at ``slew`` for an arm that
    works in front of its slew axis (the excavator, the crane) and turned
    half round for one that works behind it (the paper's arm, whose tool is
    behind its column: over slew 0 its plane would be at π, outside its slew
    limits, so that map is empty; take ``slew=math.pi``).

    With ``pitch`` the tool pitch is fixed; without it (``None``), for three
    links, the pitch is free and chosen to put the strokes nearest mid-travel
    (the least Σ ((d − mid) / half-travel)²): a sweep of 48 pitches over
    (−π, π] in closed form, then a pattern search of 6 halvings (to 0.12°).
    For one or two links the pitch follows from the point; four or more
    links take damped least squares from mid-travel.

    The forces are :meth:`hydroarm.Arm.hydraulic_inverse_dynamics` at
    ``(q, 0, 0)`` of ``arm.with_payload(payload)`` (its ``force`` is then the
    gravity force plus zero friction), or :meth:`hydroarm.Arm.gravity` for an
    arm without hydraulic data (the pressures NaN); the pins' loads are the
    magnitudes of :meth:`hydroarm.Arm.pin_forces` at rest.

    Args:
        arm: a :class:`hydroarm.Arm`.
        reach: ``(R,)`` m, distances from the slew axis (> 0 in front).
        height: ``(H,)`` m.
        payload: kg (≥ 0), replacing any payload of the description.
        slew: the direction of the tool point from the slew axis, rad
            (ignored by a fixed-base arm).
        pitch: the tool pitch, rad (three or more links), or ``None``.
        workspace: the :func:`hydroarm.workspace.workspace` of the arm, if
            already computed (for ``boundary``).
        progress: called with a count of grid points as they are done.

    Raises:
        OptionError: a non-finite grid or slew, a negative payload.
    """
    R1, H1 = _axis(reach, "reach"), _axis(height, "height")
    if not math.isfinite(float(slew)):
        raise _option_error("slew", slew, f"slew must be a finite angle (rad), got {slew!r}")
    if not (payload >= 0 and math.isfinite(payload)):
        raise _option_error("payload", payload, f"payload must be a finite mass ≥ 0 (kg), got {payload!r}")
    ws, side, boundary = _plane(arm, workspace)
    Rg, Hg = np.meshgrid(R1, H1)
    shape = Rg.shape
    loaded = arm.with_payload(float(payload))
    rows = []
    for i in range(shape[0]):  # by rows of the grid, for the progress bar
        rows.append(_poses(arm, Rg[i], Hg[i], float(slew), pitch, side))
        if progress is not None:
            progress(shape[1])
    q = np.concatenate(rows)
    ok = ~np.isnan(q[:, 0])
    K = loaded.links
    N = len(q)
    nan = lambda *tail: np.full((N,) + tail, np.nan)  # noqa: E731
    force, p_a, p_b, p_loaded, ratio = nan(K), nan(K), nan(K), nan(K), nan(K)
    chamber = np.full((N, K), "", dtype="<U1")
    status = np.where(ok, "", "ReachError").astype(object)
    pins = loaded._pin_keys()
    tri = tuple(loaded.triangle_names)
    pin_load = {p: nan() for p in pins}
    mu = nan(len(tri))
    tool_pitch = nan()
    relief = np.full(K, np.nan)
    idx = np.nonzero(ok)[0]
    if len(idx):
        qs = q[idx]
        zero = np.zeros_like(qs)
        if loaded.has_hydraulics:
            relief = np.asarray(loaded.relief_pressures, dtype=float)
            h, st = loaded.hydraulic_inverse_dynamics(qs, zero, zero, errors="nan")
            force[idx], p_a[idx], p_b[idx], p_loaded[idx] = h["force"], h["p_a"], h["p_b"], h["p_loaded"]
            chamber[idx] = h["loaded_chamber"]
            ratio[idx] = h["p_loaded"] / relief
        else:
            g, st = loaded.gravity(qs, errors="nan")
            force[idx] = g[:, loaded.n - K:]
        status[idx] = np.asarray(st, dtype=object)
        pf, _ = loaded.pin_forces(qs, zero, zero, errors="nan")
        for p in pins:
            pin_load[p][idx] = np.linalg.norm(pf[p], axis=-1)
        mu[idx], _ = loaded.transmission_angles(qs, errors="nan")
        tool_pitch[idx], _ = loaded.tool_pitch(qs, errors="nan")
    reachable = ok & (status == "")
    return ForceMap(
        arm_name=arm.name, reach=R1, height=H1, slew=float(slew), payload=float(payload), pitch=pitch,
        cylinders=tuple(arm.cylinder_names), pins=tuple(pins), triangles=tri,
        q=q.reshape(shape + (arm.n,)), tool_pitch=tool_pitch.reshape(shape), force=force.reshape(shape + (K,)),
        p_a=p_a.reshape(shape + (K,)), p_b=p_b.reshape(shape + (K,)), p_loaded=p_loaded.reshape(shape + (K,)),
        loaded_chamber=chamber.reshape(shape + (K,)), pressure_ratio=ratio.reshape(shape + (K,)), relief=relief,
        pin_load={p: v.reshape(shape) for p, v in pin_load.items()}, mu=mu.reshape(shape + (len(tri),)),
        reachable=reachable.reshape(shape), status=status.astype(str).reshape(shape),
        boundary=boundary,
    )


# ------------------------------------------------------------------ load chart

@dataclass
class LoadChart:
    """Lift capacities over a reach × height grid, per slew angle (:func:`load_chart`).

    Attributes:
        arm_name: the arm's name.
        reach, height: ``(R,)``, ``(H,)`` the grid's axes, m.
        pitch: the tool pitch asked for (rad), or ``None`` (free: the one that
            maximises the rated capacity).
        slews: name → slew angle, rad (e.g. ``{"front": 0, "side": π/2}``).
        results: name → the dict of ``Arm.lift_capacity`` over the grid,
            arrays ``(H, R)`` (``q`` ``(H, R, n)``): ``capacity`` (rated,
            ISO 10567: min(0.87 hydraulic, 0.75 tipping)), ``hydraulic``,
            ``tipping`` (kg), ``rated_by``, ``cylinder`` (index, −1 none),
            ``chamber`` (``"a"`` cap side, ``"b"`` rod side), ``line``,
            ``pitch``, ``q``, and ``error`` (``""`` or the error's class
            name where the point failed: out of reach).
        cylinders: the cylinders' names (``cylinder``'s indices).
        has_carrier: whether the arm has a carrier (tipping is a limit).
        boundary: ``(B, 2)`` the workspace envelope in the plane, m.
    """

    arm_name: str
    reach: np.ndarray
    height: np.ndarray
    pitch: Optional[float]
    slews: Dict[str, float]
    results: Dict[str, Dict[str, np.ndarray]]
    cylinders: Tuple[str, ...]
    has_carrier: bool
    boundary: np.ndarray

    def binding(self, name: str) -> np.ndarray:
        """``(H, R)`` str: what binds the rated capacity at each point of
        chart ``name``: ``"tipping:<line>"`` or ``"<cylinder> <chamber>"``
        (e.g. ``"boom_cylinder A"``); ``""`` where unreachable, and
        ``"hydraulic"`` where the hydraulic capacity binds with no relief
        limit named (a stroke or dead-point limit: the capacity is 0)."""
        return binding_labels(self.results[name], self.cylinders)

    def maxima(self, name: str) -> Dict[str, Any]:
        """The largest rated capacity of chart ``name`` (kg) and where
        (``reach``, ``height``, m), with its binding limit; NaN if no point
        is reachable."""
        c = self.results[name]["capacity"]
        if not np.any(np.isfinite(c)):
            return {"capacity": math.nan, "reach": math.nan, "height": math.nan, "binding": ""}
        i, j = np.unravel_index(int(np.nanargmax(c)), c.shape)
        return {"capacity": float(c[i, j]), "reach": float(self.reach[j]), "height": float(self.height[i]),
                "binding": str(self.binding(name)[i, j])}


def binding_labels(res: Dict[str, np.ndarray], cylinders: Sequence[str]) -> np.ndarray:
    """The binding limit of each point of a ``lift_capacity`` result as a label
    (see :meth:`LoadChart.binding`)."""
    rated = np.asarray(res["rated_by"]).astype(str)
    cyl = np.asarray(res["cylinder"]).astype(int)
    chamber = np.asarray(res["chamber"]).astype(str)
    line = np.asarray(res["line"]).astype(str)
    names = np.array(list(cylinders) + [""], dtype=object)
    chamber = np.char.upper(chamber)  # the label says A (cap side) or B (rod side)
    hyd = np.where(cyl >= 0, names[np.where(cyl >= 0, cyl, len(cylinders))] + " " + chamber.astype(object),
                   "hydraulic")
    out = np.where(rated == "tipping", "tipping:" + line.astype(object), hyd)
    out = np.where(np.isfinite(np.asarray(res["capacity"], dtype=float)), out, "")
    return out.astype(str)


def _unpack(res: Any) -> Tuple[Dict[str, np.ndarray], Optional[np.ndarray]]:
    """A native batch result with ``errors="nan"``: the dict and the status
    (``(result, status)`` or a dict with an ``error`` entry)."""
    if isinstance(res, tuple) and len(res) == 2 and isinstance(res[0], dict):
        return res[0], np.asarray(res[1])
    return res, (None if "error" not in res else np.asarray(res["error"]))


def load_chart(arm: Any, reach: Any, height: Any, *, slews: Optional[Dict[str, float]] = None,
               pitch: Optional[float] = None, workspace: Optional[Workspace] = None,
               progress: Progress = None) -> LoadChart:
    """The load chart: ``Arm.lift_capacity`` over the grid ``reach`` ×
    ``height`` (``errors="nan"``: NaN where unreachable) for each slew angle
    of ``slews`` (default :data:`SLEWS`: over the front, 0, and over the
    side, π/2; a fixed-base arm has one chart, ``"front"``).

    Per point: the rated capacity (ISO 10567: min(0.87 hydraulic, 0.75
    tipping), kg), the hydraulic capacity (the largest extra point mass at
    the tool point that every cylinder holds within its relief pressure,
    within the stroke limits and the dead-point margin), the tipping load
    (inf without a carrier) and what binds (:meth:`LoadChart.binding`).

    Args:
        arm: a :class:`hydroarm.Arm`.
        reach, height: ``(R,)``, ``(H,)`` m.
        slews: name → slew angle (rad).
        pitch: the tool pitch (rad), or ``None``: free, the one that
            maximises the rated capacity (the core's choice).
        workspace: the arm's :func:`hydroarm.workspace.workspace`, if computed.
        progress: called with a count of grid points as they are done.

    Raises:
        OptionError: a non-finite grid.
    """
    R1, H1 = _axis(reach, "reach"), _axis(height, "height")
    if slews is None:
        slews = dict(SLEWS) if arm.slews else {"front": 0.0}
    results: Dict[str, Dict[str, np.ndarray]] = {}
    # the whole grid in one batch, or, for the progress bar, in blocks of rows
    # of at least _BLOCK points (a batch that large runs on the module's pool)
    per = len(H1) if progress is None else max(1, -(-_BLOCK // len(R1)))
    for name, s in slews.items():
        blocks: List[Dict[str, np.ndarray]] = []
        for i0 in range(0, len(H1), per):
            Hb = H1[i0:i0 + per]
            res, status = _unpack(arm.lift_capacity(R1[None, :], Hb[:, None], slew=float(s), pitch=pitch,
                                                    errors="nan"))
            block = {k: np.asarray(v) for k, v in res.items()}
            if status is not None:
                block["error"] = np.asarray(status).astype(str)
            blocks.append(block)
            if progress is not None:
                progress(len(R1) * len(Hb))
        results[name] = {k: np.concatenate([b[k] for b in blocks]) for k in blocks[0]}
    return LoadChart(arm_name=arm.name, reach=R1, height=H1, pitch=pitch, slews=dict(slews), results=results,
                     cylinders=tuple(arm.cylinder_names), has_carrier=carrier_of(arm) is not None,
                     boundary=_plane(arm, workspace)[2])


# --------------------------------------------------------------- digging forces

@dataclass
class DiggingCurve:
    """One digging force over its cylinder's stroke (:func:`digging_curves`).

    Attributes:
        kind: ``"bucket"`` (breakout force, the last link's cylinder) or
            ``"stick"`` (tearout force, the cylinder before it).
        cylinder: the digging cylinder's name; ``index`` its index.
        direction: +1 the cylinder extends (cap side at relief), −1 retracts.
        stroke: ``(S,)`` the digging cylinder's stroke, m.
        q: ``(S, n)`` the poses (the other coordinates fixed).
        tool: ``(S, 3)`` the tool point, m.
        hydraulic: ``(S,)`` ISO 6015's calculated force at the tool point, N:
            the relief force over the tool point's speed per unit stroke rate.
        force: ``(S,)`` the force the machine can apply there, N: the least of
            ``hydraulic`` and the holding, tipping and slipping limits.
        limit: ``(S,)`` what binds ``force``: ``"hydraulic"``,
            ``"holding:<cylinder>"``, ``"tipping:<line>"``, ``"slipping"``
            (``""`` where the pose fails).
        force_direction: ``(S, 3)`` the unit vector of the force on the soil.
        error: ``(S,)`` ``""`` or the error at that pose.
    """

    kind: str
    cylinder: str
    index: int
    direction: int
    stroke: np.ndarray
    q: np.ndarray
    tool: np.ndarray
    hydraulic: np.ndarray
    force: np.ndarray
    limit: np.ndarray
    force_direction: np.ndarray
    error: np.ndarray
    maxima: Dict[str, Dict[str, Any]] = field(default_factory=dict)


def _curve_maxima(c: DiggingCurve) -> Dict[str, Dict[str, Any]]:
    out: Dict[str, Dict[str, Any]] = {}
    for key in ("hydraulic", "force"):
        v = getattr(c, key)
        if not np.any(np.isfinite(v)):
            out[key] = {"value": math.nan, "stroke": math.nan, "tool": [math.nan] * 3, "limit": ""}
            continue
        i = int(np.nanargmax(v))
        out[key] = {"value": float(v[i]), "stroke": float(c.stroke[i]), "tool": c.tool[i].tolist(),
                    "limit": str(c.limit[i]), "index": i}
    return out


def digging_curves(arm: Any, *, q: Optional[Any] = None, samples: int = 41, direction: int = 1,
                   progress: Progress = None) -> List[DiggingCurve]:
    """The digging forces of ISO 6015 over the digging cylinders' strokes:
    the bucket's breakout force (the last link's cylinder) and the stick's
    tearout force (the cylinder before it; none for a one-link arm), each by
    ``Arm.digging_force`` with the cylinder at relief.

    Each digging cylinder's stroke runs over ``samples`` values across its
    :func:`hydroarm.workspace.stroke_box` interval (ends included), every
    other coordinate at ``q`` (default: the slew at 0 and every stroke at
    mid-travel). Poses the arm cannot take (a dead point) are NaN. The
    maxima (:attr:`DiggingCurve.maxima`) are over the samples: ISO 6015
    reports the largest calculated force (``hydraulic``); ``force`` is the
    largest the machine can apply after the other limits.

    Args:
        arm: a :class:`hydroarm.Arm`.
        q: ``(n,)`` the pose of the other coordinates.
        samples: strokes per curve (≥ 2).
        direction: +1 the digging cylinder extends (cap side at relief; the
            curl and crowd of an excavator whose cylinders sit above their
            links, as the compact excavator's do), −1 it retracts.
        progress: called with a count of poses as they are done.

    Raises:
        OptionError: ``samples`` < 2, a ``direction`` other than ±1, a ``q``
            of the wrong length.
    """
    if int(samples) < 2:
        raise _option_error("samples", samples, f"samples must be at least 2, got {samples!r}")
    if direction not in (1, -1):
        raise _option_error("direction", direction, f"direction must be +1 or -1, got {direction!r}")
    box = stroke_box(arm)
    k, n = arm.links, arm.n
    if q is None:
        q0 = np.zeros(n)
        q0[n - k:] = box.mean(axis=1)
    else:
        q0 = np.asarray(q, dtype=float).reshape(-1)
        if q0.shape != (n,):
            raise _option_error("q", q, f"q needs {n} numbers ({', '.join(arm.coordinate_names)}), got {q0.size}")
    kinds = [("bucket", k - 1)] + ([("stick", k - 2)] if k >= 2 else [])
    out: List[DiggingCurve] = []
    for kind, j in kinds:
        stroke = np.linspace(box[j, 0], box[j, 1], int(samples))
        Q = np.tile(q0, (len(stroke), 1))
        Q[:, n - k + j] = stroke
        res, status = _unpack(arm.digging_force(Q, j, direction=direction, errors="nan"))
        err = np.full(len(stroke), "", dtype=object) if status is None else np.asarray(status).astype(object)
        c = DiggingCurve(
            kind=kind, cylinder=arm.cylinder_names[j], index=j, direction=direction, stroke=stroke, q=Q,
            tool=np.asarray(res["tool"], dtype=float).reshape(len(stroke), 3),
            hydraulic=np.asarray(res["hydraulic"], dtype=float).reshape(-1),
            force=np.asarray(res["force"], dtype=float).reshape(-1),
            limit=np.asarray(res["limit"]).astype(str).reshape(-1),
            force_direction=np.asarray(res["direction"], dtype=float).reshape(len(stroke), 3),
            error=err.astype(str),
        )
        c.maxima = _curve_maxima(c)
        out.append(c)
        if progress is not None:
            progress(len(stroke))
    return out


# ------------------------------------------------------------------ CSV files

def _fmt(v: Any) -> str:
    if isinstance(v, (str, np.str_)):
        return str(v)
    return "%.15g" % float(v)


def _write(path: str, header: Sequence[str], columns: Sequence[np.ndarray]) -> str:
    cols = [np.asarray(c).reshape(-1) for c in columns]
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for row in zip(*cols):
            w.writerow([_fmt(v) for v in row])
    return path


def _q_header(arm: Any) -> List[str]:
    from .columns import coordinate_columns

    return coordinate_columns(arm)


def _grid(R: np.ndarray, H: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    Rg, Hg = np.meshgrid(R, H)
    return Rg.reshape(-1), Hg.reshape(-1)


def write_force_map_csv(fm: ForceMap, arm: Any, path: str) -> str:
    """Writes a :class:`ForceMap`, a row per grid point (heights outer, reaches
    inner): ``reach_m, height_m, reachable`` (1/0), q, ``tool_pitch_rad``, per
    cylinder ``{c}_force_N, {c}_p_a_Pa, {c}_p_b_Pa, {c}_loaded_chamber,
    {c}_pressure_ratio_1``, per pin ``{pin}_load_N``, per triangle
    ``{triangle}_mu_rad``, ``status``."""
    R, H = _grid(fm.reach, fm.height)
    n = fm.q.shape[-1]
    header = ["reach_m", "height_m", "reachable"] + _q_header(arm) + ["tool_pitch_rad"]
    cols: List[np.ndarray] = [R, H, fm.reachable.astype(float)]
    cols += [fm.q[..., i] for i in range(n)] + [fm.tool_pitch]
    for j, c in enumerate(fm.cylinders):
        header += [f"{c}_force_N", f"{c}_p_a_Pa", f"{c}_p_b_Pa", f"{c}_loaded_chamber", f"{c}_pressure_ratio_1"]
        cols += [fm.force[..., j], fm.p_a[..., j], fm.p_b[..., j], fm.loaded_chamber[..., j],
                 fm.pressure_ratio[..., j]]
    for p in fm.pins:
        header.append(f"{p}_load_N")
        cols.append(fm.pin_load[p])
    for t, name in enumerate(fm.triangles):
        header.append(f"{name}_mu_rad")
        cols.append(fm.mu[..., t])
    header.append("status")
    cols.append(fm.status)
    return _write(path, header, cols)


def write_load_chart_csv(chart: LoadChart, name: str, arm: Any, path: str) -> str:
    """Writes chart ``name`` of a :class:`LoadChart`, a row per grid point:
    ``reach_m, height_m, capacity_kg`` (rated), ``hydraulic_kg, tipping_kg``
    (inf: never tips), ``rated_by, cylinder, chamber, line, binding,
    pitch_rad``, q, ``error``."""
    res = chart.results[name]
    R, H = _grid(chart.reach, chart.height)
    cyl = np.asarray(res["cylinder"]).astype(int)
    names = np.array(list(chart.cylinders) + [""], dtype=object)
    cyl_name = names[np.where(cyl >= 0, cyl, len(chart.cylinders))]
    q = np.asarray(res["q"], dtype=float)
    err = res.get("error", np.full(R.shape, ""))
    header = ["reach_m", "height_m", "capacity_kg", "hydraulic_kg", "tipping_kg", "rated_by", "cylinder",
              "chamber", "line", "binding", "pitch_rad"] + _q_header(arm) + ["error"]
    cols = [R, H, res["capacity"], res["hydraulic"], res["tipping"], np.asarray(res["rated_by"]).astype(str),
            cyl_name.astype(str), np.asarray(res["chamber"]).astype(str), np.asarray(res["line"]).astype(str),
            chart.binding(name), res["pitch"]] + [q[..., i] for i in range(q.shape[-1])] + [
            np.asarray(err).astype(str)]
    return _write(path, header, cols)


def write_digging_csv(curve: DiggingCurve, arm: Any, path: str) -> str:
    """Writes a :class:`DiggingCurve`, a row per stroke: ``stroke_m``, q, the
    tool point ``tool_x_m, tool_y_m, tool_z_m``, ``hydraulic_N, force_N,
    limit``, the force's direction ``dir_x_1, dir_y_1, dir_z_1``, ``error``."""
    header = ["stroke_m"] + _q_header(arm) + ["tool_x_m", "tool_y_m", "tool_z_m", "hydraulic_N", "force_N",
                                              "limit", "dir_x_1", "dir_y_1", "dir_z_1", "error"]
    cols = [curve.stroke] + [curve.q[:, i] for i in range(curve.q.shape[1])] + [
        curve.tool[:, 0], curve.tool[:, 1], curve.tool[:, 2], curve.hydraulic, curve.force, curve.limit,
        curve.force_direction[:, 0], curve.force_direction[:, 1], curve.force_direction[:, 2], curve.error]
    return _write(path, header, cols)
