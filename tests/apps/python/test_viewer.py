"""The 3-D viewer from Python: m2r.view and the viewer_data_* builders give the page `m2r view` writes for the
same file, byte for byte (an assembly, a plan, a recording), and data in the schema of docs/viewer.md."""
import json

import numpy as np
import pytest

import m2r
from conftest import examples


def cli_page(m2r_cli, path, out, *flags):
    m2r_cli("view", path, "-o", out, *flags)
    return out.read_text(encoding="utf-8")


def test_assembly_page_is_the_cli_page(m2r_cli, tmp_path):
    path = examples("assemblies", "quadruped.yaml")
    expected = cli_page(m2r_cli, path, tmp_path / "cli.html")
    asm = m2r.load_assembly(path)
    out = tmp_path / "py.html"
    page = m2r.view(asm, out)
    assert page == expected
    assert out.read_text(encoding="utf-8") == page
    data = m2r.viewer_data_assembly(asm)
    assert data["format"] == "m2r-view" and data["version"] == 1 and data["kind"] == "assembly"
    assert [m["id"] for m in data["modules"]] == asm.ids
    a = data["assemblies"][0]
    assert len(a["joints"]) == len(asm) and len(a["rest"]["poses"]) == 7 * 2 * len(asm)
    assert m2r.viewer_page(data) == expected
    assert m2r.viewer_page(json.dumps(data)) == expected
    # --support base: the same as support="base".
    assert m2r.view(asm, support="base") == cli_page(m2r_cli, path, tmp_path / "base.html", "--support", "base")


def rotation(qx, qy, qz, qw):
    return np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                     [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                     [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])


def test_assembly_poses_are_the_kinematics(tmp_path):
    asm = m2r.load_assembly(examples("assemblies", "two-branch.yaml"))
    q = np.linspace(-0.2, 0.2, len(asm))
    data = m2r.viewer_data_assembly(asm, q=q, support="base")
    poses = np.array(data["assemblies"][0]["rest"]["poses"]).reshape(-1, 7)
    k = m2r.forward_kinematics(asm, q)
    # The page's poses are written to the precision a picture needs (about 1e-7 m), not round-trip.
    for i in range(len(asm)):
        for f, T in ((0, k.T_world_a[i]), (1, k.T_world_b[i])):
            np.testing.assert_allclose(poses[2 * i + f, :3], T[:3, 3], rtol=0, atol=1e-6)
            np.testing.assert_allclose(rotation(*poses[2 * i + f, 3:]), T[:3, :3], rtol=0, atol=1e-6)


def test_plan_and_recording_pages_are_the_cli_pages(m2r_cli, tmp_path):
    plan_path = tmp_path / "plan.json"
    r = m2r.plan(examples("scenes", "six-free.yaml"), examples("scenes", "caterpillar.yaml"), time_limit=5)
    plan_path.write_text(r.to_json())
    expected = cli_page(m2r_cli, plan_path, tmp_path / "plan.html")
    plan = m2r.load_plan(str(plan_path))
    assert m2r.viewer_page(m2r.viewer_data_plan(plan, source=str(plan_path))) == expected
    assert m2r.view(plan, source=str(plan_path)) == expected
    data = m2r.viewer_data_plan(r.plan)
    assert data["kind"] == "plan" and len(data["plan"]["actions"]) == len(r.actions)

    rec_path = tmp_path / "rec.jsonl"
    m2r.simulate(m2r.load_world(examples("worlds", "six-free.yaml")), plan=r.plan, record=str(rec_path), threads=1)
    rec = m2r.read_recording(str(rec_path))
    assert m2r.view(rec) == cli_page(m2r_cli, rec_path, tmp_path / "rec.html")
    assert m2r.view(rec, rate=2) == cli_page(m2r_cli, rec_path, tmp_path / "rec2.html", "--rate", "2")
    data = m2r.viewer_data_recording(rec, rate=2)
    assert data["kind"] == "recording" and data["recording"]["end"]["modules"] == 6
    with pytest.raises(ValueError, match="rate"):
        m2r.viewer_data_recording(rec, rate=-1)


def test_viewer_errors(tmp_path):
    asm = m2r.load_assembly(examples("assemblies", "snake.yaml"))
    with pytest.raises(m2r.InputError):
        m2r.viewer_data_assembly(asm, q=np.full(len(asm), 10.0))
    with pytest.raises(ValueError, match="support"):
        m2r.viewer_data_assembly(asm, support="wall")
    with pytest.raises(ValueError, match=r"q: expected a float64 array of shape \(6,\)"):
        m2r.viewer_data_assembly(asm, q=np.zeros(3))
    with pytest.raises(TypeError, match="data"):
        m2r.viewer_page(3)
    with pytest.raises(ValueError, match="data: not JSON"):
        m2r.viewer_page("{")
