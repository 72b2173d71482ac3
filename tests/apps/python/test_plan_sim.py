"""Planning, replay and simulation against `m2r plan`, `m2r replay` and `m2r simulate` on the same inputs."""
import json

import numpy as np
import pytest

import m2r
from conftest import SOURCE_DIR, examples

TWO_FREE = """name: two free
floor: {size: [2, 2]}
assemblies:
  - assembly: {name: a, modules: [m1]}
    pose: {x: 0, y: 0, yaw: 0}
  - assembly: {name: b, modules: [m2]}
    pose: {x: 0.25, y: 0.3, yaw: 1.0}
"""
PAIR = """name: pair
modules: [m1, m2]
base: m1
connections:
  - {active: m2, passive: m1, face: C2, orientation: 0}
"""

# Keys of PLAN.json that depend on the machine, not the plan.
TIMING = ("planning_seconds",)


@pytest.fixture
def files(tmp_path):
    (tmp_path / "two-free.yaml").write_text(TWO_FREE)
    (tmp_path / "pair.yaml").write_text(PAIR)
    return tmp_path


def without_timing(text):
    j = json.loads(text)
    for k in TIMING:
        j.pop(k, None)
    return j


def test_plan_agrees_with_the_cli(files, m2r_cli, cli_json):
    start, goal = files / "two-free.yaml", files / "pair.yaml"
    out = files / "plan.json"
    j = cli_json("plan", start, goal, "--seed", 3, "--time-limit", 20, "-o", out, "--json")
    r = m2r.plan(str(start), str(goal), seed=3, time_limit=20)
    assert r.feasible == j["feasible"] and r.verdict == j["verdict"] == "planned"
    assert r.lower_bound == j["lower_bound"] and r.optimal == j["optimal"]
    assert len(r.actions) == j["steps"]
    assert r.plan.docks == j["docks"] and r.plan.undocks == j["undocks"]
    assert r.plan.duration == pytest.approx(j["duration_s"], rel=1e-12)
    assert without_timing(r.to_json()) == without_timing(out.read_text())
    # The actions as Python objects, with the path arrays of the JSON.
    plan_json = json.loads(out.read_text())
    for a, ja in zip(r.actions, plan_json["actions"]):
        assert a["type"] == ja["type"]
        assert set(a) == set(ja), a["type"]
        assert a["t"] == ja["t"] and a["duration"] == ja["duration"]
        if a["type"] in ("drive", "set_joints"):
            np.testing.assert_array_equal(a["path"], np.array(ja["path"]))
        if a["type"] == "drive":
            assert a["module"] == ja["module"] and a["path"].shape[1] == 3
    assert {a["type"] for a in r.actions} >= {"dock"}
    # The plan replays, in Python and in the CLI.
    rp = m2r.replay(str(start), r.plan)
    assert rp["ok"], rp
    mine = files / "mine.json"
    mine.write_text(r.to_json())
    jr = cli_json("replay", start, mine, "--json")
    assert jr["ok"] is True
    # Scenes as objects give the same plan.
    r2 = m2r.plan(m2r.load_scene(str(start)), m2r.load_scene_or_assembly(str(goal)), seed=3, time_limit=20)
    assert without_timing(r2.to_json()) == without_timing(r.to_json())
    assert r.final_scene.module_count == 2


def test_every_undock_variant_is_the_cli_flag(files, m2r_cli, cli_json):
    start, goal = files / "two-free.yaml", files / "pair.yaml"
    out = files / "variants.json"
    j = cli_json("plan", start, goal, "--seed", 3, "--time-limit", 20, "--every-undock-variant", "-o", out, "--json")
    r = m2r.plan(str(start), str(goal), seed=3, time_limit=20, every_undock_variant=True)
    assert r.verdict == j["verdict"] == "planned" and r.optimal == j["optimal"]
    assert without_timing(r.to_json()) == without_timing(out.read_text())
    assert m2r.replay(str(start), r.plan)["ok"]


def test_toppling_budget_is_the_cli_flag(files, cli_json):
    start, goal = files / "two-free.yaml", files / "pair.yaml"
    out = files / "toppling.json"
    j = cli_json("plan", start, goal, "--seed", 3, "--time-limit", 20, "--toppling-budget", 1, "-o", out, "--json")
    r = m2r.plan(str(start), str(goal), seed=3, time_limit=20, toppling_budget=1.0)
    assert r.verdict == j["verdict"] == "planned" and r.optimal == j["optimal"]
    assert without_timing(r.to_json()) == without_timing(out.read_text())
    for bad in (-0.5, 2.0, float("nan")):
        with pytest.raises(ValueError, match="toppling_budget"):
            m2r.plan(str(start), str(goal), toppling_budget=bad)
    out0 = files / "wide.json"
    j = cli_json("plan", start, goal, "--seed", 3, "--time-limit", 20, "--full-budget-joints", 0, "-o", out0, "--json")
    r = m2r.plan(str(start), str(goal), seed=3, time_limit=20, full_budget_joints=0)
    assert r.verdict == j["verdict"] == "planned" and r.optimal == j["optimal"]
    assert without_timing(r.to_json()) == without_timing(out0.read_text())
    with pytest.raises(ValueError, match="full_budget_joints"):
        m2r.plan(str(start), str(goal), full_budget_joints=-1)


