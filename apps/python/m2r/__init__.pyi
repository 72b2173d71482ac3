"""Type stubs of the package m2r: every public name of the compiled module m2r._m2r (see _m2r.pyi)."""
from ._m2r import *  # noqa: F401,F403
from ._m2r import __version__ as __version__

import os
from typing import Any, Optional, Union

from numpy.typing import ArrayLike

__all__: list[str]

def view(obj: Union[Assembly, list, Plan, PlanResult, Recording], path: Optional[Union[str, os.PathLike]] = None, *,
         q: Optional[ArrayLike] = None, support: Optional[str] = None, rate: float = 0.0, title: str = "",
         source: str = "") -> str:
    """The 3-D viewer's page (docs/viewer.md) as HTML text; written to `path` too when given."""
    ...
