"""A trajectory q(t) with its rates and accelerations, and calculus on sampled data.

The derivatives of sampled q(t) (a not-a-knot cubic spline, or central
differences), the built-in move of an arm (:func:`demo_trajectory`) and the
trapezoid rule. Numerical calculus only: no model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Tuple

import numpy as np

from . import paper as _paper
from .workspace import stroke_box

__all__ = [
    "DERIVATIVES",
    "DEMO_FROM",
    "DEMO_TO",
    "DEMO_SLEW",
    "DEMO_DURATION",
    "Trajectory",
    "central_differences",
    "demo_trajectory",
    "spline_derivatives",
    "trajectory_from_samples",
    "trapezoid",
]


#: How :func:`hydroarm.hydraulics.hydraulics` can take the rates and accelerations of q(t).
DERIVATIVES: Tuple[str, ...] = ("spline", "central")


def spline_derivatives(t: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """First and second derivatives at the knots of the not-a-knot cubic spline through ``(t, y)``.

    The spline is scipy's ``CubicSpline`` default (third derivative
    continuous at the second and the last-but-one knot); it is exact for a
    cubic polynomial.

    Args:
        t: ``(N,)`` strictly increasing times, N ≥ 4.
        y: ``(N,)`` or ``(N, n)`` values.

    Returns:
        ``(y', y'')``, each the shape of ``y``.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    one = y.ndim == 1
    Y = y.reshape(len(t), -1)
    N = len(t)
    if N < 4:
        raise ValueError(f"a cubic spline of the trajectory needs at least 4 times, got {N}")
    h = np.diff(t)
    if np.any(h <= 0):
        raise ValueError("the times must increase strictly")
    s = np.diff(Y, axis=0) / h[:, None]  # (N-1, n) slopes
    r = 6.0 * (s[1:] - s[:-1])  # (N-2, n): rows i = 1 … N-2 of the second-derivative system
    # rows i = 1 … N-2: h[i-1] M[i-1] + 2 (h[i-1] + h[i]) M[i] + h[i] M[i+1] = r[i-1];
    # not-a-knot: M0 = ((h0 + h1) M1 - h0 M2) / h1, and its mirror at the end,
    # substituted into the first and last rows keep the system tridiagonal
    m = N - 2
    lo = h[:-1].copy()  # sub-diagonal (lo[0] unused)
    di = 2.0 * (h[:-1] + h[1:])
    up = h[1:].copy()  # super-diagonal (up[-1] unused)
    di[0] += h[0] * (h[0] + h[1]) / h[1]
    up[0] -= h[0] * h[0] / h[1]
    di[-1] += h[-1] * (h[-1] + h[-2]) / h[-2]
    lo[-1] -= h[-1] * h[-1] / h[-2]
    if m == 2:
        # both conditions on the same two unknowns: the spline is one cubic
        Amat = np.array([[di[0], up[0]], [lo[1], di[1]]])
        M_in = np.linalg.solve(Amat, r)
    else:
        # Thomas algorithm, vectorised over the columns
        c = np.empty(m)
        d = np.empty_like(r)
        c[0] = up[0] / di[0]
        d[0] = r[0] / di[0]
        for i in range(1, m):
            den = di[i] - lo[i] * c[i - 1]
            c[i] = up[i] / den if i < m - 1 else 0.0
            d[i] = (r[i] - lo[i] * d[i - 1]) / den
        M_in = np.empty_like(r)
        M_in[-1] = d[-1]
        for i in range(m - 2, -1, -1):
            M_in[i] = d[i] - c[i] * M_in[i + 1]
    M = np.empty_like(Y)
    M[1:-1] = M_in
    M[0] = ((h[0] + h[1]) * M[1] - h[0] * M[2]) / h[1]
    M[-1] = ((h[-1] + h[-2]) * M[-2] - h[-1] * M[-3]) / h[-2]
    d1 = np.empty_like(Y)
    d1[:-1] = s - h[:, None] * (2.0 * M[:-1] + M[1:]) / 6.0
    d1[-1] = s[-1] + h[-1] * (M[-2] + 2.0 * M[-1]) / 6.0
    if one:
        return d1[:, 0], M[:, 0]
    return d1, M


def central_differences(t: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """First and second derivatives by second-order finite differences
    (``numpy.gradient``, central inside, one-sided at the ends; the second
    derivative is the difference of the first). Shapes as :func:`spline_derivatives`."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if len(t) < 3:
        raise ValueError(f"differences of the trajectory need at least 3 times, got {len(t)}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("the times must increase strictly")
    d1 = np.gradient(y, t, axis=0, edge_order=2)
    return d1, np.gradient(d1, t, axis=0, edge_order=2)


@dataclass
class Trajectory:
    """q(t) with its rates and accelerations, and where they came from."""

    t: np.ndarray  # (N,) s
    q: np.ndarray  # (N, n)
    qd: np.ndarray  # (N, n)
    qdd: np.ndarray  # (N, n)
    source: str  # words: what the trajectory is
    derivatives: str  # words: how qd and qdd were obtained


def trajectory_from_samples(t: np.ndarray, q: np.ndarray, method: str = "spline", source: str = "") -> Trajectory:
    """A :class:`Trajectory` from sampled q(t), its rates and accelerations by
    ``method``: ``"spline"`` (:func:`spline_derivatives`) or ``"central"``
    (:func:`central_differences`)."""
    if method == "spline":
        qd, qdd = spline_derivatives(t, q)
        words = "the not-a-knot cubic spline through the samples of q(t), differentiated at the samples"
    elif method == "central":
        qd, qdd = central_differences(t, q)
        words = "second-order central differences of q(t) (one-sided at the ends; q̈ as the differences of q̇)"
    else:
        raise ValueError(f"unknown derivative method {method!r}; the methods are: {', '.join(DERIVATIVES)}")
    return Trajectory(np.asarray(t, float), np.asarray(q, float), qd, qdd, source, words)


#: The built-in move of :func:`demo_trajectory` for an arm that is not the
#: paper's: each stroke from this fraction of its interval …
DEMO_FROM = 0.3
#: … to this one, and the slew (if any) from 0 to DEMO_SLEW rad, …
DEMO_TO = 0.7
DEMO_SLEW = 0.5
#: … in DEMO_DURATION s.
DEMO_DURATION = 4.0


def demo_trajectory(arm: Any, samples: int = 401, duration: Optional[float] = None) -> Trajectory:
    """The built-in trajectory of ``arm``, with exact rates and accelerations.

    The paper's arm: the paper's forward-kinematics path (§2.2,
    :func:`hydroarm.paper.fk_inputs`) on [0, 10] s. Any other arm: a quintic
    rest-to-rest move s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T, of every stroke from
    :data:`DEMO_FROM` to :data:`DEMO_TO` of its interval (:func:`hydroarm.workspace.stroke_box`)
    and of the slew from 0 to ``DEMO_SLEW`` rad (within its limits), over
    T = :data:`DEMO_DURATION` s.

    Args:
        samples: number of times (≥ 4).
        duration: T in s (the other arms; by default :data:`DEMO_DURATION`).
    """
    if samples < 4:
        raise ValueError(f"samples must be at least 4, got {samples}")
    if _paper.is_paper_arm(arm) and duration is None:
        t = np.linspace(0.0, float(_paper.T_END), samples)
        q, qd, qdd = _paper.fk_inputs(t)
        return Trajectory(t, q, qd, qdd,
                          "the paper's forward-kinematics path (θ1 = πt/18, d4 = 0.1 + 0.005t, d7 = 0.1 + 0.02t)",
                          "exact (the path's own derivatives)")
    T = DEMO_DURATION if duration is None else float(duration)
    if not (T > 0 and math.isfinite(T)):
        raise ValueError(f"duration must be a positive number of seconds, got {duration!r}")
    box = stroke_box(arm)
    a = np.empty(arm.n)
    b = np.empty(arm.n)
    k = arm.links
    a[arm.n - k:] = box[:, 0] + DEMO_FROM * (box[:, 1] - box[:, 0])
    b[arm.n - k:] = box[:, 0] + DEMO_TO * (box[:, 1] - box[:, 0])
    words = f"strokes from {DEMO_FROM:.0%} to {DEMO_TO:.0%} of their travel"
    if arm.slews:
        lo, hi = np.asarray(arm.coordinate_limits, dtype=float)[0]
        a[0] = min(max(0.0, lo), hi)
        b[0] = min(max(DEMO_SLEW, lo), hi)
        words += f", slew from {a[0]:g} to {b[0]:g} rad"
    t = np.linspace(0.0, T, samples)
    tau = t / T
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    sd = 30 * tau**2 * (1 - tau) ** 2 / T
    sdd = 60 * tau * (1 - tau) * (1 - 2 * tau) / T**2
    dq = b - a
    return Trajectory(t, a + s[:, None] * dq, sd[:, None] * dq, sdd[:, None] * dq,
                      f"a quintic rest-to-rest move over {T:g} s: {words}", "exact (the quintic's own derivatives)")


def trapezoid(y: np.ndarray, t: np.ndarray) -> float:
    """∫ y dt by the trapezoidal rule."""
    y = np.asarray(y, dtype=float)
    t = np.asarray(t, dtype=float)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))
