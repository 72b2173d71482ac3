"""Reference counting: 10 000 calls leave no new Python objects behind (gc-tracked count), do not change the
reference counts of their arguments, and do not grow the resident memory."""
import gc
import sys

import numpy as np
import pytest

import m2r
from conftest import SOURCE_DIR, examples

CALLS = 10_000


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def measure(fn):
    for _ in range(200):  # warm up: caches, first allocations, interned strings
        fn()
    gc.collect()
    objects, rss = len(gc.get_objects()), rss_bytes()
    for _ in range(CALLS):
        fn()
    gc.collect()
    return len(gc.get_objects()) - objects, rss_bytes() - rss


@pytest.fixture(scope="module")
def md():
    asm = m2r.load_assembly(examples("assemblies", "two-branch.yaml"))
    model = m2r.build_model(asm)
    return asm, model, model.create_data()


def check(fn, *watched):
    before = [sys.getrefcount(w) for w in watched]
    objects, rss = measure(fn)
    after = [sys.getrefcount(w) for w in watched]
    assert after == before, "reference counts of the arguments changed"
    assert objects <= 10, f"{objects} new gc-tracked objects after {CALLS} calls"
    assert rss < 2 << 20, f"resident memory grew by {rss} bytes over {CALLS} calls"


def test_dynamics_calls_do_not_leak(md):
    _, model, data = md
    q, v, a = np.full(6, 0.1), np.full(6, 0.2), np.full(6, 0.3)
    check(lambda: m2r.rnea(model, data, q, v, a), model, data, q, v, a)
    check(lambda: m2r.crba(model, data, q), model, data, q)
    check(lambda: m2r.aba(model, data, q, v, a), model, data, q)
    check(lambda: (data.tau, data.M), data)
    qs = np.zeros((6, 2))[:, 0]
    check(lambda: m2r.rnea(model, data, qs, list(v), tuple(a)), qs, v, a)


def test_errors_do_not_leak(md, tmp_path):
    _, model, data = md
    bad = np.zeros(5)

    def wrong_shape():
        try:
            m2r.rnea(model, data, bad, bad, bad)
        except ValueError:
            pass

    check(wrong_shape, model, data, bad)
    path = str(SOURCE_DIR / "tests" / "data" / "bad" / "duplicate_id.yaml")

    def bad_file():
        try:
            m2r.parse_assembly("name: x\nmodules: [m1, m1]\n", path)
        except m2r.InputError:
            pass

    check(bad_file)


def test_kinematics_and_objects_do_not_leak(md):
    asm, model, _ = md
    q = np.zeros(6)
    check(lambda: m2r.forward_kinematics(asm, q).T_world_a, asm, q)
    check(lambda: (asm.ids, asm.docks, asm.spec.faces), asm)
    check(lambda: model.create_data(), model)
