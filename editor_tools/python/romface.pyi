"""romface: bone poses for a face from optical facial motion capture (docs/python.md)."""
from typing import Any, Dict, Iterator, List, Literal, Optional, Tuple, Union, overload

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

def load_take(
    path: str,
    *,
    subject: Optional[str] = None,
    rate_from: Optional[str] = None,
    keep_origin: bool = False,
) -> Take: ...
def save_take(take: Take, path: str) -> None: ...
def clean(take: Take, profile: Profile) -> Take: ...
def profile_from_takes(
    paths: List[str],
    *,
    max_gap: int = 0,
    cutoff: Optional[float] = None,
    no_filter: bool = False,
    order: Optional[int] = None,
    filter: Optional[str] = None,
    stable: Optional[List[str]] = None,
    stable_preset: Optional[str] = None,
    jaw: Optional[List[str]] = None,
    lower_lip: Optional[List[str]] = None,
    jaw_preset: Optional[str] = None,
    jaw_method: str = "rigid",
    rest_frame: Optional[int] = None,
    rest_range: Union[str, Tuple[int, int], None] = None,
    range: str = "minmax",
    minmax_markers: Union[str, List[str]] = "auto",
    subject: Optional[str] = None,
    rate_from: Optional[str] = None,
    keep_origin: bool = False,
) -> Profile: ...

class Profile:
    """A performance profile: romface profile's JSON, from a file or built in memory by
    romface.profile_from_takes."""

    def __init__(self, path: str) -> None: ...
    @property
    def path(self) -> str: ...
    @property
    def marker_names(self) -> List[str]: ...
    @property
    def units(self) -> str: ...
    @property
    def rate(self) -> float: ...
    def save(self, path: str) -> None: ...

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
    @property
    def parents(self) -> List[int]: ...
    @property
    def rest(self) -> numpy.typing.NDArray[numpy.float32]: ...
    @property
    def driven(self) -> List[bool]: ...

BONE_DRIVEN: int
BONE_CLAMPED: int
BONE_HELD: int
BONE_EASING: int
BONE_UNSTABILISED: int
BONE_CONSTRAINED: int

class Solver:
    """Per-character solver state (one per thread)."""

    def __init__(
        self, rig: Rig, method: str = "default", smoothing: bool = False, refine: bool = False
    ) -> None: ...
    @overload
    def solve(
        self,
        positions: numpy.typing.NDArray[numpy.float32],
        times: numpy.typing.ArrayLike,
        cleaned: bool = False,
        status: Literal[False] = False,
        normalize: bool = False,
    ) -> numpy.typing.NDArray[numpy.float32]: ...
    @overload
    def solve(
        self,
        positions: numpy.typing.NDArray[numpy.float32],
        times: numpy.typing.ArrayLike,
        cleaned: bool,
        status: Literal[True],
        normalize: bool = False,
    ) -> Tuple[numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.uint32]]: ...
    @overload
    def solve(
        self,
        positions: numpy.typing.NDArray[numpy.float32],
        times: numpy.typing.ArrayLike,
        cleaned: bool = False,
        *,
        status: Literal[True],
        normalize: bool = False,
    ) -> Tuple[numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.uint32]]: ...
    def solve_frame(
        self,
        markers: numpy.typing.NDArray[numpy.float32],
        time: float,
        cleaned: bool = False,
        normalize: bool = False,
    ) -> numpy.typing.NDArray[numpy.float32]: ...
    @property
    def bone_status(self) -> numpy.typing.NDArray[numpy.uint32]: ...
    @property
    def frame_info(self) -> Dict[str, Any]: ...

class LiveFrame:
    """One live frame of a NatNetClient."""

    # No constructor: NatNetClient makes them.
    def __init__(self, *args: Any, **kwargs: Any) -> None: ...
    @property
    def frame_number(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def positions(self) -> numpy.typing.NDArray[numpy.float32]: ...
    @property
    def occluded(self) -> int: ...

class NatNetClient:
    """A NatNet client (OptiTrack Motive, romface stream --natnet-server): no thread,
    non-blocking sockets."""

    def __init__(
        self,
        server: str = "127.0.0.1",
        marker_set: str = "",
        *,
        local: str = "",
        multicast: str = "",
        units: str = "mm",
        connect_timeout: float = 2.0,
    ) -> None: ...
    @property
    def state(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def marker_names(self) -> List[str]: ...
    @property
    def rate(self) -> float: ...
    @property
    def counters(self) -> Dict[str, int]: ...
    def set_marker_order(self, names: List[str]) -> None: ...
    def poll(self) -> Optional[LiveFrame]: ...
    def poll_all(self) -> List[LiveFrame]: ...
    def next(self, timeout: float = 1.0) -> Optional[LiveFrame]: ...
    def __iter__(self) -> Iterator[LiveFrame]: ...
    def __next__(self) -> LiveFrame: ...
    def close(self) -> None: ...
    def __enter__(self) -> NatNetClient: ...
    def __exit__(self, *args: Any) -> None: ...
