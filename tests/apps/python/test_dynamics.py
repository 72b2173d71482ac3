"""Model/Data and the dynamics algorithms: agreement with `m2r model --json` and `m2r kinematics --json` on
the same inputs, and identities between the algorithms (M a + C v + N == rnea, aba(rnea(a)) == a, the
paper's global form == the recursive algorithms, the floating base's joint rows == the fixed base's)."""
import numpy as np
import pytest

import m2r
from conftest import examples

ASSEMBLIES = ["two-branch.yaml", "snake.yaml", "quadruped.yaml"]


def state(model, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(model.lower * 0.8, model.upper * 0.8)
    v = rng.uniform(-1, 1, model.nq)
    a = rng.uniform(-2, 2, model.nq)
    return q, v, a


def csv(v):
    return ",".join(repr(float(x)) for x in v)


@pytest.mark.parametrize("name", ASSEMBLIES)
def test_model_agrees_with_the_cli(name, cli_json):
    path = examples("assemblies", name)
    model = m2r.build_model(m2r.load_assembly(path))
    data = m2r.Data(model)
    q, v, a = state(model, seed=7)
    j = cli_json("model", path, "--q", csv(q), "--qd", csv(v), "--qdd", csv(a), "--json")
    assert j["joints"] == model.joint_names
    np.testing.assert_allclose(m2r.crba(model, data, q), np.array(j["M"]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(m2r.coriolis(model, data, q, v), np.array(j["C"]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(m2r.gravity(model, data, q), np.array(j["N"]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(m2r.rnea(model, data, q, v, a), np.array(j["tau"]), rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name", ASSEMBLIES)
def test_paper_global_form_agrees_with_the_cli(name, cli_json):
    path = examples("assemblies", name)
    model = m2r.build_model(m2r.load_assembly(path))
    q, v, _ = state(model, seed=11)
    j = cli_json("model", path, "--q", csv(q), "--qd", csv(v), "--paper", "--json")
    gf = m2r.GlobalForm(model)
    M, C, N = m2r.global_form(model, gf, q, v)
    np.testing.assert_allclose(M, np.array(j["M"]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(C, np.array(j["C"]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(N, np.array(j["N"]), rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(gf.M, M)  # the view shows the same buffer


@pytest.mark.parametrize("name", ASSEMBLIES)
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_identities(name, seed):
    model = m2r.build_model(m2r.load_assembly(examples("assemblies", name)))
    data = model.create_data()
    q, v, a = state(model, seed)
    tau = m2r.rnea(model, data, q, v, a)
    M = m2r.crba(model, data, q)
    C = m2r.coriolis(model, data, q, v)
    N = m2r.gravity(model, data, q)
    scale = 1 + np.abs(tau).max()
    np.testing.assert_allclose(M @ a + C @ v + N, tau, atol=1e-12 * scale, err_msg=f"seed {seed}")
    np.testing.assert_allclose(M, M.T, atol=1e-14 * (1 + np.abs(M).max()))
    np.testing.assert_allclose(m2r.aba(model, data, q, v, tau), a, rtol=1e-9, atol=1e-9, err_msg=f"seed {seed}")
    np.testing.assert_allclose(m2r.nonlinear_effects(model, data, q, v), C @ v + N, atol=1e-12 * scale)
    # Mdot = C + C^T by central differences along (q + t v).
    h = 1e-6
    dM = (m2r.crba(model, data, q + h * v) - m2r.crba(model, data, q - h * v)) / (2 * h)
    np.testing.assert_allclose(dM, C + C.T, atol=1e-6 * (1 + np.abs(dM).max()), err_msg=f"seed {seed}")
    # The paper's literal inverse dynamics.
    gf = m2r.GlobalForm(model)
    np.testing.assert_allclose(m2r.global_inverse_dynamics(model, gf, q, v, a), tau, atol=1e-10 * scale)
    # Results land in data as read-only views.
    m2r.rnea(model, data, q, v, a)
    np.testing.assert_array_equal(data.tau, tau)
    assert not data.tau.flags.writeable


@pytest.mark.parametrize("name", ASSEMBLIES)
def test_floating_base_reduces_to_the_fixed_base(name):
    model = m2r.build_model(m2r.load_assembly(examples("assemblies", name)))
    q, _, _ = state(model, seed=5)
    fd = m2r.FloatingData(model)
    qf = m2r.floating_configuration(model, model.T_world_root, q)
    assert qf.shape == (7 + model.nq,)
    np.testing.assert_allclose(m2r.floating_root_pose(model, qf), model.T_world_root, atol=1e-12)
    zero = np.zeros(6 + model.nq)
    tau_f = m2r.rnea_floating(model, fd, qf, zero, zero)
    data = model.create_data()
    tau = m2r.rnea(model, data, q, np.zeros(model.nq), np.zeros(model.nq))
    np.testing.assert_allclose(tau_f[6:], tau, atol=1e-10)
    np.testing.assert_allclose(tau_f[:6], data.base_wrench, atol=1e-10)
    Mf = m2r.crba_floating(model, fd, qf)
    np.testing.assert_allclose(Mf[6:, 6:], m2r.crba(model, data, q), atol=1e-12)
    # aba_floating inverts rnea_floating.
    rng = np.random.default_rng(3)
    vf, af = rng.uniform(-1, 1, 6 + model.nq), rng.uniform(-1, 1, 6 + model.nq)
    tau_f = m2r.rnea_floating(model, fd, qf, vf, af)
    np.testing.assert_allclose(m2r.aba_floating(model, fd, qf, vf, tau_f), af, atol=1e-8)
    # The base is free: the total mass appears in the base block.
    np.testing.assert_allclose(Mf[:3, :3], model.total_mass() * np.eye(3), atol=1e-12)


@pytest.mark.parametrize("name", ASSEMBLIES + ["ring.yaml"])
def test_kinematics_agree_with_the_cli(name, cli_json):
    path = examples("assemblies", name)
    asm = m2r.load_assembly(path)
    q = np.zeros(len(asm))
    if asm.is_tree:
        q = np.linspace(-0.3, 0.4, len(asm))
    j = cli_json("kinematics", path, "--q", csv(q), "--json")
    k = m2r.forward_kinematics(asm, q)
    assert k.T_world_a.shape == (len(asm), 4, 4)
    for i, mod in enumerate(j["modules"]):
        assert mod["id"] == asm.ids[i]
        np.testing.assert_allclose(k.T_world_a[i], np.array(mod["T_world_a"]), atol=1e-12)
        np.testing.assert_allclose(k.T_world_b[i], np.array(mod["T_world_b"]), atol=1e-12)
    assert len(j["bodies"]) == asm.num_bodies == k.T_world_body.shape[0]
    for b, body in enumerate(j["bodies"]):
        assert body["frames"] == k.body_frames[b]
        assert body["mass"] == pytest.approx(k.body_mass[b], rel=1e-12)
        np.testing.assert_allclose(k.p_world_com_body[b], body["com"], atol=1e-12)
    col = m2r.check_collision(asm, q)
    assert col.collision == j["collision"]
    assert [list(p) for p in col.pairs] == j["collision_pairs"]


def test_collision_of_a_folded_snake(cli_json):
    path = examples("assemblies", "snake.yaml")
    asm = m2r.load_assembly(path)
    q = np.full(len(asm), 1.5)
    j = cli_json("kinematics", path, "--q", csv(q), "--json")
    col = m2r.check_collision(asm, q)
    assert col.collision == j["collision"]
    assert [list(p) for p in col.pairs] == j["collision_pairs"]
    assert bool(m2r.check_collision(asm)) is False


def test_ring_loops():
    asm = m2r.load_assembly(examples("assemblies", "ring.yaml"))
    assert not asm.is_tree and asm.loop_connections
    model = m2r.build_model(asm)
    assert model.num_loops == len(asm.loop_connections)
    q = np.zeros(model.nq)
    r = m2r.loop_residual(model, q)
    assert r.shape == (6 * model.num_loops,)
    np.testing.assert_allclose(r, 0, atol=1e-9)
    s = m2r.loop_summary(model, q)
    assert s["G"].shape == (6 * model.num_loops, model.nq)
    assert s["rank"] + s["mobility"] == model.nq
    np.testing.assert_allclose(m2r.loop_jacobian(model, q), s["G"], atol=1e-14)
    # A perturbed q leaves the manifold; the projection brings it back.
    rng = np.random.default_rng(9)
    qp = q + rng.uniform(-0.05, 0.05, model.nq)
    assert np.abs(m2r.loop_residual(model, qp)).max() > 1e-4
    p = m2r.project_onto_loops(model, qp)
    assert p["converged"]
    np.testing.assert_allclose(m2r.loop_residual(model, p["q"]), 0, atol=1e-10)


def test_model_fields():
    asm = m2r.load_assembly(examples("assemblies", "two-branch.yaml"))
    model = m2r.build_model(asm)
    assert model.nq == len(asm) == 6
    assert model.nbodies == 7
    assert model.joint_names == asm.ids
    np.testing.assert_allclose(model.effort, asm.spec.effort)
    assert model.total_mass() == pytest.approx(6 * asm.spec.mass)
    assert model.parent[0] == -1
    np.testing.assert_allclose(model.T_world_root, asm.T_world_base)


def test_exports(source_dir, m2r_cli, tmp_path):
    path = examples("assemblies", "two-branch.yaml")
    asm = m2r.load_assembly(path)
    for fmt, fn in (("urdf", m2r.export_urdf), ("mjcf", m2r.export_mjcf)):
        out = tmp_path / f"a.{fmt}"
        m2r_cli("export", path, "--format", fmt, "-o", out)
        assert fn(asm) == out.read_text()
    with pytest.raises(m2r.InputError):
        m2r.export_urdf(m2r.load_assembly(examples("assemblies", "ring.yaml")))
