"""Design studies (hydroarm.study): parameter paths, samplers, studies on the
paper's arm and the excavator with failing designs as rows, metric values
against the plain API, the optimiser, the command line, and a 2-worker Dask
LocalCluster whose table equals the local one exactly."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import hydroarm
from hydroarm import paper, study
from hydroarm.study import StudyError
from cli_run import EXC, read_csv, run_cli

pd = pytest.importorskip("pandas")

PF = ("peak_force", {"samples": 200, "cylinders": ["cylinder1"]})


def _hid(arm, q, qd, qdd):
    """Hydraulic inverse dynamics of a batch, every state checked to succeed."""
    h, status = arm.hydraulic_inverse_dynamics(q, qd, qdd, errors="nan")
    assert all(s == "" for s in status)
    return h


# ------------------------------------------------------------------ parameters

def test_parameter_paths_resolve_to_numbers_by_name_or_index():
    ex = hydroarm.Arm.preset(EXC)
    p = study.parameter(ex, "links.boom.points.D.0")
    assert p.keys == ("links", 0, "points", "D", 0) and p.value == 1.025
    assert study.parameter(ex, "links.1.cylinder.closed_length").value == 1.046
    assert study.parameter(ex, "links.stick.cylinder.hydraulics.bore").value == 0.075
    assert study.parameter(ex, "links.-1.mass").keys == ("links", 2, "mass")
    assert study.parameter(ex, "base.points.C.1").value == -0.264
    a = hydroarm.Arm()
    assert study.parameter(a, "l22").flat and study.parameter(a, "l22").value == 0.4


@pytest.mark.parametrize("path, words", [
    ("links.boom.pointz.D.0", ["has no key 'pointz'", "its keys are: name, pivot, mass", "points", "cylinder"]),
    ("links.arm.mass", ["'arm' is not an entry", "0 … 2", "boom, stick, bucket"]),
    ("links.7.mass", ["'7' is not an entry"]),
    ("links.boom.points", ["is a table", "keys: A, D, E", "not a number"]),
    ("links.boom.cylinder.stroke", ["is a list", "entries 0 … 1"]),
    ("links.boom.cylinder.mode", ["'left'", "not a number"]),
    ("links.boom.mass.x", ["the value 227.343, which has no 'x'"]),
    ("payload.mass", ["has no key 'payload'", "optional field"]),
    ("l22", ["flat parameter of the paper's arm", "description", "links.boom.points.C.0"]),
])
def test_bad_parameter_paths_say_where_and_what_is_valid(path, words):
    with pytest.raises(StudyError) as e:
        study.parameter(hydroarm.Arm.preset(EXC), path)
    msg = str(e.value)
    assert path in msg or path == "l22"
    for w in words:
        assert w in msg, (w, msg)
    assert isinstance(e.value, ValueError)


def test_designs_set_the_number_and_keep_the_paper_rules():
    a = hydroarm.Arm()
    params = [study.parameter(a, "l23"), study.parameter(a, "links.boom.mass")]
    d = study.build_design(a, params, [0.15, 70.0])
    assert d.description["links"][0]["points"]["H"] == [0.15, 0.0]
    assert d.description["links"][0]["mass"] == 70.0
    # l21 followed l23 (l23 + l21 = l2): the same arm as the flat parameters say
    flat = study.build_design(a, params[:1], [0.15])
    assert flat == paper.replace(a, l23=0.15, l21=0.45) and flat.params["l21"] == pytest.approx(0.45)


# ------------------------------------------------------------------ samplers

def test_latin_hypercube_has_one_design_per_stratum_and_is_seeded():
    b = [[0.0, 1.0], [-2.0, 2.0], [10.0, 10.5]]
    x = study.latin_hypercube(b, 50, seed=3)
    assert x.shape == (50, 3)
    for j, (lo, hi) in enumerate(b):
        strata = np.floor((x[:, j] - lo) / (hi - lo) * 50).astype(int)
        assert sorted(strata) == list(range(50))
    assert np.array_equal(x, study.latin_hypercube(b, 50, seed=3))
    assert not np.array_equal(x, study.latin_hypercube(b, 50, seed=4))
    r = study.random_samples(b, 1000, seed=3)
    assert np.array_equal(r, study.random_samples(b, 1000, seed=3))
    assert np.all(r >= np.array(b)[:, 0]) and np.all(r <= np.array(b)[:, 1])
    # random sampling, unlike the hypercube, leaves strata empty
    assert len(np.unique(np.floor(study.random_samples(b, 50, seed=3)[:, 0] * 50))) < 50
    g = study.grid([[1, 2], [3, 4, 5]])
    assert g.tolist() == [[1, 3], [1, 4], [1, 5], [2, 3], [2, 4], [2, 5]]
    with pytest.raises(StudyError, match="low <= high"):
        study.latin_hypercube([[1.0, 0.0]], 5)


# ------------------------------------------------------------------ studies

def test_paper_study_rows_match_the_plain_api_and_failures_are_rows():
    a = hydroarm.Arm()
    # the third: loop 2 cannot close at the path's d7; the fourth breaks a rule of the model
    X = np.array([[0.40, 0.20], [0.45, 0.15], [0.42, 0.35], [-0.1, 0.2]])
    mets = [PF, ("peak_pressure", {"samples": 200}), ("min_transmission_angle", {"samples": 200})]
    df = study.run_study(a, ["l22", "l23"], mets, X, workers=1)
    assert list(df["ok"]) == [True, True, False, False]
    assert df["reason"][2] == ("peak_force: ClosureError: state 0: loop 2 cannot close at d7 = 0.1: it closes only "
                               "for d7 in [0.15000000000000002, 0.65]")
    assert df["reason"][3].startswith("design: ParameterError:") and "l22" in df["reason"][3]
    assert df.iloc[2:][["peak_force.cylinder1", "peak_pressure.pump"]].isna().all().all()
    assert list(df.columns[:3]) == ["design", "l22", "l23"] and list(df.columns[-2:]) == ["ok", "reason"]
    t = np.linspace(0.0, paper.T_END, 200)
    q, qd, qdd = paper.fk_inputs(t)
    for i in (0, 1):
        arm = paper.arm(**dict(a.params, l22=X[i, 0], l23=X[i, 1], l21=0.6 - X[i, 1]))
        f, status = arm.inverse_dynamics(q, qd, qdd, errors="nan")
        assert df["peak_force.cylinder1"][i] == np.max(np.abs(f[:, 1]))
        h = _hid(arm, q, qd, qdd)
        assert df["peak_pressure.cylinder2"][i] == np.max(h["p_loaded"][:, 1])
        mu, _ = arm.transmission_angles(q, errors="nan")
        acute = np.minimum(np.abs(mu), math.pi - np.abs(mu)).min(axis=0)
        assert df["min_transmission_angle.loop1"][i] == acute[0]
        assert df["min_transmission_angle.min"][i] == acute.min()
    st = df.attrs["study"]
    assert st["designs"] == 4 and st["where"] == "local" and 0 < st["utilisation"] <= 1.0 + 1e-9


def test_excavator_study_over_description_paths_with_a_failing_design():
    ex = hydroarm.Arm.preset(EXC)
    names = ["links.boom.points.D.0", "links.bucket.cylinder.hydraulics.bore"]
    X = np.array([[1.025, 0.065], [1.05, 0.07], [0.40, 0.065]])  # the last: the boom's loop closes nowhere
    mets = [("peak_pressure", {"trajectory": "demo", "samples": 100}),
            ("peak_force", {"trajectory": "demo", "samples": 100, "model": "hydraulic", "label": "F"})]
    df = study.run_study(ex, names, mets, X, workers=1, chunk_size=2)
    assert list(df["ok"]) == [True, True, False]
    assert "boom_cylinder cannot close" in df["reason"][2]
    # the first design is the preset itself
    from hydroarm.trajectory import demo_trajectory

    tr = demo_trajectory(ex, 100)
    h = _hid(ex, tr.q, tr.qd, tr.qdd)
    assert df["peak_pressure.bucket_cylinder"][0] == np.max(h["p_loaded"][:, 2])
    assert df["F.boom_cylinder"][0] == np.max(np.abs(h["force"][:, 0]))
    # a bigger bucket bore: the same force on more area, a lower pressure
    assert df["peak_pressure.bucket_cylinder"][1] < df["peak_pressure.bucket_cylinder"][0]
    # chunking does not change a bit
    assert df.equals(study.run_study(ex, names, mets, X, workers=1, chunk_size=1))


def test_a_path_the_design_cannot_follow_is_its_reason():
    a = hydroarm.Arm()
    df = study.run_study(a, ["l22"], [("peak_force", {"trajectory": "paper_tool", "samples": 101})],
                         [[0.45], [0.35]], workers=1)
    assert list(df["ok"]) == [True, False]
    assert df["reason"][1].startswith("peak_force: ReachError: point 0:")


def test_study_errors_before_it_starts():
    a = hydroarm.Arm()
    with pytest.raises(StudyError, match="unknown metric 'peak'; the metrics are: peak_force"):
        study.run_study(a, ["l22"], ["peak"], [[0.4]])
    with pytest.raises(StudyError, match="unknown option 'sample'; its options are: trajectory, samples"):
        study.run_study(a, ["l22"], [("peak_force", {"sample": 3})], [[0.4]])
    with pytest.raises(StudyError, match=r"samples must be \(N, 2\)"):
        study.run_study(a, ["l22", "l23"], [PF], [[0.4]])
    with pytest.raises(StudyError, match="cylinder 'boom' is not one of"):
        study.run_study(a, ["l22"], [("peak_force", {"cylinders": ["boom"]})], [[0.4]])
    with pytest.raises(StudyError, match="paper's path, for an arm with the paper's coordinates"):
        study.run_study(hydroarm.Arm.preset(EXC), ["links.boom.mass"], [("peak_force", {"trajectory": "paper"})],
                        [[200.0]])
    with pytest.raises(StudyError, match="given twice"):
        study.run_study(a, ["l22", "l22"], [PF], [[0.4, 0.4]])


def test_optimize_design_finds_the_constrained_optimum_on_the_paper_arm():
    a = hydroarm.Arm()
    path = {"trajectory": "paper_tool", "samples": 201}
    mets = [("peak_force", dict(path, cylinders=["cylinder1"])), ("min_transmission_angle", path)]
    res = study.optimize_design(a, ["l22", "l23"], [(0.40, 0.58), (0.20, 0.30)], mets, "peak_force.cylinder1",
                                constraints=[("min_transmission_angle.loop1", ">=", 0.5)])
    assert res.feasible and res.value < res.start_value
    assert res.row["min_transmission_angle.loop1"] == pytest.approx(0.5, abs=2e-3)
    assert res.x["l23"] == pytest.approx(0.20, abs=2e-3)
    # a design failing on the way is penalised, not fatal, and its reason kept
    res = study.optimize_design(a, ["l22"], [(0.30, 0.50)], [("peak_force", dict(path, cylinders=[0]))],
                                "peak_force.cylinder1", x0=[0.45], maximize=True)
    assert res.value >= res.start_value
    assert all("ReachError" in r for _, r in res.failures)
    with pytest.raises(StudyError, match="not a working design: peak_force: ReachError"):
        study.optimize_design(a, ["l22"], [(0.30, 0.50)], [("peak_force", path)], "peak_force.cylinder1",
                              x0=[0.35])


def _mid(arm):
    """Mid-travel of every stroke (within where its loop closes), slew 0: computed here."""
    k = arm.links
    lim = arm.coordinate_limits[arm.n - k:]
    dom = arm.assembly_domain
    lo, hi = np.maximum(lim[:, 0], dom[:, 0]), np.minimum(lim[:, 1], dom[:, 1])
    q = np.zeros(arm.n)
    q[arm.n - k:] = 0.5 * (lo + hi)
    return q


def test_workspace_lift_capacity_and_breakout_metrics_against_the_plain_api():
    from hydroarm.workspace import workspace

    ex = hydroarm.Arm.preset(EXC)
    names = ["links.bucket.cylinder.hydraulics.bore"]
    mets = [("workspace", {"samples": 7, "edge_samples": 31}),
            ("lift_capacity", {"points": [[2.0, 0.0], [3.0, 0.5]]}),
            "breakout_force"]
    df = study.run_study(ex, names, mets, [[0.065], [0.075]], workers=1)
    assert list(df["ok"]) == [True, True], list(df["reason"])
    ws = workspace(ex, samples=7, edge_samples=31)
    assert df["workspace.max_reach"][0] == ws.extremes["max_reach"]["value"]
    assert df["workspace.max_depth"][0] == ws.extremes["max_depth"]["value"]
    x, z = ws.boundary[:-1, 0], ws.boundary[:-1, 1]
    area = 0.5 * abs(np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z))
    assert df["workspace.area"][0] == pytest.approx(area, rel=1e-12)
    lc = ex.lift_capacity(np.array([2.0, 3.0]), np.array([0.0, 0.5]))
    assert [df["lift_capacity.p0"][0], df["lift_capacity.p1"][0]] == list(lc["capacity"])
    assert df["lift_capacity.min"][0] == min(lc["capacity"])
    dig = ex.digging_force(_mid(ex), "bucket_cylinder")
    assert df["breakout_force.force"][0] == float(dig["force"])
    assert df["breakout_force.limit"][0] == str(dig["limit"])
    # a bigger bucket bore: more calculated force at the same relief pressure
    assert df["breakout_force.hydraulic"][1] > df["breakout_force.hydraulic"][0]
    # a lift point out of reach: the design's reason, not a crash
    far = study.run_study(ex, names, [("lift_capacity", {"points": [[2.0, 0.0], [40.0, 0.0]]})], [[0.065]],
                          workers=1)
    assert not far["ok"][0] and far["reason"][0] == ("lift_capacity: ReachError: point 1 (reach 40 m, height 0 m): "
                                                     "target E = (40, 0, 0) m is unreachable: out of reach of the links")


# ------------------------------------------------------------------ command line

def test_cli_study_writes_the_table_and_the_report(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('arm = "my-hoan-2019"\nsampler = "grid"\n'
                    '[[parameters]]\npath = "l22"\nvalues = [0.4, 0.45]\n'
                    '[[parameters]]\npath = "links.boom.points.H.0"\nrange = [0.2, 0.5]\nsteps = 2\n'
                    '[[metrics]]\nname = "peak_force"\nsamples = 100\n')
    out = tmp_path / "o"
    rc, stdout, stderr = run_cli("study", str(spec), "--out", str(out), "--workers", "1")
    assert rc == 0, stderr
    assert "4 designs of my-hoan-2019: 2 work" in stdout
    header, rows = read_csv(out / "study.csv")
    assert header == ["design", "l22", "links.boom.points.H.0", "peak_force.cylinder1", "peak_force.cylinder2",
                      "ok", "reason"]
    assert [r[-2] for r in rows] == ["True", "False", "True", "False"]
    df = study.run_study(hydroarm.Arm(), ["l22", "links.boom.points.H.0"], [("peak_force", {"samples": 100})],
                         study.grid([[0.4, 0.45], [0.2, 0.5]]), workers=1)
    assert [float(r[3]) for r in rows if r[-2] == "True"] == list(df["peak_force.cylinder1"][df.ok])
    report = (out / "report.md").read_text()
    assert "ms per design" in report and "| 2 | peak_force: ClosureError |" in report
    assert str(tmp_path) not in report
    # a bad spec: exit 1, the key named
    spec.write_text('sampler = "lhs"\nn = 3\n[[parameters]]\npath = "links.boom.massx"\nrange = [1, 2]\n'
                    '[[metrics]]\nname = "peak_force"\n')
    rc, _, stderr = run_cli("study", str(spec), "--out", str(out))
    assert rc == 1 and "has no key 'massx'" in stderr


def test_example_spec_reads():
    from hydroarm.cli_study import load_spec, spec_study

    path = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "study_paper.toml")
    if not os.path.exists(path):
        pytest.skip("not run from a clone of the repository")
    arm, names, metrics, X, _ = spec_study(load_spec(path))
    assert names == ["l22", "l23"] and X.shape == (2000, 2) and len(metrics) == 3


def test_local_worker_processes_give_the_same_table(monkeypatch):
    monkeypatch.setattr(study, "LOCAL_PROCESS_SECONDS", 0.0)  # a pool even for a study this short
    a = hydroarm.Arm()
    X = study.latin_hypercube([[0.30, 0.55], [0.10, 0.25]], 24, seed=5)
    mets = [PF, ("min_transmission_angle", {"samples": 200})]
    pool = study.run_study(a, ["l22", "l23"], mets, X, workers=2, chunk_size=5)
    assert pool.attrs["study"]["workers"] == 2 and pool.attrs["study"]["chunks"] == 5
    here = study.run_study(a, ["l22", "l23"], mets, X, workers=1, chunk_size=24)
    assert here.attrs["study"]["workers"] == 1
    assert 0 < pool["ok"].sum() < len(X) and pool.equals(here)


# ------------------------------------------------------------------ Dask

def test_dask_local_cluster_gives_the_local_table_exactly(tmp_path):
    distributed = pytest.importorskip("distributed")
    ex = hydroarm.Arm.preset(EXC)
    names = ["links.stick.points.F.1", "links.boom.cylinder.closed_length"]
    X = study.latin_hypercube([[0.10, 0.20], [0.85, 0.95]], 40, seed=7)
    X[5] = [0.158, 0.2]  # a design that does not assemble
    mets = [("peak_pressure", {"trajectory": "demo", "samples": 100}), ("min_transmission_angle", {"over": "strokes"})]
    local = study.run_study(ex, names, mets, X, workers=1, chunk_size=7)
    assert not local["ok"][5] and local["ok"].sum() >= 30
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        remote = study.run_study(ex, names, mets, X, client=client, chunk_size=7)
        # the command line on the same cluster, and here
        spec = tmp_path / "s.json"
        spec.write_text('{"arm": "compact-excavator", "sampler": "random", "n": 6, "seed": 2, "parameters": '
                        '[{"path": "links.boom.mass", "range": [150, 300]}], "metrics": [{"name": "peak_force", '
                        '"trajectory": "demo", "samples": 50}]}')
        rc, _, err = run_cli("study", str(spec), "--out", str(tmp_path / "d"), "--scheduler",
                             cluster.scheduler_address, "--chunk-size", "2", "-q")
        assert rc == 0, err
    rc, _, err = run_cli("study", str(spec), "--out", str(tmp_path / "l"), "--workers", "1", "-q")
    assert rc == 0, err
    assert (tmp_path / "d" / "study.csv").read_text() == (tmp_path / "l" / "study.csv").read_text()
    assert remote.attrs["study"]["where"] == "dask" and remote.attrs["study"]["workers"] == 2
    assert remote.equals(local)
