"""pointjet's compiled core; use the functions of the pointjet package."""

from typing import Annotated, overload

import numpy
from numpy.typing import NDArray


@overload
def filter(preset: str, points: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], kwargs: dict, progress: object | None) -> dict:
    """
    Runs a preset on a copy of an (n, 3) float64 array; returns outputs and report.
    """

@overload
def filter(preset: str, points: Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu', writable=False)], kwargs: dict, progress: object | None) -> dict:
    """The same for float32 input."""

def defaults(preset: str) -> dict:
    """The keywords of a preset with the library's defaults."""

def read(path: str, format: str = 'auto') -> dict: ...

def write(path: str, positions: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], normals: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)] | None, k1: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)] | None, k2: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)] | None, d1: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)] | None, quality: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)] | None, extras: list, format: str, ascii: bool, precision: str, directions: bool) -> None: ...
def plan_tiles(preset: str, path: str, kwargs: dict, size: float, memory: int, sample_points: int) -> dict:
    """Scans a file, measures the scales on a sample, plans the tiles."""

def filter_tile(preset: str, path: str, kwargs: dict, plan: dict, ix: int, iy: int, part: str) -> dict:
    """Filters one tile of a plan into a part file."""

def merge_tiles(parts: list[str], output: str, points: int) -> int:
    """Writes the part files into one binary PLY in input order."""
