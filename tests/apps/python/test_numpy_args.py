"""numpy arguments: float64 arrays of the right shape in any memory layout (C or Fortran order, strided,
reversed, unaligned views) give the same result as a contiguous copy; wrong dtype, shape or length raise
ValueError naming the argument and the expected shape; results are fresh float64 arrays."""
import numpy as np
import pytest

import m2r
from conftest import examples


@pytest.fixture(scope="module")
def md():
    model = m2r.build_model(m2r.load_assembly(examples("assemblies", "two-branch.yaml")))
    return model, model.create_data()


def reference(md, q, v, a):
    model, data = md
    return m2r.rnea(model, data, np.ascontiguousarray(q), np.ascontiguousarray(v), np.ascontiguousarray(a))


def test_layouts_give_the_same_result(md):
    model, data = md
    n = model.nq
    rng = np.random.default_rng(42)
    q, v, a = (rng.uniform(-1, 1, n) for _ in range(3))
    tau = reference(md, q, v, a)
    big = np.zeros((3 * n, 4))
    big[::3, 1] = q  # a column of a C-order matrix, stride 3 rows
    fortran = np.asfortranarray(np.stack([q, v, a], axis=1))  # columns contiguous, rows strided
    cases = {
        "strided column": big[::3, 1],
        "reversed": q[::-1].copy()[::-1],
        "fortran column": fortran[:, 0],
        "C-order row": np.ascontiguousarray(np.stack([q, v, a]))[0],
        "every other": np.repeat(q, 2)[::2],
        "list": list(q),
        "tuple": tuple(q),
        "read-only": np.frombuffer(q.tobytes(), dtype=np.float64),
    }
    for name, arr in cases.items():
        np.testing.assert_array_equal(m2r.rnea(model, data, arr, v, a), tau, err_msg=name)
    # Fortran-order columns for every argument at once.
    np.testing.assert_array_equal(m2r.rnea(model, data, fortran[:, 0], fortran[:, 1], fortran[:, 2]), tau)
    # Negative strides.
    rq = q[::-1]
    np.testing.assert_array_equal(m2r.rnea(model, data, rq[::-1], v, a), tau)
    np.testing.assert_array_equal(m2r.rnea(model, data, rq, v, a), reference(md, rq, v, a))
    # An unaligned view: float64 values at an odd byte offset.
    raw = np.zeros(n * 8 + 1, dtype=np.uint8)
    unaligned = raw[1:].view(np.float64)
    unaligned[:] = q
    assert not unaligned.flags.aligned
    np.testing.assert_array_equal(m2r.rnea(model, data, unaligned, v, a), tau)
    # Big-endian float64 is another dtype: refused, not misread.
    with pytest.raises(ValueError, match="q: expected a float64 array"):
        m2r.rnea(model, data, q.astype(">f8"), v, a)


def test_matrix_arguments_in_any_order(md):
    model, _ = md
    n = model.nq
    T = model.T_world_root
    q = np.linspace(-0.2, 0.2, n)
    ref = m2r.floating_configuration(model, np.ascontiguousarray(T), q)
    np.testing.assert_array_equal(m2r.floating_configuration(model, np.asfortranarray(T), q), ref)
    big = np.zeros((8, 8))
    big[::2, ::2] = T
    np.testing.assert_array_equal(m2r.floating_configuration(model, big[::2, ::2], q), ref)
    t = np.linspace(0, 1, 5)
    Q = np.outer(np.ones(5), q)
    r_c = m2r.check_trajectory(model, t, np.ascontiguousarray(Q))
    r_f = m2r.check_trajectory(model, t, np.asfortranarray(Q))
    np.testing.assert_array_equal(r_c["tau"], r_f["tau"])
    with pytest.raises(ValueError, match=r"q: expected a float64 array of shape \(5, 6\), got float64 array of shape \(5, 5\)"):
        m2r.check_trajectory(model, t, Q[:, :5])


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros(5), r"q: expected a float64 array of shape \(6,\), got float64 array of shape \(5,\)"),
        (np.zeros(7), r"q: expected a float64 array of shape \(6,\), got float64 array of shape \(7,\)"),
        (np.zeros((6, 1)), r"q: expected a float64 array of shape \(6,\), got float64 array of shape \(6, 1\)"),
        (np.zeros(6, dtype=np.float32), r"q: expected a float64 array of shape \(6,\), got float32 array"),
        (np.zeros(6, dtype=np.int64), r"q: expected a float64 array of shape \(6,\), got int64 array"),
        (np.zeros(6, dtype=complex), r"q: expected a float64 array of shape \(6,\), got complex128 array"),
        ("abcdef", r"q: expected a float64 array of shape \(6,\), got an object of type str"),
        (None, r"q: expected a float64 array of shape \(6,\), got an object of type NoneType"),
        ([1.0, "x", 2, 3, 4, 5], r"q: expected a float64 array of shape \(6,\), got a sequence"),
        ([1.0] * 5, r"q: expected a float64 array of shape \(6,\), got float64 array of shape \(5,\)"),
    ],
)
def test_bad_arguments_raise_value_error(md, bad, message):
    model, data = md
    z = np.zeros(model.nq)
    with pytest.raises(ValueError, match=message):
        m2r.rnea(model, data, bad, z, z)


