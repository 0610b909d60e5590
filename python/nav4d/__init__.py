"""nav4d: 4D (space-time) robot navigation from Python.

The C++ library's concepts with NumPy arrays in and out:

- ``nav4d.spacetime``: Lorentz factor and boost, four-vectors, the six plane rotations,
  ``SpacetimePose`` (the paper's Eqs. 1-11);
- ``nav4d.imu``: the streaming 4D ``Positioner`` and ``run_positioning``;
- ``nav4d.io``: recordings as array views, TUM and trajectory4d.csv files;
- ``nav4d.sim``: the built-in simulated walk;
- ``nav4d.stereo``: the semi-global ``Matcher``, depth, PFM/PLY/PNG;
- ``nav4d.planning``: scenarios and space-time plans;
- ``nav4d.run``: ``nav4d run`` as one call.

nav4d's errors are Python exceptions of the same names and messages: ``nav4d.Error`` and its
``InvalidArgument`` (a ``ValueError``), ``SuperluminalError``, ``ParseError``, ``DataError``,
``IoError`` (an ``OSError``) and ``NoResult``.
"""

import sys as _sys

from . import _nav4d
from ._nav4d import (  # noqa: F401
    DataError,
    Error,
    InvalidArgument,
    IoError,
    NoResult,
    ParseError,
    SuperluminalError,
    __version__,
    run,
)

spacetime = _nav4d.spacetime
imu = _nav4d.imu
io = _nav4d.io
sim = _nav4d.sim
stereo = _nav4d.stereo
planning = _nav4d.planning

# `import nav4d.spacetime` and `from nav4d.stereo import Matcher` work as for any package.
for _name in ("spacetime", "imu", "io", "sim", "stereo", "planning"):
    _sys.modules[__name__ + "." + _name] = getattr(_nav4d, _name)

__all__ = [
    "DataError", "Error", "InvalidArgument", "IoError", "NoResult", "ParseError", "SuperluminalError",
    "__version__", "imu", "io", "planning", "run", "sim", "spacetime", "stereo",
]