def test_per_query_time_limits_are_the_cli_flags(files, cli_json):
    start, goal = files / "two-free.yaml", files / "pair.yaml"
    out = files / "limits.json"
    j = cli_json("plan", start, goal, "--seed", 3, "--time-limit", 20, "--joint-time-limit", 0.05,
                 "--drive-time-limit", 0.2, "-o", out, "--json")
    r = m2r.plan(str(start), str(goal), seed=3, time_limit=20, joint_time_limit=0.05, drive_time_limit=0.2)
    assert r.verdict == j["verdict"] == "planned" and r.optimal == j["optimal"]
    assert without_timing(r.to_json()) == without_timing(out.read_text())
    # Refused by planReconfiguration, naming PlanRequest's field.
    for name, field in (("joint_time_limit", r"joints\.time_limit"), ("drive_time_limit", r"drive\.time_limit")):
        for bad in (0.0, -1.0, float("nan"), float("inf")):
            with pytest.raises(ValueError, match=field):
                m2r.plan(str(start), str(goal), **{name: bad})


def test_plan_without_a_plan(files):
    r = m2r.plan(str(files / "pair.yaml"), str(files / "two-free.yaml"), time_limit=0.001)
    if not r.feasible:
        assert r.plan is None and r.actions == []
        with pytest.raises(ValueError, match="no plan"):
            r.to_json()
    with pytest.raises(ValueError, match="time_limit"):
        m2r.plan(str(files / "pair.yaml"), str(files / "pair.yaml"), time_limit=-1)
    with pytest.raises(TypeError, match="start"):
        m2r.plan(3, str(files / "pair.yaml"))


def test_load_plan_round_trip(files, m2r_cli):
    out = files / "plan.json"
    m2r_cli("plan", files / "two-free.yaml", files / "pair.yaml", "--seed", 3, "-o", out)
    p = m2r.load_plan(str(out))
    assert p.to_json() == out.read_text()
    assert p.mapping.keys() == {"m1", "m2"}


def test_simulation_agrees_with_the_cli(tmp_path, cli_json):
    world = examples("worlds", "six-free.yaml")
    rec_cli, rec_py = tmp_path / "cli.jsonl", tmp_path / "py.jsonl"
    j = cli_json("simulate", world, "--seed", 3, "--duration", 20, "--threads", 1, "--record", rec_cli, "--json")
    w = m2r.load_world(world)
    assert w.seed == 7 and w.goal_kind == "scene" and w.scene.module_count == 6
    r = m2r.simulate(w, seed=3, duration=20, threads=1, record=str(rec_py))
    assert set(r) == set(j)
    for k in j:
        if k != "wall_seconds":
            assert r[k] == j[k], k
    # The same run records the same file.
    assert rec_py.read_text() == rec_cli.read_text()
    rec = m2r.read_recording(str(rec_py))
    assert rec.modules == ["f1", "f2", "f3", "f4", "f5", "f6"] and rec.seed == 3
    assert len(rec) == len(rec.times) > 1
    assert np.all(np.diff(rec.times) > 0)
    T, alpha = rec.state_at(-1)
    assert T.shape == (6, 4, 4) and alpha.shape == (6,)
    assert rec.end["modules"] == 6
    assert m2r.check_recording(rec)["ok"]


def test_simulate_a_plan_object(tmp_path):
    world = examples("worlds", "six-free.yaml")
    r = m2r.plan(examples("scenes", "six-free.yaml"), examples("scenes", "caterpillar.yaml"), time_limit=5)
    assert r.feasible
    s = m2r.simulate(m2r.load_world(world), plan=r.plan, threads=1)
    assert s["completed"] and s["final_matches_goal"] and s["docks"] == 5
    with pytest.raises(ValueError, match="physics"):
        m2r.simulate(m2r.load_world(world), physics="nope")


def test_plan_evaluation_budget():
    # Six free modules towards the snake run to the time limit without a budget (test_sigint.py); a budget
    # of successor evaluations ends the search at the same point on every machine, whatever the clock.
    start, goal = examples("scenes", "six-free.yaml"), examples("assemblies", "snake.yaml")
    runs = [m2r.plan(start, goal, time_limit=60, max_evaluations=30) for _ in range(2)]
    for r in runs:
        assert r.verdict == "no plan in time" and not r.feasible and r.plan is None
        assert 0 < r.evaluated <= 30
    assert runs[0].expanded == runs[1].expanded and runs[0].evaluated == runs[1].evaluated
    with pytest.raises(ValueError, match="max_evaluations"):
        m2r.plan(start, goal, max_evaluations=-1)
