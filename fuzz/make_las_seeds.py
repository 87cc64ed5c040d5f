"""Writes the LAS fuzz seeds in fuzz/corpus/las/ (run from the repository root):
    python3 fuzz/make_las_seeds.py
Files from laspy (pip install laspy) for formats 0-10 with extra bytes, and files built
here byte by byte for what laspy does not write: deprecated array and undescribed
extra-bytes types, a LAS 1.3 waveform record, EVLRs. Each stays under the fuzzers'
-max_len (8192 bytes)."""

import os
import struct

import laspy
import numpy as np

OUT = os.path.join("fuzz", "corpus", "las")


def with_laspy(name, version, fmt, n=4, extra=()):
    header = laspy.LasHeader(point_format=fmt, version=version)
    header.scales = np.array([0.001, 0.001, 0.01])
    header.offsets = np.array([596000.0, 4243000.0, 0.0])
    for dim, dtype, kw in extra:
        header.add_extra_dim(laspy.ExtraBytesParams(name=dim, type=dtype, **kw))
    las = laspy.LasData(header)
    rng = np.random.default_rng(len(name))
    las.x = 596000 + rng.uniform(0, 100, n)
    las.y = 4243000 + rng.uniform(0, 100, n)
    las.z = rng.uniform(0, 30, n)
    for d in las.point_format.dimensions:
        if d.name in ("X", "Y", "Z") or d.name in [e[0] for e in extra]:
            continue
        lo, hi = (0, 2) if d.num_bits < 8 and d.num_bits else (0, 7)
        las[d.name] = rng.integers(lo, hi, n).astype(las[d.name].dtype)
    for dim, dtype, kw in extra:
        las[dim] = rng.uniform(-1, 1, n) if "f" in dtype else np.full(n, 3)
    las.write(os.path.join(OUT, name))


def header(minor, fmt, record, n, vlr_bytes, nvlr, extra_fields=b""):
    size = {2: 227, 3: 235, 4: 375}[minor]
    h = bytearray(size)
    h[0:4] = b"LASF"
    h[24], h[25] = 1, minor
    struct.pack_into("<HIIBHI", h, 94, size, size + vlr_bytes, nvlr, fmt, record, n)
    struct.pack_into("<6d", h, 131, 0.01, 0.01, 0.01, 1000.0, 2000.0, 0.0)
    if minor == 4:
        struct.pack_into("<Q", h, 247, n)
    return h


def vlr(user, rid, payload):
    return struct.pack("<H16sHH32s", 0, user, rid, len(payload), b"") + payload


def descriptor(dtype, name, options=0, scale=(1, 1, 1), offset=(0, 0, 0)):
    d = bytearray(192)
    d[2], d[3] = dtype, options
    d[4 : 4 + len(name)] = name
    struct.pack_into("<3d3d", d, 112, *scale, *offset)
    return bytes(d)


def handmade_extra_bytes():
    # Format 6 + a deprecated 3 x int16 array (type 14), 3 undescribed bytes (type 0),
    # a scaled uint8, then 2 bytes no descriptor covers.
    descs = (descriptor(24, b"triple") + descriptor(0, b"raw", options=3)
             + descriptor(1, b"scaled", options=8 | 16, scale=(0.5, 1, 1), offset=(-3, 0, 0)))
    v = vlr(b"LASF_Spec", 4, descs)
    record = 30 + 6 + 3 + 1 + 2
    h = header(4, 6, record, 3, len(v), 1)
    pts = b"".join(struct.pack("<3i", i, -i, 2 * i) + bytes(range(i, i + record - 12)) for i in range(3))
    open(os.path.join(OUT, "handmade-1.4-fmt6-array-extra-bytes.las"), "wb").write(bytes(h) + v + pts)


def handmade_waveform_13():
    # LAS 1.3 format 4, internal waveform data (global encoding bit 1) after the points.
    record, n = 57, 2
    h = header(3, 4, record, n, 0, 0)
    struct.pack_into("<H", h, 6, 2)
    pts = b"".join(struct.pack("<3i", i, i, i) + bytes(record - 12) for i in range(n))
    start = len(h) + len(pts)
    struct.pack_into("<Q", h, 227, start)
    payload = bytes(range(40))
    evlr = struct.pack("<H16sHQ32s", 0, b"LASF_Spec", 65535, len(payload), b"waves") + payload
    open(os.path.join(OUT, "handmade-1.3-fmt4-waveform.las"), "wb").write(bytes(h) + pts + evlr)


def handmade_evlrs_14():
    record, n = 36, 2
    wkt = vlr(b"LASF_Projection", 2112, b'PROJCS["x"]\0')
    h = header(4, 7, record, n, len(wkt), 1)
    pts = b"".join(struct.pack("<3i", i, 2, 3) + bytes([i] * (record - 12)) for i in range(n))
    evlr = struct.pack("<H16sHQ32s", 0, b"someone", 9, 5, b"note") + b"hello"
    struct.pack_into("<QI", h, 235, len(h) + len(wkt) + len(pts), 1)
    open(os.path.join(OUT, "handmade-1.4-fmt7-evlr.las"), "wb").write(bytes(h) + wkt + pts + evlr)


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    with_laspy("laspy-1.2-fmt0.las", "1.2", 0)
    with_laspy("laspy-1.2-fmt1.las", "1.2", 1)
    with_laspy("laspy-1.2-fmt3.las", "1.2", 3)
    with_laspy("laspy-1.3-fmt5.las", "1.3", 5)
    with_laspy("laspy-1.4-fmt6-normals.las", "1.4", 6,
               extra=[("NormalX", "f4", {}), ("NormalY", "f4", {}), ("NormalZ", "f4", {}),
                      ("Curvature", "f4", {})])
    with_laspy("laspy-1.4-fmt8.las", "1.4", 8,
               extra=[("amplitude", "i2", {"scales": np.array([0.01]), "offsets": np.array([5.0])}),
                      ("tick", "u8", {})])
    with_laspy("laspy-1.4-fmt10.las", "1.4", 10)
    handmade_extra_bytes()
    handmade_waveform_13()
    handmade_evlrs_14()
    for f in sorted(os.listdir(OUT)):
        print(f, os.path.getsize(os.path.join(OUT, f)))
