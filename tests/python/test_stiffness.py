"""RK45's stiffness test and the ``auto`` method, from Python: a stiff
valve-driven arm (a typo of viscous friction 2e9 N·s/m) ends quickly with
reason ``"stiff"`` and a message that names RODAS; ``method="auto"``
switches there and finishes; an arm that is not stiff runs as before."""

import numpy as np
import pytest

import hydroarm

Q0 = np.array([0.0, 0.2, 0.25, 0.2])
SPOOL = np.array([0.3, 0.0, 0.0])


def excavator(viscous=None):
    d = hydroarm.Arm.preset("compact-excavator").description
    if viscous is not None:
        for link in d["links"]:
            link["cylinder"]["hydraulics"].setdefault("friction", {})["viscous"] = viscous
    return hydroarm.Arm.from_dict(d)


def run(arm, method, t_end=0.2):
    return arm.simulate(Q0, np.zeros(4), t_end, valves=SPOOL, t_eval=[0.1, t_end], method=method)


def test_rk45_names_stiffness_and_auto_solves_it():
    arm = excavator(viscous=2e9)
    rk = run(arm, "RK45")
    assert rk.reason == "stiff" and rk.status == -1 and not rk.success
    assert "method RODAS" in rk.message and "auto" in rk.message
    assert rk.n_accepted < 5000 and rk.t_final < 0.01
    assert rk.switched_at is None
    auto = run(arm, "auto")
    assert auto.reason == "completed", auto.message
    assert auto.switched_at == rk.t_final
    rodas = run(arm, "RODAS")
    assert rodas.reason == "completed", rodas.message
    np.testing.assert_allclose(auto.q[-1], rodas.q[-1], rtol=1e-4, atol=1e-6)


def test_auto_is_rk45_where_not_stiff():
    arm = excavator()
    rk, auto = run(arm, "RK45", 1.0), run(arm, "auto", 1.0)
    assert rk.reason == auto.reason == "completed"
    assert auto.switched_at is None
    np.testing.assert_array_equal(auto.q, rk.q)
    np.testing.assert_array_equal(auto.p_a, rk.p_a)


def test_unknown_method_names_auto():
    with pytest.raises(hydroarm.OptionError, match="auto"):
        run(excavator(), "LSODA")
