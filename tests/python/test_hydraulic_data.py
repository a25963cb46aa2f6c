"""Hydraulic data as users write them (docs/model.md §10.1): the new
cylinder fields load from a dict and survive a round trip; implausible
values load with a warning that names the field, in Python and on the
command line's stderr."""

import json
import subprocess
import sys

import numpy as np
import pytest

import hydroarm


def excavator_dict():
    return hydroarm.Arm.preset("compact-excavator").description


def test_new_fields_load_and_round_trip():
    d = excavator_dict()
    h = d["links"][0]["cylinder"]["hydraulics"]
    h["hose_bulk_modulus"] = 4e8
    h["relief_valves"] = "a"
    h["valve"]["laminar_pressure_drop"] = 0.0
    arm = hydroarm.Arm.from_dict(d)
    assert arm.warnings == []
    again = hydroarm.Arm.from_toml(arm.to_toml(as_description=True))
    assert again == arm
    assert again.description["links"][0]["cylinder"]["hydraulics"]["relief_valves"] == "a"
    # Softer hoses: the cap side's pressure changes more slowly under the same piston flow.
    q, qd = np.array([0.0, 0.2, 0.25, 0.2]), np.array([0.0, 0.03, 0.0, 0.0])
    pa, pb = np.full(3, 5e6), np.full(3, 3e6)
    rigid = hydroarm.Arm.preset("compact-excavator")
    dy = arm.hydraulic_rhs(arm.hydraulic_state(q, qd, pa, pb), np.zeros(3))
    dy0 = rigid.hydraulic_rhs(rigid.hydraulic_state(q, qd, pa, pb), np.zeros(3))
    i = arm.hydraulic_layout["pa"]
    assert 0 < abs(dy[i]) < abs(dy0[i])


def test_a_bad_relief_choice_names_the_field_and_the_valid_ones():
    d = excavator_dict()
    d["links"][1]["cylinder"]["hydraulics"]["relief_valves"] = "sometimes"
    with pytest.raises(hydroarm.ParameterFileError,
                       match=r"links\[1\]\.cylinder\.hydraulics\.relief_valves: unknown variant `sometimes`, expected one of `both`, `a`, `b`, `none`"):
        hydroarm.Arm.from_dict(d)


@pytest.mark.parametrize("path, value, field", [
    (("hydraulics", "bulk_modulus"), 1.4e15, "hydraulics.bulk_modulus"),
    (("links", 1, "cylinder", "hydraulics", "friction", "viscous"), 2e9, "links[1].cylinder.hydraulics.friction.viscous"),
    (("links", 2, "cylinder", "hydraulics", "dead_volume_a"), 1e-9, "links[2].cylinder.hydraulics.dead_volume_a"),
])
def test_implausible_values_warn_with_the_field(path, value, field, tmp_path):
    d = excavator_dict()
    node = d
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    arm = hydroarm.Arm.from_dict(d)
    assert len(arm.warnings) == 1 and arm.warnings[0].startswith(field) and "implausibly" in arm.warnings[0]
    f = tmp_path / "arm.json"
    f.write_text(json.dumps(d))
    r = subprocess.run([sys.executable, "-m", "hydroarm", "--arm", str(f), "params", "--as-description"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert f"warning: arm.json: {field}" in r.stderr


def test_make_up_flows_in_a_valve_simulation():
    # The boom retracting at 0.1 m/s with every valve shut: its rod side
    # cavitates (pressure towards 0) unless a make-up valve feeds it.
    q, qd = np.array([0.0, 0.2, 0.25, 0.2]), np.array([0.0, -0.1, 0.0, 0.0])
    runs = {}
    for makeup in (False, True):
        d = excavator_dict()
        if makeup:
            d["links"][0]["cylinder"]["hydraulics"]["anti_cavitation"] = {"cracking_pressure": 3e4}
        arm = hydroarm.Arm.from_dict(d)
        runs[makeup] = arm.simulate(q, qd, 0.05, valves=np.zeros(3))
    bare, fed = runs[False], runs[True]
    assert np.all(bare.q_makeup_b == 0) and bare.p_b[:, 0].min() < 5e3
    assert fed.q_makeup_b[:, 0].max() > 0 and fed.p_b[:, 0].min() > 3e4
