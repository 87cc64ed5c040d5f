"""Tiles on Dask: ``pointjet.dask.denoise(inputs, output, tiles=..., client=...)``.

The driver scans the input once (bounding box, a sample for the scales, the halo; see
docs/tiles.md), then submits one task per tile to a ``dask.distributed`` client. Each
task reads its tile plus halo from the input file itself (so every worker needs the
input and the part folder on shared storage: NFS, Lustre, a mounted bucket), filters it
with the plan's fixed scales and writes its own points to a part file. A final task
merges the parts into one binary PLY in input order.

Dask is an optional dependency: ``pip install "dask[distributed]"``.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from typing import Any, Dict, List, Optional, Sequence, Union

from . import _pointjet

PathLike = Union[str, "os.PathLike[str]"]


def _tile_task(preset: str, path: str, kwargs: Dict[str, Any], plan: Dict[str, Any], ix: int,
               iy: int, part: str) -> Dict[str, Any]:
    out = dict(_pointjet.filter_tile(preset, path, kwargs, plan, ix, iy, part))
    out["tile"] = (ix, iy)
    out["part"] = part
    return out


def _merge_task(parts: List[str], output: str, n: int, results: List[Dict[str, Any]]) -> int:
    kept = [r["part"] for r in results if r["points"] > 0]
    return _pointjet.merge_tiles(kept, output, n)


def run(preset: str, inputs: Union[PathLike, Sequence[PathLike]], output: PathLike, *,
        tiles: Union[str, float] = "auto", client: Any = None, memory: Optional[int] = None,
        parts: Optional[PathLike] = None, sample_points: int = 200000,
        **kwargs: Any) -> Dict[str, Any]:
    """Runs ``preset`` ("denoise", "smooth" or "jets") tile by tile on a Dask client.

    inputs: one binary PLY, XYZ or uncompressed LAS file (a one-item list is accepted),
    on storage every worker reads. output: the binary PLY to write (input order). tiles: "auto" (tiles
    that fit ``memory`` bytes per worker, default half the driver's memory) or a tile
    edge in the input's units. client: a ``distributed.Client`` (default: the current
    one). parts: a shared folder for the part files (default: a folder beside
    ``output``, removed afterwards). kwargs: the preset's keywords (pointjet.denoise).
    Returns the plan (scales, halo, tiles) with per-tile results and times.
    """
    from distributed import get_client  # optional dependency

    if not isinstance(inputs, (str, os.PathLike)):
        items = list(inputs)
        if len(items) != 1:
            raise ValueError("pointjet.dask takes one input file (merge several first)")
        inputs = items[0]
    path = os.path.abspath(os.fspath(inputs))
    output = os.path.abspath(os.fspath(output))
    if client is None:
        client = get_client()
    size = 0.0 if tiles == "auto" else float(tiles)
    if not size >= 0:
        raise ValueError(f"tiles must be 'auto' or a positive edge length, not {tiles!r}")
    plan = dict(_pointjet.plan_tiles(preset, path, kwargs, size, int(memory or 0),
                                     int(sample_points)))
    own_parts = parts is None
    folder = (tempfile.mkdtemp(prefix=".pointjet-parts-", dir=os.path.dirname(output))
              if own_parts else os.path.abspath(os.fspath(parts)))
    os.makedirs(folder, exist_ok=True)
    try:
        futures = []
        for iy in range(plan["ny"]):
            for ix in range(plan["nx"]):
                part = os.path.join(folder, f"tile-{ix}-{iy}.part")
                futures.append(client.submit(_tile_task, preset, path, kwargs, plan, ix, iy,
                                             part, pure=False, key=f"pointjet-tile-{ix}-{iy}"
                                             f"-{os.getpid()}-{id(plan)}"))
        merged = client.submit(_merge_task, [], output, plan["points"], futures, pure=False)
        written = merged.result()
        plan["tiles"] = [f.result() for f in futures]
        plan["written"] = written
    finally:
        if own_parts:
            shutil.rmtree(folder, ignore_errors=True)
    return plan


def denoise(inputs: Union[PathLike, Sequence[PathLike]], output: PathLike, *,
            tiles: Union[str, float] = "auto", client: Any = None,
            **kwargs: Any) -> Dict[str, Any]:
    """pointjet.denoise over tiles on Dask; see :func:`run`."""
    return run("denoise", inputs, output, tiles=tiles, client=client, **kwargs)


def smooth(inputs: Union[PathLike, Sequence[PathLike]], output: PathLike, *,
           tiles: Union[str, float] = "auto", client: Any = None,
           **kwargs: Any) -> Dict[str, Any]:
    """pointjet.smooth over tiles on Dask; see :func:`run`."""
    return run("smooth", inputs, output, tiles=tiles, client=client, **kwargs)


def jets(inputs: Union[PathLike, Sequence[PathLike]], output: PathLike, *,
         tiles: Union[str, float] = "auto", client: Any = None,
         **kwargs: Any) -> Dict[str, Any]:
    """pointjet.jets over tiles on Dask; see :func:`run`."""
    return run("jets", inputs, output, tiles=tiles, client=client, **kwargs)
