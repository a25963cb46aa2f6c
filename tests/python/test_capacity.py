"""The Python face of lift capacity and digging forces (docs/model.md §11):
shapes and broadcasting, names, errors — every number against the plain API
(the deep checks of the core are tests/rust/charts.rs; the maps and the
command line are test_chart.py)."""

import math

import numpy as np
import pytest

import hydroarm
from hydroarm import OptionError, ReachError


@pytest.fixture(scope="module")
def excavator():
    return hydroarm.Arm.preset("compact-excavator")


Q = np.array([0.0, 0.2, 0.25, 0.2])


def test_carrier_and_lines(excavator):
    c = excavator.carrier
    assert c["mass"] == 1200.0 and [l["name"] for l in c["tipping_lines"]] == ["front", "rear", "left", "right"]
    assert excavator.tipping_line_names == ("front", "rear", "left", "right")
    paper = hydroarm.Arm()
    assert paper.carrier is None and paper.tipping_line_names == ()


def test_center_of_mass_is_the_potential_energy(excavator):
    qs = np.array([Q, [1.0, 0.1, 0.3, 0.1]])
    c = excavator.center_of_mass(qs)
    v = excavator.energy(qs, np.zeros_like(qs))["potential"]
    np.testing.assert_allclose(c["mass"] * 9.81 * c["com"][:, 2], v, rtol=1e-13)
    one = excavator.center_of_mass(Q)
    assert isinstance(one["mass"], float) and one["com"].shape == (3,)
    # It turns with the slew.
    rho = math.hypot(*c["com"][1, :2])
    np.testing.assert_allclose(c["com"][1, :2], [rho * math.cos(1.0), rho * math.sin(1.0)], rtol=1e-12)


def test_lift_capacity_broadcasts_and_names(excavator):
    reach = np.array([[2.0], [3.0]])
    height = np.array([0.0, 1.0, -0.5])
    c = excavator.lift_capacity(reach, height, slew=np.pi / 2)
    assert c["capacity"].shape == (2, 3) and c["q"].shape == (2, 3, 4) and c["tool"].shape == (2, 3, 3)
    np.testing.assert_allclose(np.hypot(c["tool"][..., 0], c["tool"][..., 1]), np.broadcast_to(reach, (2, 3)), atol=1e-9)
    np.testing.assert_allclose(c["tool"][..., 2], np.broadcast_to(height, (2, 3)), atol=1e-9)
    assert set(np.unique(c["rated_by"])) <= {"hydraulic", "tipping"}
    assert set(np.unique(c["line"])) <= set(excavator.tipping_line_names) | {""}
    assert set(np.unique(c["chamber"])) <= {"a", "b"}
    assert all(excavator.cylinder_names[i] == n for i, n in zip(c["cylinder"].ravel(), c["cylinder_name"].ravel()))
    np.testing.assert_array_equal(c["capacity"], np.minimum(0.87 * c["hydraulic"], 0.75 * c["tipping"]))
    # The same as the capacity at the poses it found.
    at = excavator.capacity_at_pose(c["q"].reshape(-1, 4))
    np.testing.assert_array_equal(at["capacity"], c["capacity"].ravel())
    # One point: Python numbers and strings.
    one = excavator.lift_capacity(3.0, 0.0)
    assert isinstance(one["capacity"], float) and isinstance(one["line"], str) and one["q"].shape == (4,)


def test_the_binding_chamber_is_at_relief_through_the_plain_api(excavator):
    c = excavator.capacity_at_pose(Q)
    loaded = excavator.with_payload(c["hydraulic"])
    h = loaded.hydraulic_inverse_dynamics(Q, np.zeros(4), np.zeros(4))
    i = c["cylinder"]
    assert h["loaded_chamber"][i] == c["chamber"]
    np.testing.assert_allclose(h["p_loaded"][i], excavator.relief_pressures[i], rtol=1e-9)
    assert not h["over_relief"].any() or h["p_loaded"][i] <= excavator.relief_pressures[i] * (1 + 1e-9)


def test_errors_nan_and_raise(excavator):
    c, status = excavator.lift_capacity(np.array([3.0, 50.0]), 0.0, errors="nan")
    assert list(status) == ["", "ReachError"]
    assert math.isnan(c["capacity"][1]) and c["line"][1] == "" and c["cylinder"][1] == -1
    with pytest.raises(ReachError, match="unreachable"):
        excavator.lift_capacity(50.0, 0.0)
    with pytest.raises(OptionError, match="reach"):
        excavator.lift_capacity(-1.0, 0.0)
    with pytest.raises(hydroarm.InputError, match="broadcast"):
        excavator.lift_capacity(np.ones(2), np.ones(3))
    # Without a carrier nothing tips: inf, not NaN.
    paper = hydroarm.Arm()
    p = paper.lift_capacity(0.75, 0.5, slew=np.pi)
    assert p["tipping"] == math.inf and p["rated_by"] == "hydraulic" and p["line"] == ""


def test_digging_force(excavator):
    d = excavator.digging_force(np.array([Q, Q]), "bucket_cylinder")
    assert d["force"].shape == (2,) and d["direction"].shape == (2, 3)
    one = excavator.digging_force(Q, 2)
    assert one["limit"] in ("hydraulic", "slipping") or one["limit"].split(":")[0] in ("holding", "tipping")
    # ISO 6015's force by virtual work, the partial from the Jacobian.
    j = excavator.jacobian(Q)[:, 3]
    k = 2
    area_a = math.pi * 0.065**2 / 4
    area_b = math.pi * (0.065**2 - 0.040**2) / 4
    relief = 24e6 * area_a - 1e5 * area_b
    np.testing.assert_allclose(one["hydraulic"] * np.linalg.norm(j), relief, rtol=1e-12)
    np.testing.assert_allclose(one["direction"], j / np.linalg.norm(j), rtol=1e-12)
    assert one["force"] <= one["hydraulic"]
    with pytest.raises(OptionError, match="unknown cylinder"):
        excavator.digging_force(Q, "boom")
    with pytest.raises(OptionError, match="direction"):
        excavator.digging_force(Q, k, direction=0)


def test_payload_derivative_is_the_slope_in_the_payload_mass(excavator):
    rng = np.random.default_rng(3)
    q = np.tile(Q, (5, 1))
    qd, qdd = rng.uniform(-0.2, 0.2, (5, 4)), rng.uniform(-1, 1, (5, 4))
    slope = excavator.payload_derivative(q, qd, qdd)
    diff = (excavator.with_payload(40.0).inverse_dynamics(q, qd, qdd) - excavator.inverse_dynamics(q, qd, qdd)) / 40.0
    np.testing.assert_allclose(slope, diff, rtol=1e-10, atol=1e-9)
    assert excavator.payload_derivative(Q, np.zeros(4), np.zeros(4)).shape == (4,)
