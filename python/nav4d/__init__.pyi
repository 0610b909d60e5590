from os import PathLike
from typing import Any, Optional, Union

import numpy as np

from . import imu as imu
from . import io as io
from . import planning as planning
from . import sim as sim
from . import spacetime as spacetime
from . import stereo as stereo

__version__: str

class Error(RuntimeError): ...
class InvalidArgument(Error, ValueError): ...

class SuperluminalError(InvalidArgument):
    speed: float
    c: float

class ParseError(Error, ValueError):
    file: str
    line: int
    field: str

class DataError(Error, ValueError): ...
class IoError(Error, OSError): ...
class NoResult(Error): ...

def run(recording: Optional[Union[str, PathLike[str]]] = None, out: Optional[Union[str, PathLike[str]]] = None,
        **settings: Any) -> dict[str, Any]:
    """nav4d run as one call: {'summary': dict, 'trajectory': POSE_DTYPE array, 'files': dict}."""
