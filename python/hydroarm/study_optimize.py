"""Design optimisation over a study's parameters with scipy.optimize.

:func:`optimize_design` moves chosen parameters (pivot coordinates, lengths,
any path of :mod:`hydroarm.study`) within bounds to minimise or maximise one
metric column, under constraints on other columns. Every evaluation is one
design of :func:`hydroarm.study.run_study`'s, by the same code, so an
optimum can be checked by a study around it.

The optimiser sees the parameters scaled to [0, 1] and the objective divided
by its magnitude at the start, so that one tolerance fits every problem. A
design that fails (does not assemble, cannot follow its trajectory) gets
the objective :data:`PENALTY` (scaled units: ten times the start's
magnitude, on the bad side) and every constraint −1 (violated); the failures
are kept with their reasons in :attr:`DesignOptimum.failures`. The start
itself must be a working design.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .study import StudyError, _evaluate, _plan

__all__ = ["PENALTY", "DesignOptimum", "optimize_design"]

#: The scaled objective of a design that fails (see the module's text).
PENALTY = 10.0

_OPS = (">=", "<=")


@dataclass
class DesignOptimum:
    """The result of :func:`optimize_design`.

    Attributes:
        x: the best working design found: parameter name -> value.
        value: its objective (the column's value, in the column's units).
        row: every metric column of that design.
        start: the starting design's parameters, and ``start_value`` its objective.
        feasible: whether the best design meets every constraint.
        success, message, nfev: scipy's.
        evaluations: designs evaluated (each once: repeated points are cached).
        failures: ``(x, reason)`` of each failing design met on the way.
        history: per evaluation, the parameters, the columns and ``reason``.
    """

    x: Dict[str, float]
    value: float
    row: Dict[str, Any]
    start: Dict[str, float]
    start_value: float
    feasible: bool
    success: bool
    message: str
    nfev: int
    evaluations: int
    failures: List[Tuple[Dict[str, float], str]] = field(default_factory=list)
    history: List[Dict[str, Any]] = field(default_factory=list)


def optimize_design(
    base_arm: Any,
    parameters: Sequence[str],
    bounds: Sequence[Sequence[float]],
    metrics: Sequence[Any],
    objective: str,
    *,
    maximize: bool = False,
    constraints: Sequence[Tuple[str, str, float]] = (),
    x0: Optional[Sequence[float]] = None,
    method: str = "COBYLA",
    options: Optional[Dict[str, Any]] = None,
) -> DesignOptimum:
    """Minimises (or with ``maximize`` maximises) one metric column over parameters within bounds.

    Args:
        base_arm: the :class:`hydroarm.Arm` whose parameters move.
        parameters: ``P`` parameter names (:func:`hydroarm.study.parameter`).
        bounds: ``(P, 2)``: each parameter's (low, high), its units.
        metrics: the metrics computed per design (as :func:`hydroarm.study.run_study`).
        objective: the column to minimise, ``{label}.{key}`` (e.g.
            ``"peak_force.cylinder1"``).
        constraints: ``(column, ">=" | "<=", bound)`` each: e.g.
            ``("workspace.max_reach", ">=", 4.0)``.
        x0: the start (default: the base arm's values, clipped to the bounds).
        method: a method of ``scipy.optimize.minimize`` that takes bounds and
            (with constraints) inequality constraints: ``"COBYLA"``
            (default: derivative-free, for peaks over sampled trajectories,
            which are not smooth), ``"SLSQP"``, ``"trust-constr"``, ``"COBYQA"``.
        options: passed to ``scipy.optimize.minimize`` (default for COBYLA:
            ``{"rhobeg": 0.1, "maxiter": 200}``, in the scaled units).

    Returns:
        A :class:`DesignOptimum`.

    Raises:
        StudyError: bad parameters, bounds, metrics, columns or constraints;
            a start that fails (its reason in the message).
        ImportError: scipy is not installed.
    """
    from scipy.optimize import minimize

    plan = _plan(base_arm, parameters, metrics)
    params = plan.params
    from .study import _columns

    cols, text = _columns(base_arm, plan)
    for c in [objective] + [c[0] for c in constraints]:
        if c not in cols or c in text:
            raise StudyError(f"{c!r} is not a numeric column of these metrics; they are: {', '.join(x for x in cols if x not in text)}")
    for c in constraints:
        if len(c) != 3 or c[1] not in _OPS:
            raise StudyError(f"a constraint is (column, '>=' or '<=', bound); got {c!r}")
    b = np.asarray(bounds, dtype=float)
    if b.shape != (len(params), 2) or not np.all(np.isfinite(b)) or np.any(b[:, 0] >= b[:, 1]):
        raise StudyError(f"bounds must be ({len(params)}, 2) finite (low, high) pairs with low < high; got {bounds!r}")
    lo, span = b[:, 0], b[:, 1] - b[:, 0]
    start = np.array([p.value for p in params]) if x0 is None else np.asarray(x0, dtype=float)
    start = np.clip(start, b[:, 0], b[:, 1])
    sign = -1.0 if maximize else 1.0

    memo: Dict[bytes, Tuple[Dict[str, Any], str]] = {}
    history: List[Dict[str, Any]] = []
    failures: List[Tuple[Dict[str, float], str]] = []

    def evaluate(x: np.ndarray) -> Tuple[Dict[str, Any], str]:
        key = x.tobytes()
        if key not in memo:
            row, reason = _evaluate(base_arm, plan, x)
            if not reason and not np.isfinite(row.get(objective, np.nan)):
                reason = f"{objective} is not finite"
            memo[key] = (row, reason)
            named = {p.name: float(v) for p, v in zip(params, x)}
            history.append(dict(named, **row, reason=reason))
            if reason:
                failures.append((named, reason))
        return memo[key]

    row0, reason0 = evaluate(start)
    if reason0:
        raise StudyError(f"the start {dict(zip([p.name for p in params], start.tolist()))} is not a working design: "
                         f"{reason0}")
    scale = abs(float(row0[objective])) or 1.0
    cscale = [abs(float(row0[c])) or abs(float(v)) or 1.0 for c, _, v in constraints]

    def real(u: np.ndarray) -> np.ndarray:
        return lo + np.clip(u, 0.0, 1.0) * span

    def fun(u: np.ndarray) -> float:
        row, reason = evaluate(real(u))
        return PENALTY if reason else sign * float(row[objective]) / scale

    def con(i: int):
        col, op, bound = constraints[i]

        def g(u: np.ndarray) -> float:
            row, reason = evaluate(real(u))
            if reason:
                return -1.0
            v = float(row[col])
            return ((v - bound) if op == ">=" else (bound - v)) / cscale[i]

        return g

    cons = [{"type": "ineq", "fun": con(i)} for i in range(len(constraints))]
    opts = dict(options or ({"rhobeg": 0.1, "maxiter": 200} if method.upper() == "COBYLA" else {}))
    res = minimize(fun, (start - lo) / span, method=method, bounds=[(0.0, 1.0)] * len(params),
                   constraints=cons or (), options=opts)

    def feasible(row: Dict[str, Any]) -> bool:
        return all((row[c] >= v - 1e-9 * cscale[i]) if op == ">=" else (row[c] <= v + 1e-9 * cscale[i])
                   for i, (c, op, v) in enumerate(constraints))

    # the best working, feasible design met (the optimiser's last point need not be it)
    best_x, best_row = start, row0
    best_ok = feasible(row0)
    for key, (row, reason) in memo.items():
        if reason:
            continue
        x = np.frombuffer(key, dtype=float)
        ok = feasible(row)
        better = sign * row[objective] < sign * best_row[objective]
        if (ok and not best_ok) or (ok == best_ok and better):
            best_x, best_row, best_ok = x, row, ok
    names = [p.name for p in params]
    return DesignOptimum(
        x=dict(zip(names, (float(v) for v in best_x))), value=float(best_row[objective]), row=dict(best_row),
        start=dict(zip(names, start.tolist())), start_value=float(row0[objective]), feasible=best_ok,
        success=bool(res.success), message=str(res.message), nfev=int(getattr(res, "nfev", len(memo))),
        evaluations=len(memo), failures=failures, history=history,
    )
