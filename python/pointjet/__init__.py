"""pointjet: denoise, smooth and sharpen 3D point clouds with jets and bilateral filters.

The functions take an ``(n, 3)`` float64 or float32 NumPy array (or a :class:`Cloud`)
and return a :class:`Result` whose arrays own the library's buffers::

    import numpy as np, pointjet as pj
    cloud = pj.read("scan.ply")
    result = pj.denoise(cloud, progress=True)
    print(result.report.backend, result.report.noise_ratio)
    pj.write("scan_denoised.ply", result)

Units: positions are in the cloud's own units; curvatures k1, k2 in 1 / those units;
angles in degrees; the robust widths ``sigma_position`` in units of the measured noise
sigma_n and ``sigma_curvature`` in the median curvature difference (docs/method.md §14).
The whole API is in docs/python.md.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Optional, Union

import numpy as np

from ._errors import Cancelled, Error, InputError, OpenCLError
from . import _laz, _pointjet

__all__ = [
    "Cloud",
    "Result",
    "Report",
    "denoise",
    "smooth",
    "enhance",
    "jets",
    "read",
    "write",
    "defaults",
    "Error",
    "InputError",
    "OpenCLError",
    "Cancelled",
]

__version__ = "0.1.0"

# PLY scalar type names <-> NumPy dtypes, for the properties pointjet does not interpret.
_PLY_DTYPES = {
    "char": np.int8,
    "uchar": np.uint8,
    "short": np.int16,
    "ushort": np.uint16,
    "int": np.int32,
    "uint": np.uint32,
    "float": np.float32,
    "double": np.float64,
}
_PLY_ALIASES = {
    "int8": "char",
    "uint8": "uchar",
    "int16": "short",
    "uint16": "ushort",
    "int32": "int",
    "uint32": "uint",
    "float32": "float",
    "float64": "double",
}
_DTYPE_PLY = {np.dtype(v): k for k, v in _PLY_DTYPES.items()}


# ---- data ------------------------------------------------------------------------------


class Cloud:
    """A point cloud: ``positions`` (n, 3) plus optional per-point arrays.

    ``normals`` (n, 3) unit normals, ``k1``/``k2`` (n,) principal curvatures (k1 >= k2,
    1 / length units), ``d1`` (n, 3) the principal direction of k1, ``quality`` (n,) the
    jet quality in [0, 1], and ``extras``: every other per-point property, by name, as a
    1-D array of its file's type (``red``/``green``/``blue`` as uint8, ``intensity``...).
    Absent arrays are None. The arrays are kept as given (no copy).
    """

    __slots__ = ("positions", "normals", "k1", "k2", "d1", "quality", "extras")

    def __init__(
        self,
        positions: Any,
        normals: Any = None,
        k1: Any = None,
        k2: Any = None,
        d1: Any = None,
        quality: Any = None,
        extras: Optional[Dict[str, np.ndarray]] = None,
    ) -> None:
        self.positions = positions if isinstance(positions, np.ndarray) else np.asarray(positions)
        self.normals = normals
        self.k1 = k1
        self.k2 = k2
        self.d1 = d1
        self.quality = quality
        self.extras: Dict[str, np.ndarray] = dict(extras) if extras else {}

    def __len__(self) -> int:
        return int(self.positions.shape[0])

    def __repr__(self) -> str:
        have = [n for n in ("normals", "k1", "k2", "d1", "quality") if getattr(self, n) is not None]
        return f"Cloud({len(self)} points, fields {have}, extras {list(self.extras)})"


@dataclass
class Report:
    """What a call did.

    ``backend``: the backend that ran and why, as the library says it (e.g. "opencl
    (pthread-haswell-AMD EPYC, Portable Computing Language) [auto: an OpenCL device was
    found]"); ``backend_kind``: "opencl" or "cpu"; ``device``: the text in parentheses (the
    OpenCL device and platform, or the reference path's threads); ``note``: the text in
    brackets (why that backend). ``sd``: sampling distance of the first pass (length
    units); ``sigma_n``: its noise estimate (length units); ``noise_ratio`` = sigma_n / sd.
    ``degenerate``, ``underflowed``, ``missed_rays``: counts summed over passes
    (docs/method.md §13). ``timings``: seconds per stage, summed over passes.
    ``library_seconds``: the library call alone, without the binding. ``k``: the
    neighbourhood size the passes used (grown with the noise, shrunk for fine detail or
    coherent residuals, grown where the residuals stay white, docs/method.md §12);
    ``k_before_residuals``: the one the noise and detail rules chose (the returned normals'
    where the residuals grew it); ``residual_coherence``: the coherence of ``denoise``'s residuals
    (1 or less is white; 0: not measured); ``base_rounds``: the normal rounds every point
    ran (0: no normal filter ran); ``fewer_rounds``: the scan has fine detail, so it ran fewer
    base rounds than its parameters and no further ones (docs/method.md §12).
    """

    backend: str
    backend_kind: str
    device: str
    note: str
    points: int
    passes: int
    sd: float
    sigma_n: float
    noise_ratio: float
    degenerate: int
    underflowed: int
    missed_rays: int
    timings: Dict[str, float] = field(default_factory=dict)
    library_seconds: float = 0.0
    k: int = 0
    k_before_residuals: int = 0
    residual_coherence: float = 0.0
    base_rounds: int = 0
    fewer_rounds: bool = False

    @classmethod
    def _from_dict(cls, d: Dict[str, Any]) -> "Report":
        name: str = d["backend"]
        note = ""
        if name.endswith("]") and " [" in name:
            name, note = name[:-1].split(" [", 1)
        kind, _, rest = name.partition(" ")
        device = rest[1:-1] if rest.startswith("(") and rest.endswith(")") else rest
        return cls(backend=d["backend"], backend_kind=kind, device=device, note=note,
                   points=d["points"], passes=d["passes"], sd=d["sd"], sigma_n=d["sigma_n"],
                   noise_ratio=d["noise_ratio"], degenerate=d["degenerate"],
                   underflowed=d["underflowed"], missed_rays=d["missed_rays"],
                   timings=dict(d["timings"]), library_seconds=d["library_seconds"],
                   k=d.get("k", 0), k_before_residuals=d.get("k_before_residuals", 0),
                   residual_coherence=d.get("residual_coherence", 0.0),
                   base_rounds=d.get("base_rounds", 0),
                   fewer_rounds=d.get("fewer_rounds", False))


@dataclass
class Result:
    """The output of a filter call; every array owns the library's buffer (no copy).

    ``points`` (n, 3) float64: the filtered positions (``jets``: the input's); ``normals``
    (n, 3) unit normals; ``k1``, ``k2`` (n,) principal curvatures, k1 >= k2, in 1 / length
    units; ``d1``, ``d2`` (n, 3) the principal directions of k1 and k2 (d1, d2, normal is a
    right-handed frame); ``quality`` (n,) jet quality in [0, 1]; ``report``: a
    :class:`Report`; ``extras``: the input Cloud's extra properties, passed through.
    """

    points: np.ndarray
    normals: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    quality: np.ndarray
    report: Report
    extras: Dict[str, np.ndarray] = field(default_factory=dict)
    # Addresses of the input and of the library's buffers (the zero-copy tests read them).
    _addresses: Dict[str, int] = field(default_factory=dict, repr=False, compare=False)

    def to_cloud(self) -> Cloud:
        """A Cloud of the results (sharing these arrays), for :func:`write`."""
        return Cloud(self.points, normals=self.normals, k1=self.k1, k2=self.k2, d1=self.d1,
                     quality=self.quality, extras=self.extras)

    def __len__(self) -> int:
        return int(self.points.shape[0])


# ---- inputs ----------------------------------------------------------------------------

PointsLike = Union[np.ndarray, Cloud]
Progress = Union[None, bool, Callable[[str, float], Optional[bool]], Any]


def _points_of(points: Any) -> tuple:
    """(positions array, extras) of the input, checked: InputError with a clear message."""
    extras: Dict[str, np.ndarray] = {}
    if isinstance(points, Cloud):
        extras = points.extras
        points = points.positions
    elif isinstance(points, Result):
        extras = points.extras
        points = points.points
    if not isinstance(points, np.ndarray):
        raise InputError(
            f"points must be an (n, 3) NumPy array or a pointjet.Cloud, not {type(points).__name__}")
    if points.ndim != 2 or points.shape[1] != 3:
        raise InputError(f"points must have shape (n, 3), not {points.shape}")
    if points.dtype not in (np.float64, np.float32):
        raise InputError(
            f"points must be float64 or float32, not {points.dtype} "
            "(convert with points.astype(np.float64))")
    if not points.flags.c_contiguous:
        raise InputError(
            "points must be C-contiguous (row-major xyz triples); pass "
            "np.ascontiguousarray(points)")
    if points.shape[0] == 0:
        raise InputError("the point cloud is empty")
    return points, extras


class _TqdmProgress:
    """Drives a tqdm bar: one bar, the stage as its description, percent of the stage."""

    def __init__(self, bar: Any) -> None:
        self.bar = bar
        self.stage = None
        bar.reset(total=100)

    def __call__(self, stage: str, fraction: float) -> None:
        if stage != self.stage:
            self.stage = stage
            self.bar.set_description(stage, refresh=False)
            self.bar.reset(total=100)
        self.bar.n = int(round(100 * min(max(fraction, 0.0), 1.0)))
        self.bar.refresh()


def _progress_callable(progress: Progress) -> tuple:
    """(callable or None, bar to close or None) for the ``progress`` argument."""
    if progress is None or progress is False:
        return None, None
    if progress is True:
        try:
            from tqdm.auto import tqdm
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise InputError("progress=True needs tqdm (pip install tqdm)") from e
        bar = tqdm(total=100, leave=False,
                   bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}")
        return _TqdmProgress(bar), bar
    if hasattr(progress, "update") and hasattr(progress, "reset") and not callable(progress):
        return _TqdmProgress(progress), None
    if callable(progress):
        return progress, None
    raise InputError("progress must be None, True, a callable (stage, fraction) or a tqdm bar")


def _run(preset: str, points: Any, kwargs: Dict[str, Any], progress: Progress) -> Result:
    array, extras = _points_of(points)
    callback, bar = _progress_callable(progress)
    try:
        out = _pointjet.filter(preset, array, kwargs, callback)
    finally:
        if bar is not None:
            bar.close()
    return Result(points=out["points"], normals=out["normals"], k1=out["k1"], k2=out["k2"],
                  d1=out["d1"], d2=out["d2"], quality=out["quality"],
                  report=Report._from_dict(out["report"]), extras=dict(extras),
                  _addresses=dict(out["addresses"]))


# ---- the presets -----------------------------------------------------------------------
# The defaults below are the library's (tests/test_api.py checks them against
# pointjet._pointjet.defaults(), which reads a default-constructed parameter struct).

_COMMON_DOC = """
    Parameters (keyword only; the defaults are the library's, docs/method.md §14):
      profile: "robust" (default; scale-free, noise-adaptive) or "paper" (the paper read
        literally).
      k: neighbourhood size, the point itself included (default 25, >= 3). With
        ``adaptive``, a noisy scan grows it (docs/method.md §12).
      sigma_f: spatial width, unitless (robust: sigma_f x the point's neighbourhood radius;
        paper: k sigma_f s_d^2). Default 1.0.
      sigma_theta: normal range width, degrees (robust). Default 15.0.
      sigma_position: position range width, in units of the measured noise sigma_n
        (robust). Default 2.0.
      sigma_curvature: curvature range width, in units of the median ||dGamma|| (robust).
        Default 1.0.
      normal_iterations: rounds of the normal filter per pass (robust; paper: one).
        Default 20.
      adaptive: derive the noise-dependent widths, normal rounds and k from the measured
        sigma_n / s_d (docs/method.md §12); False uses the numbers as given. Default True.
      backend: "auto" (default: OpenCL when a device exists, else the CPU), "opencl" (an
        OpenCLError when none works) or "cpu" (the double-precision reference path).
      device: the OpenCL device: "" (default: first GPU, else first CPU; the environment
        variable POINTJET_OPENCL_DEVICE when set), "gpu", "cpu" or "PLATFORM:DEVICE".
      threads: threads of the CPU path and the k-NN; 0 (default) = all cores.
      progress: None (default), True (a tqdm bar), a tqdm bar, or a callable
        ``progress(stage: str, fraction: float)`` called from the calling thread; return
        False to stop (raises pointjet.Cancelled).

    The GIL is released while the library runs; Ctrl-C stops the call promptly and raises
    KeyboardInterrupt. The input is never modified.

    Returns: a Result (points, normals, k1, k2, d1, d2, quality, report).
    Raises: InputError (a ValueError) for bad input or parameters, OpenCLError (a
    RuntimeError) when backend="opencl" fails, Cancelled when progress returned False.
"""


def denoise(
    points: PointsLike,
    *,
    profile: str = "robust",
    k: int = 25,
    sigma_f: float = 1.0,
    sigma_theta: float = 15.0,
    sigma_position: float = 2.0,
    sigma_curvature: float = 1.0,
    normal_iterations: int = 20,
    adaptive: bool = True,
    backend: str = "auto",
    device: str = "",
    threads: int = 0,
    progress: Progress = None,
) -> Result:
    kwargs = dict(profile=profile, k=k, sigma_f=sigma_f, sigma_theta=sigma_theta,
                  sigma_position=sigma_position, sigma_curvature=sigma_curvature,
                  normal_iterations=normal_iterations, adaptive=adaptive, backend=backend,
                  device=device, threads=threads)
    return _run("denoise", points, kwargs, progress)


def smooth(
    points: PointsLike,
    *,
    passes: int = 1,
    profile: str = "robust",
    k: int = 25,
    sigma_f: float = 1.0,
    sigma_theta: float = 15.0,
    sigma_position: float = 2.0,
    sigma_curvature: float = 1.0,
    normal_iterations: int = 20,
    adaptive: bool = True,
    backend: str = "auto",
    device: str = "",
    threads: int = 0,
    progress: Progress = None,
) -> Result:
    kwargs = dict(passes=passes, profile=profile, k=k, sigma_f=sigma_f, sigma_theta=sigma_theta,
                  sigma_position=sigma_position, sigma_curvature=sigma_curvature,
                  normal_iterations=normal_iterations, adaptive=adaptive, backend=backend,
                  device=device, threads=threads)
    return _run("smooth", points, kwargs, progress)


def enhance(
    points: PointsLike,
    *,
    iterations: int = 20,
    s0_max: float = 400.0,
    profile: str = "robust",
    k: int = 25,
    sigma_f: float = 1.0,
    sigma_theta: float = 15.0,
    sigma_position: float = 2.0,
    sigma_curvature: float = 1.0,
    normal_iterations: int = 20,
    adaptive: bool = True,
    backend: str = "auto",
    device: str = "",
    threads: int = 0,
    progress: Progress = None,
) -> Result:
    kwargs = dict(iterations=iterations, s0_max=s0_max, profile=profile, k=k, sigma_f=sigma_f,
                  sigma_theta=sigma_theta, sigma_position=sigma_position,
                  sigma_curvature=sigma_curvature, normal_iterations=normal_iterations,
                  adaptive=adaptive, backend=backend, device=device, threads=threads)
    return _run("enhance", points, kwargs, progress)


def jets(
    points: PointsLike,
    *,
    filter_jets: bool = False,
    profile: str = "robust",
    k: int = 25,
    sigma_f: float = 1.0,
    sigma_theta: float = 15.0,
    sigma_position: float = 2.0,
    sigma_curvature: float = 1.0,
    normal_iterations: int = 20,
    adaptive: bool = True,
    backend: str = "auto",
    device: str = "",
    threads: int = 0,
    progress: Progress = None,
) -> Result:
    kwargs = dict(filter_jets=filter_jets, profile=profile, k=k, sigma_f=sigma_f,
                  sigma_theta=sigma_theta, sigma_position=sigma_position,
                  sigma_curvature=sigma_curvature, normal_iterations=normal_iterations,
                  adaptive=adaptive, backend=backend, device=device, threads=threads)
    return _run("jets", points, kwargs, progress)


denoise.__doc__ = """Denoise a raw, noisy scan: a drifting pass, then a non-drifting pass
    (docs/method.md §10).
""" + _COMMON_DOC
smooth.__doc__ = """Smooth less noisy data: ``passes`` non-drifting passes, points move only
    along their normal (docs/method.md §10).

      passes: number of non-drifting passes (default 1).
""" + _COMMON_DOC
enhance.__doc__ = """Sharpen rounded edges into creases: ``iterations`` passes whose shock
    formation control s0 ramps from 0 to ``s0_max`` (docs/method.md §11). With the robust
    profile enhance filters with the paper's kernels, so the robust widths
    (sigma_theta, sigma_position) do not apply.

      iterations: passes (default 20).
      s0_max: shock formation control at the last pass, unitless (default 400.0).
""" + _COMMON_DOC
jets.__doc__ = """Per-point normals, principal curvatures and directions, and quality; the
    positions are kept (``points`` is a copy of the input).

      filter_jets: also run the curvature and normal filters (docs/method.md §10 steps
        3-5). Default False.
""" + _COMMON_DOC


def defaults(preset: str) -> Dict[str, Any]:
    """The keywords of ``preset`` ("denoise", "smooth", "enhance", "jets") with the
    library's defaults, read from its parameter structs."""
    return dict(_pointjet.defaults(preset))


# ---- files -----------------------------------------------------------------------------


def _is_laz(path: str, format: str, writing: bool) -> bool:
    if format.lower() == "laz":
        return True
    if format.lower() != "auto":
        return False
    return path.lower().endswith(".laz") or (not writing and _laz.is_laz_file(path))


def read(path: Union[str, os.PathLike], format: str = "auto") -> Cloud:
    """Read a point cloud: PLY (ascii, binary either endian, any scalar type), XYZ (3 or 6
    columns), OFF, PCD (ascii, binary), LAS (1.0-1.4, point formats 0-10), LAZ (with the
    optional packages laspy and lazrs), or a Stanford ``.conf`` (its scans posed and
    merged). The format is detected from the content unless ``format`` ("ply", "xyz",
    "off", "pcd", "las", "laz") says it.

    Known properties fill the Cloud's fields (float64, owning the library's buffers);
    every other per-point property comes back in ``cloud.extras`` by name, as an array of
    its file's scalar type (LAS: intensity, classification, gps_time, red... as laspy
    names them, and the extra bytes). Raises InputError naming the file, and the line or
    byte offset, on a malformed or missing file.
    """
    path = os.fspath(path)
    if _is_laz(path, format, writing=False):
        return _laz.read_laz(path, lambda plain: read(plain, "las"))
    d = _pointjet.read(path, format)
    extras = {}
    for name, type_name, values in d["extras"]:
        dtype = _PLY_DTYPES.get(_PLY_ALIASES.get(type_name, type_name), np.float64)
        # Held as float64 by the library, which represents every PLY scalar exactly.
        extras[name] = values if dtype is np.float64 else values.astype(dtype)
    return Cloud(d["positions"], normals=d["normals"], k1=d["k1"], k2=d["k2"], d1=d["d1"],
                 quality=d["quality"], extras=extras)


def _column(name: str, a: Any, n: int, width: int) -> Optional[np.ndarray]:
    if a is None:
        return None
    a = np.ascontiguousarray(a, dtype=np.float64)
    want = (n, 3) if width == 3 else (n,)
    if a.shape != want:
        raise InputError(f"{name} must have shape {want}, not {a.shape}")
    return a


def write(
    path: Union[str, os.PathLike],
    cloud: Union[Cloud, Result, np.ndarray],
    *,
    format: str = "auto",
    ascii: bool = False,
    precision: str = "auto",
    directions: bool = False,
) -> None:
    """Write a Cloud, a Result (with the extras of its input) or an (n, 3) array.

    The format follows the extension (.ply .xyz .off .pcd .las .laz) unless ``format``
    says it. PLY and PCD hold every field present plus every extra, with its own type; XYZ
    holds x y z (and nx ny nz); OFF the vertices; LAS and LAZ (laspy + lazrs) the extras
    named as LAS dimensions in the point record, the fields (NormalX NormalY NormalZ,
    Curvature, k1 k2, quality) and other extras as extra bytes, positions on a grid chosen
    from the bounds (docs/cli.md). ``ascii``: PLY/PCD as text (default binary little
    endian). ``precision``: the scalar type of the fields, "auto" (PLY double, PCD and LAS
    float), "float" or "double". ``directions``: also write d1x d1y d1z. The file is
    written atomically (a temporary file renamed over it): a failure leaves no partial file.
    """
    path = os.fspath(path)
    if _is_laz(path, format, writing=True):
        return _laz.write_laz(path, lambda plain: write(
            plain, cloud, format="las", precision=precision, directions=directions))
    if isinstance(cloud, Result):
        cloud = cloud.to_cloud()
    elif not isinstance(cloud, Cloud):
        cloud = Cloud(cloud)
    positions = cloud.positions
    if not isinstance(positions, np.ndarray) or positions.ndim != 2 or positions.shape[1] != 3:
        raise InputError(f"positions must have shape (n, 3), not {np.shape(positions)}")
    n = positions.shape[0]
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    extras = []
    for name, values in cloud.extras.items():
        values = np.asarray(values)
        if values.shape != (n,):
            raise InputError(f"extra property '{name}' must have shape ({n},), not {values.shape}")
        type_name = _DTYPE_PLY.get(values.dtype)
        if values.dtype.kind in "iu" and values.dtype.itemsize == 8 and (
                values.size == 0 or np.abs(values.astype(np.float64)).max() <= 2.0**53):
            type_name = "double"  # 64-bit integers (LAS wavepacket_offset): exact as double
        if type_name is None:
            raise InputError(
                f"extra property '{name}' has dtype {values.dtype}; use an integer type of "
                "8-32 bits, float32 or float64")
        extras.append((name, type_name, np.ascontiguousarray(values, dtype=np.float64)))
    _pointjet.write(path, positions, _column("normals", cloud.normals, n, 3),
                    _column("k1", cloud.k1, n, 1), _column("k2", cloud.k2, n, 1),
                    _column("d1", cloud.d1, n, 3), _column("quality", cloud.quality, n, 1),
                    extras, format, ascii, precision, directions)
