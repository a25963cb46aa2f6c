"""Re-exports, for the command line and its report, of what moved out of this module.

The paper's cases are :mod:`hydroarm.paper_cases`, workspaces
:mod:`hydroarm.workspace`, trajectories and calculus on samples
:mod:`hydroarm.trajectory`, hydraulic post-processing
:mod:`hydroarm.hydraulics`, CSV column names :mod:`hydroarm.columns`, a
simulation's crossings :class:`hydroarm.simulation.Crossing`. New code
imports from those; this module goes once its last importer does.
"""

from __future__ import annotations

from .columns import coordinate_columns, coordinate_units, force_columns, rate_columns
from .hydraulics import HydraulicsRun, hydraulics
from .paper import is_paper_arm
from .paper_cases import CASE_MASSES, CASE_MASSLESS, CYLINDER_MASSES, PERTURBATION, PaperResults, key_numbers, run
from .simulation import Crossing
from .trajectory import (
    DEMO_DURATION,
    DEMO_FROM,
    DEMO_SLEW,
    DEMO_TO,
    DERIVATIVES,
    Trajectory,
    central_differences,
    demo_trajectory,
    spline_derivatives,
    trajectory_from_samples,
    trapezoid,
)
from .workspace import WORKSPACE_EXTREMES, Workspace, stroke_box, workspace

__all__ = [
    "CASE_MASSLESS",
    "CASE_MASSES",
    "CYLINDER_MASSES",
    "DEMO_DURATION",
    "DEMO_FROM",
    "DEMO_SLEW",
    "DEMO_TO",
    "DERIVATIVES",
    "WORKSPACE_EXTREMES",
    "Crossing",
    "HydraulicsRun",
    "MissingApiError",
    "PERTURBATION",
    "PaperResults",
    "Trajectory",
    "Workspace",
    "central_differences",
    "coordinate_columns",
    "coordinate_units",
    "demo_trajectory",
    "force_columns",
    "hydraulics",
    "is_paper_arm",
    "key_numbers",
    "rate_columns",
    "run",
    "spline_derivatives",
    "stroke_box",
    "trajectory_from_samples",
    "trapezoid",
    "workspace",
]


class MissingApiError(RuntimeError):
    """Never raised: the command line still names it in an ``except`` clause,
    and goes on importing it from here until it stops doing so."""
