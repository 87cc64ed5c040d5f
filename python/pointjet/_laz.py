"""LAZ (compressed LAS) through laspy with its lazrs backend, both optional (pip install
laspy lazrs). A .laz is decompressed to a temporary .las that pointjet's own LAS reader
reads, and written the other way round, so a .laz holds exactly what pointjet's .las holds
(the dimensions, extra bytes and grid of docs/cli.md, LAS section)."""

from __future__ import annotations

import os
import tempfile
from typing import Any, Callable

from ._errors import InputError


def _laspy() -> Any:
    try:
        import laspy
        import lazrs  # noqa: F401  (laspy's LAZ backend)
    except ImportError as e:
        raise InputError(
            "LAZ needs the Python packages laspy and lazrs (pip install laspy lazrs); "
            f"missing: {e.name}") from None
    return laspy


def is_laz_file(path: str) -> bool:
    """True when the file starts like LAS with the compressed bit of LASzip set."""
    try:
        with open(path, "rb") as f:
            head = f.read(105)
    except OSError:
        return False
    return len(head) == 105 and head[:4] == b"LASF" and bool(head[104] & 0x80)


def read_laz(path: str, read_las: Callable[[str], Any]) -> Any:
    laspy = _laspy()
    if os.path.isdir(path):
        raise InputError(f"{path}: is a directory, not a file")
    try:
        las = laspy.read(path, laz_backend=laspy.LazBackend.Lazrs)
    except FileNotFoundError:
        raise InputError(f"{path}: cannot open for reading: no such file") from None
    except (OSError, ValueError, laspy.errors.LaspyException) as e:
        raise InputError(f"{path}: not a readable LAZ file: {e}") from None
    with tempfile.TemporaryDirectory(prefix="pointjet-laz-") as tmp:
        plain = os.path.join(tmp, "cloud.las")
        las.write(plain, do_compress=False)
        return read_las(plain)


def write_laz(path: str, write_las: Callable[[str], None]) -> None:
    """Atomic like every writer: a temporary file in the destination folder, renamed."""
    laspy = _laspy()
    folder = os.path.dirname(os.path.abspath(path))
    with tempfile.TemporaryDirectory(prefix="pointjet-laz-") as tmp:
        plain = os.path.join(tmp, "cloud.las")
        write_las(plain)
        las = laspy.read(plain)
        try:
            fd, partial = tempfile.mkstemp(prefix=".pointjet-", suffix=".laz", dir=folder)
        except OSError as e:
            raise InputError(f"{path}: cannot write: {e.strerror}") from None
        os.close(fd)
        try:
            las.write(partial, do_compress=True, laz_backend=laspy.LazBackend.Lazrs)
            os.replace(partial, path)
        except BaseException:
            os.unlink(partial)
            raise
