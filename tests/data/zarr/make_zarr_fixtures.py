"""Write the Zarr and OME-Zarr test fixtures in this folder and expected.json.

Every store is written by zarr-python (the reference implementation, with
numcodecs), the OME-NGFF metadata by hand as the spec gives it, and
expected.json holds what zarr-python reads back: shape, dtype, statistics and
probes by array index (C order, slowest axis first).

    python3 -m venv /tmp/zvenv
    /tmp/zvenv/bin/pip install zarr numcodecs
    /tmp/zvenv/bin/python tests/data/zarr/make_zarr_fixtures.py

Values come from closed formulas, so rerunning writes the same data.
"""

import json
import os
import shutil

import numcodecs
import numpy as np
import zarr
from zarr.codecs import BloscCodec, BytesCodec, GzipCodec, ShardingCodec, TransposeCodec, ZstdCodec

HERE = os.path.dirname(os.path.abspath(__file__))


def pattern(shape, dtype, offset=0):
    idx = np.indices(shape)
    w = [7, 3, 1, 5, 11][: len(shape)]
    v = sum(wi * ii for wi, ii in zip(w[::-1], idx)) + offset
    return v.astype(dtype)


def facts(a):
    a = np.asarray(a)
    f = a.astype(np.float64)
    probes = []
    for k in [0, a.size - 1, a.size // 3, (2 * a.size) // 5]:
        ai = [int(x) for x in np.unravel_index(k, a.shape)]
        probes.append({"array_index": ai, "value": a[tuple(ai)].item()})
    return {
        "shape": list(a.shape),
        "dtype": str(a.dtype),
        "stats": {"min": float(f.min()), "max": float(f.max()), "mean": float(f.mean())},
        "probes": probes,
    }


def fresh(name):
    p = os.path.join(HERE, name)
    shutil.rmtree(p, ignore_errors=True)
    return p


def main():
    out = {}

    # v3, u16, sharded with gzip inside: partial reads of a shard.
    p = fresh("v3_u16_sharded.zarr")
    a = zarr.create_array(p, shape=(5, 6, 8), chunks=(2, 3, 4), shards=(4, 6, 8), dtype="uint16",
                          compressors=[GzipCodec(level=5)], fill_value=0, zarr_format=3,
                          dimension_names=["z", "y", "x"])
    data = pattern((5, 6, 8), np.uint16, 100)
    a[:] = data
    out["v3_u16_sharded.zarr"] = facts(data)

    # v3, f32, big-endian bytes and a transpose codec (F order on disk), blosc zstd.
    p = fresh("v3_f32_be_transpose.zarr")
    a = zarr.create_array(p, shape=(4, 5, 6), chunks=(4, 5, 3), dtype="float32",
                          filters=[TransposeCodec(order=[2, 1, 0])],
                          serializer=BytesCodec(endian="big"),
                          compressors=[BloscCodec(cname="zstd", clevel=3, shuffle="bitshuffle")],
                          zarr_format=3)
    data = (pattern((4, 5, 6), np.float32) * 0.5 - 20).astype(np.float32)
    a[:] = data
    out["v3_f32_be_transpose.zarr"] = facts(data)

    # v2, float16, F order, '/' separator, zlib; one chunk left unwritten (fill value 7).
    p = fresh("v2_f16_forder_missing.zarr")
    a = zarr.create_array(p, shape=(4, 6, 6), chunks=(4, 3, 3), dtype="float16", order="F",
                          compressors=numcodecs.Zlib(level=3), fill_value=7, zarr_format=2,
                          chunk_key_encoding={"name": "v2", "separator": "/"})
    data = (pattern((4, 6, 6), np.float16) / 4).astype(np.float16)
    data[:, 3:, 3:] = 7
    a[:, :3, :] = data[:, :3, :]
    a[:, 3:, :3] = data[:, 3:, :3]
    out["v2_f16_forder_missing.zarr"] = facts(data)

    # v2, i16, numcodecs lz4 (zarr-python 2's frequent default elsewhere).
    p = fresh("v2_i16_lz4.zarr")
    a = zarr.create_array(p, shape=(3, 4, 5), chunks=(2, 2, 5), dtype="<i2",
                          compressors=numcodecs.LZ4(acceleration=1), zarr_format=2)
    data = pattern((3, 4, 5), np.int16, -30)
    a[:] = data
    out["v2_i16_lz4.zarr"] = facts(data)

    # v3 bool, 2-D: opens as w x h x 1, values 0 and 1.
    p = fresh("v3_bool_2d.zarr")
    a = zarr.create_array(p, shape=(6, 7), chunks=(3, 7), dtype="bool", zarr_format=3)
    data = (pattern((6, 7), np.int64) % 3 == 0)
    a[:] = data
    out["v3_bool_2d.zarr"] = facts(data.astype(np.uint8))

    # v3 strings: refused.
    p = fresh("v3_strings.zarr")
    a = zarr.create_array(p, shape=(3,), chunks=(3,), dtype=str, zarr_format=3)
    a[:] = np.array(["a", "bc", "def"])
    out["v3_strings.zarr"] = {"refused": "variable-length"}

    # OME-Zarr 0.5 (Zarr v3): c,z,y,x, two channels, xy-only downsampling,
    # translation per level, omero windows and colours, a labels group.
    p = fresh("ome_v05_czyx.ome.zarr")
    root = zarr.open_group(p, mode="w", zarr_format=3)
    full = np.stack([pattern((4, 8, 12), np.uint16, 10), pattern((4, 8, 12), np.uint16, 500)])
    levels = [full, full[:, :, ::2, ::2]]
    datasets = []
    for n, lv in enumerate(levels):
        arr = root.create_array(str(n), shape=lv.shape, chunks=(1, 2, 4, 4), dtype="uint16",
                                compressors=[ZstdCodec(level=3)], dimension_names=["c", "z", "y", "x"])
        arr[:] = lv
        f = 2 ** n
        datasets.append({"path": str(n), "coordinateTransformations": [
            {"type": "scale", "scale": [1.0, 2.0, 0.5 * f, 0.25 * f]},
            {"type": "translation", "translation": [0.0, 10.0, 0.25 * (f - 1), 0.125 * (f - 1)]}]})
    root.attrs["ome"] = {
        "version": "0.5",
        "multiscales": [{"name": "cells", "axes": [
            {"name": "c", "type": "channel"},
            {"name": "z", "type": "space", "unit": "micrometer"},
            {"name": "y", "type": "space", "unit": "micrometer"},
            {"name": "x", "type": "space", "unit": "micrometer"}], "datasets": datasets}],
        "omero": {"channels": [
            {"label": "DAPI", "color": "0000FF", "active": True,
             "window": {"start": 20, "end": 200, "min": 0, "max": 65535}},
            {"label": "GFP", "color": "00FF00", "active": True,
             "window": {"start": 600, "end": 900, "min": 0, "max": 65535}}]},
    }
    labels = root.create_group("labels")
    labels.attrs["ome"] = {"version": "0.5", "labels": ["nuclei"]}
    out["ome_v05_czyx.ome.zarr"] = dict(facts(full), levels=[list(l.shape) for l in levels])

    # OME-Zarr 0.4 (Zarr v2): t,z,y,x with 2 time points; 10 -> 5 -> 2 in z, y, x.
    p = fresh("ome_v04_tzyx.ome.zarr")
    root = zarr.open_group(p, mode="w", zarr_format=2)
    full = pattern((2, 10, 10, 10), np.uint8)
    shapes = [(2, 10, 10, 10), (2, 5, 5, 5), (2, 2, 2, 2)]
    datasets = []
    for n, s in enumerate(shapes):
        step = 10 // s[1]
        lv = full[:, ::step, ::step, ::step][:, : s[1], : s[2], : s[3]]
        arr = root.create_array(str(n), shape=s, chunks=(1, 5, 5, 5), dtype="uint8",
                                compressors=numcodecs.Blosc(cname="lz4", clevel=5))
        arr[:] = lv
        datasets.append({"path": str(n), "coordinateTransformations": [
            {"type": "scale", "scale": [1.0, 3.0 * 10 / s[1], 3.0 * 10 / s[2], 3.0 * 10 / s[3]]}]})
    root.attrs["multiscales"] = [{"version": "0.4", "axes": [
        {"name": "t", "type": "time", "unit": "second"},
        {"name": "z", "type": "space", "unit": "nanometer"},
        {"name": "y", "type": "space", "unit": "nanometer"},
        {"name": "x", "type": "space", "unit": "nanometer"}], "datasets": datasets}]
    out["ome_v04_tzyx.ome.zarr"] = dict(facts(full), levels=[list(s) for s in shapes])

    # bioformats2raw layout: a group around series "0" and "1" (NGFF 0.4 images).
    p = fresh("bf2raw.zarr")
    top = zarr.open_group(p, mode="w", zarr_format=2)
    top.attrs["bioformats2raw.layout"] = 3
    for s in ("0", "1"):
        g = top.create_group(s)
        img = pattern((3, 4, 5), np.uint8, 40 * int(s))
        arr = g.create_array("0", shape=img.shape, chunks=img.shape, dtype="uint8")
        arr[:] = img
        g.attrs["multiscales"] = [{"version": "0.4", "axes": [
            {"name": "z", "type": "space"}, {"name": "y", "type": "space"}, {"name": "x", "type": "space"}],
            "datasets": [{"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [1, 1, 1]}]}]}]
    out["bf2raw.zarr"] = facts(pattern((3, 4, 5), np.uint8, 0))

    with open(os.path.join(HERE, "expected.json"), "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
        f.write("\n")


if __name__ == "__main__":
    main()
