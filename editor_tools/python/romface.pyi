"""romface: bone poses for a face from optical facial motion capture (docs/python.md)."""
from typing import Any, Dict, List

import numpy
import numpy.typing

class Error(Exception):
    """A refusal from romface: .code (the runtime's romface_result, 0 for a take's reader), .path
    (the JSON path or file:line of the culprit) and .message (the whole message)."""

    code: int
    path: str
    message: str

class Take:
    """A take: marker names, rate, times and positions."""

    # No constructor: romface.load_take makes takes (pybind11 raises TypeError).
    def __init__(self, *args: Any, **kwargs: Any) -> None: ...

    @property
    def names(self) -> List[str]: ...
    @property
    def rate(self) -> float: ...
    @property
    def units(self) -> str: ...
    @property
    def times(self) -> numpy.typing.NDArray[numpy.float64]: ...
    @property
    def positions(self) -> numpy.typing.NDArray[numpy.float32]: ...
    @property
    def cleaned(self) -> bool: ...
    def positions_for(self, names: List[str]) -> numpy.typing.NDArray[numpy.float32]: ...

def load_take(path: str) -> Take: ...
def save_take(take: Take, path: str) -> None: ...
def clean(take: Take, profile: Profile) -> Take: ...

class Profile:
    """A performance profile (romface profile's JSON)."""

    def __init__(self, path: str) -> None: ...
    @property
    def path(self) -> str: ...
    @property
    def marker_names(self) -> List[str]: ...

class Mapping:
    """A mapping JSON: which marker drives which bone."""

    def __init__(self, path: str) -> None: ...
    @property
    def path(self) -> str: ...

class Rig:
    """A profile and mapping bound to a skeleton."""

    def __init__(
        self,
        profile: Profile,
        mapping: Mapping,
        names: List[str],
        parents: List[int],
        rest: numpy.typing.NDArray[numpy.float32],
    ) -> None: ...
    @staticmethod
    def from_model(profile: Profile, mapping: Mapping, model: str) -> Rig: ...
    @property
    def bone_names(self) -> List[str]: ...
    @property
    def marker_names(self) -> List[str]: ...

class Solver:
    """Per-character solver state (one per thread)."""

    def __init__(
        self, rig: Rig, method: str = "default", smoothing: bool = False, refine: bool = False
    ) -> None: ...
    def solve(
        self,
        positions: numpy.typing.NDArray[numpy.float32],
        times: numpy.typing.ArrayLike,
        cleaned: bool = False,
    ) -> numpy.typing.NDArray[numpy.float32]: ...
    def solve_frame(
        self, markers: numpy.typing.NDArray[numpy.float32], time: float, cleaned: bool = False
    ) -> numpy.typing.NDArray[numpy.float32]: ...
    @property
    def frame_info(self) -> Dict[str, Any]: ...
