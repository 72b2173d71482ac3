"""Feasibility (m2r check), contact statics on the floor and the enumeration, each against the CLI's --json
(or its --list and --required-torque files) on the same inputs."""
import json

import numpy as np
import pytest

import m2r
from conftest import examples


def csv(v):
    return ",".join(repr(float(x)) for x in v)


@pytest.mark.parametrize("name", ["two-branch.yaml", "snake.yaml"])
def test_static_check_agrees_with_the_cli(name, cli_json):
    path = examples("assemblies", name)
    model = m2r.build_model(m2r.load_assembly(path))
    q = np.linspace(-0.4, 0.3, model.nq)
    j = cli_json("check", path, "--support", "base", "--q", csv(q), "--json")
    r = m2r.check_static(model, q)
    assert r["feasible"] == j["feasible"]
    for key in ("rating", "peak", "margin"):
        np.testing.assert_allclose(r[key], j[key], rtol=1e-12, atol=1e-12, err_msg=key)
    assert r["max_scale"] == pytest.approx(j["max_scale"], rel=1e-12)
    assert r["load_ratio"] == pytest.approx(j["load_ratio"], rel=1e-12)
    assert r["worst"]["joint"] == j["worst"]["joint"]
    assert r["samples"] == j["samples"] == 1


def test_sinusoid_check_agrees_with_the_cli(cli_json):
    path = examples("assemblies", "two-branch.yaml")
    model = m2r.build_model(m2r.load_assembly(path))
    A = np.array([0.1, 0.2, -0.1, 0.0, -0.2, 0.1])
    B = np.full(6, 0.25)
    j = cli_json("check", path, "--support", "base", "--A", csv(A), "--B", csv(B), "--t-end", "4", "--dt", "0.05",
                 "--json")
    r = m2r.check_sinusoid(model, A, B, t_end=4, dt=0.05)
    assert r["feasible"] == j["feasible"] and r["samples"] == j["samples"]
    np.testing.assert_allclose(r["peak"], j["peak"], rtol=1e-12, atol=1e-12)
    assert r["max_scale"] == pytest.approx(j["max_scale"], rel=1e-9)
    assert r["worst"]["joint"] == j["worst"]["joint"]
    assert r["worst"]["t"] == pytest.approx(j["worst"]["t"]) and r["worst"]["tau"] == pytest.approx(j["worst"]["tau"])
    assert r["tau"].shape == (j["samples"], model.nq)
    # The same motion as a sampled trajectory gives the same torques.
    t = np.arange(j["samples"]) * 0.05
    w = B * np.pi
    Q = (np.pi / 2) * A * np.sin(np.outer(t, w))
    Qd = (np.pi / 2) * A * w * np.cos(np.outer(t, w))
    Qdd = -(np.pi / 2) * A * w**2 * np.sin(np.outer(t, w))
    rt = m2r.check_trajectory(model, t, Q, Qd, Qdd)
    np.testing.assert_allclose(rt["tau"], r["tau"], atol=1e-9)


