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

__all__ = [name for name in dir(_m2r) if not name.startswith("_")]