def test_each_argument_is_named(md):
    model, data = md
    z, bad = np.zeros(model.nq), np.zeros(model.nq + 1)
    for pos, name in enumerate(["q", "v", "a"]):
        args = [z, z, z]
        args[pos] = bad
        with pytest.raises(ValueError, match=rf"^{name}: expected a float64 array of shape \(6,\)"):
            m2r.rnea(model, data, *args)
    with pytest.raises(ValueError, match=r"^tau: expected"):
        m2r.aba(model, data, z, z, bad)
    with pytest.raises(ValueError, match=r"^gravity: expected a float64 array of shape \(3,\)"):
        m2r.rnea(model, data, z, z, z, gravity=np.zeros(2))
    with pytest.raises(ValueError, match=r"^q: expected a float64 array of shape \(13,\)"):
        m2r.rnea_floating(model, m2r.FloatingData(model), z, np.zeros(12), np.zeros(12))
    with pytest.raises(ValueError, match=r"^T_world_root: expected a float64 array of shape \(4, 4\)"):
        m2r.floating_configuration(model, np.eye(3), z)
    with pytest.raises(ValueError, match=r"^T_world_root: expected a rigid 4x4 pose"):
        m2r.floating_configuration(model, 2 * np.eye(4), z)


def test_a_data_of_another_size_is_refused(md):
    model, _ = md
    other = m2r.build_model(m2r.load_assembly(examples("assemblies", "two-branch-12.yaml")))
    assert other.nq != model.nq
    z = np.zeros(model.nq)
    with pytest.raises(ValueError, match="rnea"):
        m2r.rnea(model, other.create_data(), z, z, z)


def test_results_are_fresh_float64_arrays(md):
    model, data = md
    z = np.zeros(model.nq)
    t1 = m2r.rnea(model, data, z, z, z)
    t2 = m2r.rnea(model, data, z + 0.1, z, z)
    assert t1.dtype == np.float64 and t1.shape == (model.nq,) and t1.flags.c_contiguous and t1.flags.writeable
    assert not np.shares_memory(t1, t2)
    assert not np.array_equal(t1, t2)
    M = m2r.crba(model, data, z)
    assert M.shape == (model.nq, model.nq) and M.dtype == np.float64
    # The inputs are not written.
    q = np.linspace(0, 0.1, model.nq)
    before = q.copy()
    m2r.rnea(model, data, q, q, q)
    np.testing.assert_array_equal(q, before)
    # Views of data stay valid while data lives and follow its buffer.
    view = data.tau
    m2r.rnea(model, data, z + 0.2, z, z)
    np.testing.assert_array_equal(view, data.tau)


def test_unaligned_and_reversed_matrices(md):
    model, _ = md
    T = model.T_world_root
    q = np.zeros(model.nq)
    ref = m2r.floating_configuration(model, T, q)
    raw = np.zeros(16 * 8 + 1, dtype=np.uint8)
    unaligned = raw[1:].view(np.float64).reshape(4, 4)
    unaligned[:] = T
    assert not unaligned.flags.aligned
    np.testing.assert_array_equal(m2r.floating_configuration(model, unaligned, q), ref)
    flipped = np.ascontiguousarray(T[::-1, ::-1])
    np.testing.assert_array_equal(m2r.floating_configuration(model, flipped[::-1, ::-1], q), ref)
