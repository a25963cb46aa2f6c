"""The tool point's workspace in an arm's plane (slew at 0): the stroke box, a grid of states, the envelope and its extremes.

Every number of the model comes from :meth:`hydroarm.Arm.fk`; what is here is
sampling, a polygon's boundary and a pattern search over the strokes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

__all__ = ["WORKSPACE_EXTREMES", "Workspace", "stroke_box", "workspace"]


def stroke_box(arm: Any) -> np.ndarray:
    """``(K, 2)``: the stroke interval (m) of each cylinder that the arm can take:
    its travel (:attr:`hydroarm.Arm.coordinate_limits`) within the interval where its
    loop closes (:attr:`hydroarm.Arm.assembly_domain`).

    Raises:
        ValueError: a cylinder whose travel and assembly domain do not overlap.
    """
    k = arm.links
    lim = np.asarray(arm.coordinate_limits, dtype=float)[arm.n - k:]
    dom = np.asarray(arm.assembly_domain, dtype=float)
    box = np.column_stack([np.maximum(lim[:, 0], dom[:, 0]), np.minimum(lim[:, 1], dom[:, 1])])
    for j in range(k):
        if not box[j, 0] < box[j, 1]:
            name = arm.coordinate_names[arm.n - k + j]
            raise ValueError(
                f"{name}: its travel [{lim[j, 0]:g}, {lim[j, 1]:g}] m and the interval where its loop closes "
                f"[{dom[j, 0]:g}, {dom[j, 1]:g}] m do not overlap"
            )
    return box


def _full_q(arm: Any, strokes: np.ndarray, slew: float = 0.0) -> np.ndarray:
    """States q (N, n) with the given strokes (N, K) and the slew (if any) at ``slew``."""
    strokes = np.atleast_2d(strokes)
    q = np.empty((len(strokes), arm.n))
    if arm.slews:
        q[:, 0] = slew
    q[:, arm.n - arm.links:] = strokes
    return q


# ------------------------------------------------------------------ workspace

#: Extremes of :class:`Workspace`, in the order they are reported.
WORKSPACE_EXTREMES: Tuple[str, ...] = ("max_reach", "max_height", "max_depth")


@dataclass
class Workspace:
    """The tool point's workspace in the arm's plane, slew at 0 (:func:`workspace`).

    Attributes:
        arm_name, tool: the arm's name and its tool point's name.
        box: ``(K, 2)`` the stroke intervals sampled (:func:`stroke_box`), m.
        samples: samples per stroke of the grid.
        points: ``(M, 2)`` the tool point (x, z) at every grid state, m.
        strokes: ``(M, K)`` those states' strokes, m.
        edges: the images of the box's edges, each ``(label, (m, 2))``: one
            stroke run over its interval, every other one at a limit.
        boundary: ``(B, 2)`` the envelope: the outer boundary of the sampled
            region, a closed polygon (first point repeated last),
            counter-clockwise, starting at the point of maximum reach, m.
        extremes: per name of ``WORKSPACE_EXTREMES``: ``value`` (m),
            ``x``, ``z`` (m), ``q`` (``(n,)``: the state that attains it).
        ground: the height that depth is measured from, m (0: the foot of
            the slew axis, the base frame's origin).
        spacing: the largest distance between the images of two neighbouring
            grid states, m: the envelope's resolution.
    """

    arm_name: str
    tool: str
    coordinate_names: Tuple[str, ...]
    box: np.ndarray
    samples: int
    points: np.ndarray
    strokes: np.ndarray
    edges: List[Tuple[str, np.ndarray]]
    boundary: np.ndarray
    extremes: Dict[str, Dict[str, Any]]
    ground: float
    spacing: float


def _default_samples(k: int) -> int:
    # about 30 000 grid states in all, at least 9 per stroke
    return max(9, int(math.floor(30000.0 ** (1.0 / k) + 1e-9)))


def _fk_xz(arm: Any, strokes: np.ndarray) -> np.ndarray:
    """(x, z) of the tool point at slew 0 for strokes (N, K)."""
    E = np.asarray(arm.fk(_full_q(arm, strokes)), dtype=float).reshape(-1, 3)
    return E[:, [0, 2]]


def _refine(arm: Any, box: np.ndarray, s0: np.ndarray, score: Callable[[np.ndarray], np.ndarray],
            step: np.ndarray, rounds: int = 40) -> Tuple[np.ndarray, float]:
    """Pattern search for a local maximum of ``score((x, z) rows)`` over the box,
    from the stroke vector ``s0`` with initial step ``step`` (per stroke): a
    3-point stencil per stroke around the best so far, the step halved when no
    neighbour is better."""
    k = len(s0)
    best = np.array(s0, dtype=float)
    fbest = float(score(_fk_xz(arm, best[None, :]))[0])
    offs = np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * k, indexing="ij")).reshape(k, -1).T
    h = np.array(step, dtype=float)
    for _ in range(rounds):
        cand = np.clip(best + offs * h, box[:, 0], box[:, 1])
        f = score(_fk_xz(arm, cand))
        i = int(np.argmax(f))
        if f[i] > fbest + 1e-15:
            best, fbest = cand[i], float(f[i])
        else:
            h = 0.5 * h
            if np.all(h < 1e-10):
                break
    return best, fbest


def _outer_boundary(P: np.ndarray, r_max: np.ndarray) -> np.ndarray:
    """The outer boundary of a dense planar point set as a closed polygon.

    Delaunay triangulation (matplotlib's), triangles whose circumradius is
    above the largest ``r_max`` of their corners dropped (an alpha shape with
    a radius per point: they span what is outside the region), the remaining
    triangles' boundary edges chained into loops, and the loop of largest area
    returned, counter-clockwise, first point repeated.

    Args:
        P: ``(M, 2)`` distinct points.
        r_max: ``(M,)`` per point: the largest circumradius of a triangle
            inside the region near it (about the local sampling distance).
    """
    import matplotlib.tri as mtri

    tri = mtri.Triangulation(P[:, 0], P[:, 1])
    T = np.array(tri.triangles)
    A, B, C = P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]
    cross = (B - A)[:, 0] * (C - A)[:, 1] - (B - A)[:, 1] * (C - A)[:, 0]
    T = np.where((cross < 0)[:, None], T[:, [0, 2, 1]], T)  # every triangle counter-clockwise
    la = np.linalg.norm(B - C, axis=1)
    lb = np.linalg.norm(A - C, axis=1)
    lc = np.linalg.norm(A - B, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        R = la * lb * lc / (2.0 * np.abs(cross))
    T = T[np.isfinite(R) & (R <= np.max(r_max[T], axis=1))]
    if len(T) == 0:
        raise ValueError("the workspace has no area at this sampling (every stroke box edge maps onto a curve)")
    # half-edges u -> v with the region on their left; a boundary half-edge has no twin
    he = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    key = he[:, 0].astype(np.int64) * len(P) + he[:, 1]
    twin = he[:, 1].astype(np.int64) * len(P) + he[:, 0]
    bnd = he[~np.isin(twin, key)]
    out: Dict[int, List[int]] = {}
    for u, v in bnd:
        out.setdefault(int(u), []).append(int(v))
    used: set = set()
    loops: List[List[int]] = []
    for u0, vs in out.items():
        for v0 in vs:
            if (u0, v0) in used:
                continue
            loop = [u0]
            u, v = u0, v0
            while (u, v) not in used:
                used.add((u, v))
                loop.append(v)
                nxt = [w for w in out.get(v, []) if (v, w) not in used]
                if not nxt:
                    break
                if len(nxt) > 1:
                    # a vertex where the region touches itself: take the
                    # first outgoing edge counter-clockwise from the way back,
                    # which walks on round the other part, so that the outer
                    # loop takes in both
                    d_in = P[u] - P[v]
                    ang = [math.atan2(d_in[0] * (P[w] - P[v])[1] - d_in[1] * (P[w] - P[v])[0],
                                      float(np.dot(d_in, P[w] - P[v]))) % (2 * math.pi) for w in nxt]
                    nxt = [nxt[int(np.argmin(ang))]]
                u, v = v, nxt[0]
            loops.append(loop)

    def area(loop: List[int]) -> float:
        x, y = P[loop, 0], P[loop, 1]
        return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))

    best = max(loops, key=area)
    poly = P[best]
    if not np.array_equal(poly[0], poly[-1]):
        poly = np.vstack([poly, poly[:1]])
    return poly


def workspace(arm: Any, samples: Optional[int] = None, edge_samples: int = 401) -> Workspace:
    """The tool point's workspace in the arm's plane with the slew at 0.

    The strokes are sampled on a grid of ``samples`` values each over
    :func:`stroke_box`; the tool point (x, z) of every grid state, and of
    every edge of the stroke box (one stroke run over its interval, the
    others at a limit, ``edge_samples`` points each: the curves an excavator's
    spec sheet draws its envelope with), is computed by :meth:`hydroarm.Arm.fk`. The
    envelope is the outer boundary of that point set (``_outer_boundary``,
    resolution :attr:`Workspace.spacing`); the maximum reach (``|x|``, from the
    slew axis), height (z) and depth (below z = 0, the foot of the slew axis)
    are the grid's best states refined by a pattern search within the box,
    each with the state that attains it.

    Args:
        arm: a :class:`hydroarm.Arm`.
        samples: grid values per stroke (≥ 2); by default about 30 000 grid
            states in all (K = 2: 173 per stroke, K = 3: 31).
        edge_samples: points per box edge.

    Raises:
        ValueError: ``samples`` < 2; a cylinder whose travel lies outside
            where its loop closes.
    """
    k = arm.links
    m = _default_samples(k) if samples is None else int(samples)
    if m < 2:
        raise ValueError(f"samples must be at least 2, got {m}")
    box = stroke_box(arm)
    axes = [np.linspace(lo, hi, m) for lo, hi in box]
    S = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, k)
    P = _fk_xz(arm, S)
    G = P.reshape(*([m] * k), 2)
    # the local sampling distance at each grid state: the longest image of a
    # grid step to or from it, along any stroke
    local = np.zeros([m] * k)
    for ax in range(k):
        d = np.linalg.norm(np.diff(G, axis=ax), axis=-1)
        pad = [(0, 0)] * k
        pad[ax] = (1, 0)
        lo_side = np.pad(d, pad)
        pad[ax] = (0, 1)
        hi_side = np.pad(d, pad)
        local = np.maximum(local, np.maximum(lo_side, hi_side))
    spacing = float(np.max(local))
    edges: List[Tuple[str, np.ndarray]] = []
    edge_local: List[np.ndarray] = []
    names = arm.coordinate_names[arm.n - k:]
    for i in range(k):
        others = [j for j in range(k) if j != i]
        for corner in np.array(np.meshgrid(*[box[j] for j in others], indexing="ij")).reshape(len(others), -1).T:
            E = np.empty((edge_samples, k))
            E[:, i] = np.linspace(box[i, 0], box[i, 1], edge_samples)
            E[:, others] = corner
            label = f"{names[i]} over its travel; " + ", ".join(
                f"{names[j]} {'min' if c == box[j, 0] else 'max'}" for j, c in zip(others, corner)
            )
            xz = _fk_xz(arm, E)
            edges.append((label, xz))
            # an edge is a grid line: its points take the local spacing of the
            # grid states at the ends of their grid step (and their own)
            d = np.linalg.norm(np.diff(xz, axis=0), axis=1)
            step_i = np.clip(((E[:, i] - box[i, 0]) / (box[i, 1] - box[i, 0]) * (m - 1)).astype(int), 0, m - 2)
            index: List[Any] = [0] * k
            for j, c in zip(others, corner):
                index[j] = 0 if c == box[j, 0] else m - 1
            index[i] = step_i
            grid_lo = local[tuple(index)]
            index[i] = step_i + 1
            grid_hi = local[tuple(index)]
            edge_local.append(np.maximum.reduce([np.r_[d, 0.0], np.r_[0.0, d], grid_lo, grid_hi]))
    cloud = np.vstack([P] + [e for _, e in edges])
    radius = np.concatenate([local.reshape(-1)] + edge_local)
    # merge coincident points (a grid corner is on three edges), keeping the
    # largest radius of each
    cloud, inv = np.unique(np.round(cloud, 12), axis=0, return_inverse=True)
    r = np.zeros(len(cloud))
    np.maximum.at(r, inv.reshape(-1), radius)
    # a triangle inside the region has its circumcircle within about one grid
    # cell's image around its corners; 1.5 local spacings leave a margin
    boundary = _outer_boundary(cloud, 1.5 * r)
    ground = 0.0
    step = (box[:, 1] - box[:, 0]) / (m - 1)
    extremes: Dict[str, Dict[str, Any]] = {}
    scores: Dict[str, Callable[[np.ndarray], np.ndarray]] = {
        "max_reach": lambda xz: np.abs(xz[:, 0]),
        "max_height": lambda xz: xz[:, 1],
        "max_depth": lambda xz: ground - xz[:, 1],
    }
    for name in WORKSPACE_EXTREMES:
        f = scores[name]
        i = int(np.argmax(f(P)))
        s, v = _refine(arm, box, S[i], f, step)
        xz = _fk_xz(arm, s[None, :])[0]
        extremes[name] = {"value": v, "x": float(xz[0]), "z": float(xz[1]), "q": _full_q(arm, s[None, :])[0]}
    # start the polygon at its point of maximum reach
    ring = boundary[:-1]
    j = int(np.argmax(np.abs(ring[:, 0])))
    ring = np.roll(ring, -j, axis=0)
    boundary = np.vstack([ring, ring[:1]])
    return Workspace(
        arm_name=arm.name, tool=arm.tool_name, coordinate_names=tuple(arm.coordinate_names), box=box,
        samples=m, points=P, strokes=S, edges=edges, boundary=boundary, extremes=extremes, ground=ground,
        spacing=spacing,
    )