@pytest.mark.parametrize("name", ["quadruped.yaml", "snake.yaml", "ring.yaml"])
def test_contact_statics_agree_with_the_cli(name, cli_json):
    path = examples("assemblies", name)
    model = m2r.build_model(m2r.load_assembly(path))
    j = cli_json("check", path, "--support", "floor", "--json")
    r = m2r.contact_statics(model)
    assert r.status == j["status"]
    assert r.stable == j["stable"]
    assert r.feasible == j["feasible"]
    if j["load_ratio"] is None:
        assert not np.isfinite(r.load_ratio)
    else:
        assert r.load_ratio == pytest.approx(j["load_ratio"], rel=1e-9, abs=1e-12)
        assert r.binding_joint == j["binding_joint"]
    # Equilibrium of the reported forces: they carry the weight.
    if np.isfinite(r.load_ratio) and not model.num_loops:
        assert r.contact_forces[:, 2].sum() == pytest.approx(model.total_mass() * 9.81, rel=1e-9)
    assert r.contact_points.shape == r.contact_forces.shape == (len(r.contact_bodies), 3)
    # The load ratio scales inversely with the rating.
    r2 = m2r.contact_statics(model, rating=2 * model.effort)
    if np.isfinite(r.load_ratio):
        assert r2.load_ratio == pytest.approx(r.load_ratio / 2, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_enumeration_counts_agree_with_the_cli(n, cli_json):
    j = cli_json("enumerate", "--modules", n, "--json", "--no-progress")
    c = m2r.enumerate_counts(n)
    for key in ("descriptions", "collision_free", "non_isomorphic", "feasible", "rings"):
        assert c[key] == j[key], key
    assert c["descriptions"] == m2r.closed_form_descriptions(n)
    jc = cli_json("enumerate", "--modules", n, "--load-case", "cantilever", "--json", "--no-progress")
    assert m2r.enumerate_counts(n, load_case="cantilever")["feasible"] == jc["feasible"]
    jn = cli_json("enumerate", "--modules", n, "--level", "non_isomorphic", "--json", "--no-progress")
    assert m2r.enumerate_counts(n, level="non_isomorphic")["non_isomorphic"] == jn["non_isomorphic"]
    jm = cli_json("enumerate", "--modules", n, "--load-case", "motion", "--json", "--no-progress")
    assert m2r.enumerate_counts(n, load_case="motion")["feasible"] == jm["feasible"]


@pytest.mark.parametrize("n,level", [(3, "non_isomorphic"), (4, "non_isomorphic"), (4, "feasible"), (3, "collision_free")])
def test_representatives_are_the_cli_list(n, level, m2r_cli, tmp_path):
    out = tmp_path / "list.jsonl"
    m2r_cli("enumerate", "--modules", n, "--level", level, "--list", out, "--no-progress")
    expected = out.read_text().splitlines()
    it = m2r.representatives(n, level=level)
    got = [r.assembly.to_json() for r in it]
    assert got == expected
    assert all(json.loads(x)["modules"] for x in got)


def test_representatives_iterate_lazily():
    it = m2r.representatives(6, level="non_isomorphic")
    first = [next(it) for _ in range(3)]
    assert all(isinstance(r, m2r.Representative) and len(r.assembly) == 6 for r in first)
    assert iter(it) is it


def test_required_torques_agree_with_the_cli(m2r_cli, tmp_path):
    out = tmp_path / "req.csv"
    m2r_cli("enumerate", "--modules", 4, "--required-torque", out, "--no-progress")
    rows = [ln.split(",") for ln in out.read_text().splitlines() if ln and ln[0].isdigit()]
    recs = m2r.required_torques(4)
    assert len(recs) == len(rows)
    for rec, row in zip(recs, rows):
        assert rec["slots"] == row[2]
        assert ("ring" if rec["ring"] else "tree") == row[1]
        if row[4] == "inf":
            assert not np.isfinite(rec["load_ratio"])
        else:
            assert rec["load_ratio"] == pytest.approx(float(row[4]), rel=1e-15)
            assert rec["required"] == pytest.approx(float(row[5]), rel=1e-15)
        assert rec["stable"] == (row[-1] == "true")


def test_enumeration_errors():
    with pytest.raises(m2r.InputError, match="enumeration level 'nope' is unknown"):
        m2r.enumerate_counts(3, level="nope")
    with pytest.raises(m2r.InputError):
        m2r.enumerate_counts(16)


def sinusoid(A, B, t):
    w = B * np.pi
    return ((np.pi / 2) * A * np.sin(np.outer(t, w)), (np.pi / 2) * A * w * np.cos(np.outer(t, w)),
            -(np.pi / 2) * A * w**2 * np.sin(np.outer(t, w)))


@pytest.mark.parametrize("amplitude", [0.0, 0.02])
def test_floor_trajectory_agrees_with_the_cli(amplitude, cli_json, tmp_path):
    # The configuration of 4 the enumeration found feasible on the floor (upright at its best base) that
    # stands with the widest margin, as a file. At rest it stands; the small motion lifts it onto one point.
    reps = [r for r in m2r.representatives(4, level="feasible") if r.kind == "tree"]
    rep = max(reps, key=lambda r: m2r.contact_statics(m2r.build_model(r.assembly)).rest_margin)
    path = tmp_path / "feasible.yaml"
    path.write_text(rep.assembly.to_yaml())
    model = m2r.build_model(m2r.load_assembly(str(path)))
    A, B = np.full(model.nq, amplitude), np.full(model.nq, 0.25)
    j = cli_json("check", path, "--support", "floor", "--A", csv(A), "--B", csv(B), "--t-end", "8", "--dt", "0.5",
                 "--json")
    t = np.arange(17) * 0.5
    r = m2r.check_trajectory_on_floor(model, t, *sinusoid(A, B, t), dynamic=True)
    assert r["feasible"] == j["feasible"]
    assert all(r["stable"]) == j["stable"]
    assert r["load_ratio"].shape == (17,) and len(r["stable"]) == 17
    if j["load_ratio"] is None:
        assert not np.isfinite(r["worst_load_ratio"]) and r["first_infeasible"] >= 0
        return
    assert j["feasible"] and r["first_infeasible"] == -1
    assert r["worst_load_ratio"] == pytest.approx(j["load_ratio"], rel=1e-9)
    assert r["worst_sample"] * 0.5 == pytest.approx(j["t"])
    # At rest every instant is contact_statics, and contact_dynamics with zero rates.
    rs = m2r.contact_statics(model)
    np.testing.assert_allclose(r["load_ratio"], rs.load_ratio, rtol=1e-12)
    z = np.zeros(model.nq)
    assert m2r.contact_dynamics(model, z, z, z).load_ratio == pytest.approx(rs.load_ratio, rel=1e-12)
