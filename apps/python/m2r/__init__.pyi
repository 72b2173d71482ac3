"""Type stubs of the package m2r: every public name of the compiled module m2r._m2r (see _m2r.pyi)."""
from ._m2r import *  # noqa: F401,F403
from ._m2r import __version__ as __version__

__all__: list[str]
