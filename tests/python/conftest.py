"""Shared fixtures: the paper's arm and reproducible valid states."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

import hydroarm

sys.path.insert(0, os.path.dirname(__file__))

#: MODEL.md's check state: both strokes at their lower limit.
Q0 = np.array([0.0, 0.1, 0.1])


@pytest.fixture(scope="session")
def arm() -> hydroarm.Arm:
    return hydroarm.Arm()


@pytest.fixture(scope="session")
def params(arm: hydroarm.Arm) -> dict:
    return arm.params


def random_states(n: int, seed: int = 0):
    """n states (q, qd, qdd) well inside the strokes' range and away from dead points."""
    rng = np.random.default_rng(seed)
    q = np.column_stack(
        [rng.uniform(-2.5, 2.5, n), rng.uniform(0.11, 0.27, n), rng.uniform(0.12, 0.38, n)]
    )
    qd = rng.uniform(-0.5, 0.5, (n, 3)) * [1.0, 0.05, 0.05]
    qdd = rng.uniform(-0.5, 0.5, (n, 3)) * [1.0, 0.1, 0.1]
    return q, qd, qdd


@pytest.fixture(scope="session")
def states():
    return random_states(16)
