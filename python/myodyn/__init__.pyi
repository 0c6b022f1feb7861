"""Type stubs of myodyn (see the docstrings of myodyn/__init__.py)."""

import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, os.PathLike[str]]
_Array = npt.NDArray[np.float64]

class MyodynError(Exception): ...
class MyodynWarning(UserWarning): ...

def read_c3d(path: _Path) -> Dict[str, Any]: ...
def read_trc(path: _Path) -> Dict[str, Any]: ...
def read_sto(path: _Path) -> Dict[str, _Array]: ...

class Trial:
    markers: Optional[_Array]
    labels: Optional[List[str]]
    rate: Optional[float]
    units: str
    grf: Optional[Dict[str, Dict[str, _Array]]]
    coordinates: Optional[Dict[str, _Array]]
    time: Optional[_Array]
    def __init__(
        self,
        markers: Optional[npt.ArrayLike] = ...,
        labels: Optional[List[str]] = ...,
        rate: Optional[float] = ...,
        units: str = ...,
        grf: Optional[Mapping[str, Mapping[str, npt.ArrayLike]]] = ...,
        coordinates: Optional[Mapping[str, npt.ArrayLike]] = ...,
        time: Optional[npt.ArrayLike] = ...,
    ) -> None: ...

class Results:
    tables: Dict[str, Dict[str, Union[_Array, List[str]]]]
    summary: Dict[str, Any]
    warnings: List[str]
    frame_status: Optional[Dict[str, Union[_Array, List[str]]]]
    files: Dict[str, bytes]
    report: str
    family: str
    out: Optional[Path]
    def table(self, name: str) -> Any: ...
    def write(self, dir: _Path) -> List[Path]: ...

def run(study: Union[_Path, Mapping[str, Any]], out: Optional[_Path] = ..., trial: Optional[Trial] = ...) -> Results: ...

def batch(
    manifest: Union[_Path, Mapping[str, Any]],
    out: _Path,
    jobs: Optional[int] = ...,
    shard: Optional[Union[str, Tuple[int, int]]] = ...,
    *,
    max_failed_frames: float = ...,
    timeout_s: Optional[float] = ...,
    retry_failed: bool = ...,
) -> Dict[str, Any]: ...
def merge(out: _Path) -> Dict[str, Any]: ...
