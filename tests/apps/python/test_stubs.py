"""The type stubs (m2r/__init__.pyi, m2r/_m2r.pyi) name every public name of the module and every public
member of its classes, parse as Python, and equal what apps/python/gen_stubs.py writes from the module."""
import ast
import inspect
import subprocess
import sys

import m2r
import m2r._m2r as ext
from conftest import BINARY_DIR, SOURCE_DIR

STUB_DIR = SOURCE_DIR / "apps" / "python" / "m2r"


def stub_tree(name):
    return ast.parse((STUB_DIR / name).read_text())


def test_every_public_name_is_in_the_stub():
    tree = stub_tree("_m2r.pyi")
    top = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top[node.name] = node
        elif isinstance(node, ast.AnnAssign):
            top[node.target.id] = node
    for node in stub_tree("__init__.pyi").body:  # what the package adds in Python (m2r.view)
        if isinstance(node, ast.FunctionDef):
            top[node.name] = node
    public = [n for n in dir(m2r) if not n.startswith("_")]
    assert public, "m2r exports nothing"
    missing = [n for n in public if n not in top and n != "_m2r"]
    assert not missing, f"not in _m2r.pyi: {missing}"
    for n in public:
        obj = getattr(ext, n, None)  # None for the package's own (m2r.view)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            members = {b.name for b in top[n].body if isinstance(b, ast.FunctionDef)}
            wanted = {a for a in obj.__dict__ if not a.startswith("_")}
            assert wanted <= members, f"{n}: not in the stub: {sorted(wanted - members)}"
    # The package stub re-exports the extension's names.
    init = (STUB_DIR / "__init__.pyi").read_text()
    assert "from ._m2r import *" in init
    assert set(m2r.__all__) == set(public)


def test_the_stub_is_current():
    r = subprocess.run([sys.executable, str(SOURCE_DIR / "apps" / "python" / "gen_stubs.py")], capture_output=True,
                       text=True, env={"PYTHONPATH": str(BINARY_DIR / "python")}, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout == (STUB_DIR / "_m2r.pyi").read_text(), (
        "apps/python/m2r/_m2r.pyi is stale: regenerate it with "
        "PYTHONPATH=build/python /usr/bin/python3 apps/python/gen_stubs.py > apps/python/m2r/_m2r.pyi")


def test_the_built_package_carries_the_stubs():
    for name in ("__init__.pyi", "_m2r.pyi", "py.typed"):
        assert (BINARY_DIR / "python" / "m2r" / name).read_text() == (STUB_DIR / name).read_text()
