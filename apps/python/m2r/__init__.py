"""m2r: modular self-reconfigurable robots (M²rBot) from Python.

The bindings of the C++ libraries (topology, dynamics, planner, swarm; docs/python.md): every function
calls the library that `m2r` the command-line tool calls, so results agree with its --json output.

    import numpy as np, m2r
    asm = m2r.load_assembly("examples/assemblies/two-branch.yaml")
    model = m2r.build_model(asm)
    data = model.create_data()
    tau = m2r.rnea(model, data, np.zeros(model.nq), np.zeros(model.nq), np.zeros(model.nq))

Bad files raise m2r.InputError with the CLI's message ("FILE:LINE: message"); wrong arrays raise ValueError
naming the argument and the expected shape. Long calls (enumeration, planning, simulation) release the GIL
and stop on Ctrl-C with KeyboardInterrupt.
"""
from ._m2r import *  # noqa: F401,F403  (the compiled bindings: every public name)
from ._m2r import __doc__ as _ext_doc  # noqa: F401
from . import _m2r

__version__ = getattr(_m2r, "__version__", "0")


def view(obj, path=None, *, q=None, support=None, rate=0.0, title="", source=""):
    """The 3-D viewer's page (docs/viewer.md) of an Assembly (or a list of them), a Plan (or a PlanResult with a
    plan) or a Recording, as HTML text; written to `path` too when given (through a temporary file in the same
    folder and a rename, so that no reader sees half a page). The page `m2r view` writes for the same input."""
    import os
    import tempfile

    if isinstance(obj, PlanResult):
        if obj.plan is None:
            raise ValueError(f"no plan to view: {obj.verdict} ({obj.reason})")
        obj = obj.plan
    if isinstance(obj, Plan):
        data = viewer_data_plan(obj, source=source, title=title)
    elif isinstance(obj, Recording):
        data = viewer_data_recording(obj, rate=rate, title=title)
    else:
        data = viewer_data_assembly(obj, q=q, support=support, source=source, title=title)
    page = viewer_page(data)
    if path is not None:
        path = os.fspath(path)
        folder = os.path.dirname(os.path.abspath(path))
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".m2r-view-", suffix=".part")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(page)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    return page


__all__ = [name for name in dir(_m2r) if not name.startswith("_")] + ["view"]
