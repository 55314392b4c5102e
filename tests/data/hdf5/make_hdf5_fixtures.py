"""Write the HDF5 test fixtures in this folder and expected.json beside them.

Every file is written by h5py (libhdf5), the reference implementation, and
expected.json holds what h5py reads back: shape, dtype, chunks, filters,
attributes, axis labels, statistics and a few probes by array index (C order,
slowest axis first). volscope's reader is checked against this file only.

    python3 -m venv /tmp/h5venv
    /tmp/h5venv/bin/pip install h5py numpy
    /tmp/h5venv/bin/python tests/data/hdf5/make_hdf5_fixtures.py

Values come from closed formulas (no random numbers), so rerunning the script
writes the same data.
"""

import json
import os

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def grid(shape):
    """Index arrays for `shape`, slowest axis first."""
    return np.indices(shape)


def pattern(shape, weights, offset=0):
    """sum(weights[d] * index[d]) + offset, as int64."""
    idx = grid(shape)
    out = np.full(shape, offset, dtype=np.int64)
    for d, w in enumerate(weights):
        out = out + w * idx[d]
    return out


def path_of(name):
    return os.path.join(HERE, name)


# ---------------------------------------------------------------- fixtures


def chunked_gzip_u16():
    data = (pattern((20, 24, 28), (1000, 37, 3)) % 65536).astype(np.uint16)
    with h5py.File(path_of("chunked_gzip_u16.h5"), "w") as f:
        f.create_dataset("volume", data=data, chunks=(8, 8, 8), compression="gzip", compression_opts=4)


def chunked_shuffle_gzip_f32():
    idx = grid((17, 19, 23))
    data = (np.sin(idx[0] * 0.3) * 100 + idx[1] * 0.5 - idx[2] * 0.25).astype(np.float32)
    with h5py.File(path_of("chunked_shuffle_gzip_f32.h5"), "w") as f:
        f.create_dataset("volume", data=data, chunks=(5, 7, 9), shuffle=True, compression="gzip")


def contiguous_float():
    a = (pattern((10, 12, 14), (4, 2, 1)) * 0.25 - 3).astype(np.float32)
    b = (pattern((6, 7, 8), (100, 10, 1)) * 1e-3 + 0.125).astype(np.float64)
    with h5py.File(path_of("contiguous_f32_f64.h5"), "w") as f:
        f.create_dataset("f32", data=a)
        f.create_dataset("f64", data=b)


def big_endian_i16():
    data = (pattern((5, 6, 7), (100, 10, 1), -150)).astype(">i2")
    with h5py.File(path_of("big_endian_i16.h5"), "w") as f:
        f.create_dataset("volume", data=data)
        f.create_dataset("volume_chunked", data=data, chunks=(2, 3, 7), compression="gzip")


def zyxc_dimension_labels():
    data = (pattern((6, 10, 12, 3), (40, 4, 1, 80)) % 256).astype(np.uint8)
    with h5py.File(path_of("zyxc_dimension_labels_u8.h5"), "w") as f:
        d = f.create_dataset("image", data=data, chunks=(3, 5, 6, 3), compression="gzip")
        for i, label in enumerate("zyxc"):
            d.dims[i].label = label


def axistags():
    data = (pattern((3, 10, 12, 2), (60, 5, 1, 100)) % 256).astype(np.uint8)
    tags = {
        "axes": [
            {"key": "t", "typeFlags": 8, "resolution": 0, "description": ""},
            {"key": "y", "typeFlags": 2, "resolution": 0, "description": ""},
            {"key": "x", "typeFlags": 2, "resolution": 0, "description": ""},
            {"key": "c", "typeFlags": 1, "resolution": 0, "description": ""},
        ]
    }
    with h5py.File(path_of("axistags_tyxc_u8.h5"), "w") as f:
        d = f.create_dataset("exported_data", data=data)
        d.attrs["axistags"] = json.dumps(tags, indent=2)


def tzyx_4d():
    data = pattern((3, 5, 8, 10), (1000, 100, 10, 1)).astype(np.uint16)
    with h5py.File(path_of("tzyx_u16.h5"), "w") as f:
        d = f.create_dataset("data", data=data, chunks=(1, 5, 8, 10))
        for i, label in enumerate("tzyx"):
            d.dims[i].label = label


def bigdataviewer():
    base = (8, 12, 16)
    levels = 3
    with h5py.File(path_of("bdv_pyramid.h5"), "w") as f:
        for s in range(2):
            g = f.create_group(f"s{s:02d}")
            g.create_dataset("resolutions", data=np.array([[2.0**l] * 3 for l in range(levels)]))
            g.create_dataset("subdivisions", data=np.array([[4, 4, 4]] * levels, dtype=np.int32))
        for t in range(2):
            for s in range(2):
                for l in range(levels):
                    shape = tuple(n >> l for n in base)
                    data = pattern(shape, (100, 10, 1), 1000 * t + 500 * s + 50 * l).astype(np.int16)
                    f.create_dataset(
                        f"t{t:05d}/s{s:02d}/{l}/cells",
                        data=data,
                        chunks=tuple(min(4, n) for n in shape),
                        compression="gzip",
                    )


def multi_rank():
    with h5py.File(path_of("multi_rank.h5"), "w") as f:
        f.create_dataset("scalar", data=np.float64(2.5))
        f.create_dataset("line", data=(np.arange(50) * 3 - 70).astype(np.int32))
        f.create_dataset("image", data=(pattern((20, 30), (7, 1)) % 256).astype(np.uint8))
        f.create_dataset("volume", data=pattern((4, 5, 6), (1 << 20, 1 << 10, 1)).astype(np.uint32))
        f.create_dataset("five", data=(pattern((2, 2, 2, 2, 3), (1, 2, 4, 8, 16)) - 20).astype(np.int64))
        f.create_dataset("wide", data=(pattern((3, 4), (1, 4)) + (1 << 40)).astype(np.uint64))
        f.create_dataset("signed8", data=(pattern((4, 4, 4), (16, 4, 1)) - 64).astype(np.int8))


def string_attributes():
    data = pattern((4, 5, 6), (30, 6, 1)).astype(np.float32) * 0.5
    with h5py.File(path_of("string_attributes.h5"), "w") as f:
        f.attrs["creator"] = "make_hdf5_fixtures.py"
        d = f.create_dataset("stack", data=data)
        d.attrs["element_size_um"] = np.array([2.0, 0.5, 0.25])
        d.attrs["units"] = "um"
        d.attrs["unit_fixed"] = np.bytes_("micron")
        d.attrs["count"] = np.int32(42)
        d.attrs["scale"] = np.float32(1.5)
        d.attrs["offsets"] = np.array([-1, 0, 7], dtype=np.int16)
        d.attrs["description"] = "A small float stack with units."


def nested_groups():
    with h5py.File(path_of("nested_groups.h5"), "w") as f:
        f.create_dataset("top", data=np.arange(10, dtype=np.uint8))
        f.create_dataset("a/b/vol", data=(pattern((4, 6, 8), (48, 8, 1)) % 256).astype(np.uint8))
        f.create_dataset("a/other", data=np.linspace(0, 1, 11).astype(np.float64))
        f.create_dataset("c/d/e", data=pattern((3, 3), (3, 1)).astype(np.int16))


def latest_format():
    """libver='latest': v2 object headers, compact groups, the newer chunk indices."""
    with h5py.File(path_of("latest_format.h5"), "w", libver="latest") as f:
        vol = (pattern((12, 13, 14), (200, 15, 1)) % 60000).astype(np.uint16)
        f.create_dataset("fixed_array", data=vol, track_times=False, chunks=(4, 5, 6), compression="gzip")
        f.create_dataset("extensible", data=vol, track_times=False, chunks=(4, 5, 6), maxshape=(None, 13, 14), shuffle=True, compression="gzip")
        f.create_dataset("btree_v2", data=vol, track_times=False, chunks=(4, 5, 6), maxshape=(None, None, 14), compression="gzip")
        f.create_dataset("single_chunk", data=vol, track_times=False, chunks=vol.shape, compression="gzip")
        small = pattern((3, 4), (4, 1)).astype(np.int32)
        space = h5py.h5s.create_simple(small.shape)
        dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
        dcpl.set_layout(h5py.h5d.COMPACT)
        dcpl.set_obj_track_times(False)
        dsid = h5py.h5d.create(f.id, b"compact", h5py.h5t.NATIVE_INT32, space, dcpl=dcpl)
        dsid.write(h5py.h5s.ALL, h5py.h5s.ALL, small)


def filters():
    vol = pattern((8, 9, 10), (90, 10, 1)).astype(np.int32)
    with h5py.File(path_of("filters.h5"), "w") as f:
        f.create_dataset("fletcher32_gzip", data=vol, chunks=(4, 9, 10), fletcher32=True, compression="gzip")
        f.create_dataset("lzf", data=vol, chunks=(4, 9, 10), compression="lzf")
        f.create_dataset("scaleoffset", data=vol, chunks=(4, 9, 10), scaleoffset=0)
        f.create_dataset("fill_only", shape=(4, 4, 4), dtype=np.uint8, chunks=(2, 2, 2), fillvalue=7)


def unsupported_types():
    with h5py.File(path_of("unsupported_types.h5"), "w") as f:
        rec = np.zeros(4, dtype=[("a", np.int32), ("b", np.float64)])
        rec["a"] = np.arange(4)
        f.create_dataset("compound", data=rec)
        f.create_dataset("strings", data=np.array([b"ab", b"cd"], dtype="S2"))
        f.create_dataset("vlen_strings", data=["x", "yz"], dtype=h5py.string_dtype())
        f.create_dataset("ok", data=np.arange(6, dtype=np.uint8).reshape(2, 3))
        # A zfp-compressed chunk (filter 32013) that neither h5py nor volscope
        # can decode: written raw, past the filter pipeline.
        d = f.create_dataset("unknown_filter", shape=(4, 4), dtype=np.float32, chunks=(4, 4), compression=32013, allow_unknown_filter=True)
        d.id.write_direct_chunk((0, 0), bytes(range(40)))


# ---------------------------------------------------------------- expected

# Names for filter ids: h5py's for the three it names, hdf5plugin's otherwise.
FILTER_NAMES = {
    1: "gzip", 2: "shuffle", 3: "fletcher32", 4: "szip", 5: "nbit", 6: "scaleoffset",
    307: "bzip2", 32000: "lzf", 32001: "blosc", 32004: "lz4", 32008: "bitshuffle",
    32013: "zfp", 32015: "zstd",
}
NOT_COMPRESSING = {2, 3, 5, 6}


def dtype_text(dt):
    """numpy's name for native or single-byte types, its '>i2' form for big-endian."""
    if dt.kind in "iuf":
        if dt.byteorder == ">" or (dt.byteorder == "=" and not np.little_endian):
            return dt.str
        return dt.name
    if dt.kind == "O":
        return "vlen_string" if h5py.check_string_dtype(dt) else "vlen"
    return {"V": "compound", "S": "string"}.get(dt.kind, dt.kind)


def attr_json(v):
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, str):
        return v
    a = np.asarray(v)
    if a.dtype.kind in "SO":
        items = [x.decode() if isinstance(x, bytes) else str(x) for x in a.reshape(-1)]
        return items if a.ndim else items[0]
    if a.dtype.kind in "iufb":
        return a.tolist()
    return None


def labels_of(d):
    labels = [d.dims[i].label for i in range(d.ndim)]
    if d.ndim and all(labels):
        return [l.lower() for l in labels]
    tags = d.attrs.get("axistags")
    if tags is not None:
        keys = [a["key"].lower() for a in json.loads(tags)["axes"]]
        if len(keys) == d.ndim:
            return keys
    return None


def probes_of(arr):
    if arr.ndim == 0:
        return [{"index": [], "value": arr.item()}]
    shape = arr.shape
    picks = [tuple(0 for _ in shape), tuple(n - 1 for n in shape), tuple(n // 2 for n in shape)]
    picks.append(tuple((i * 7 + 3) % n for i, n in enumerate(shape)))
    picks.append(tuple((i * 5 + 1) % n for i, n in enumerate(shape)))
    return [{"index": list(p), "value": arr[p].item()} for p in picks]


def describe(name, obj):
    dcpl = obj.id.get_create_plist()
    ids = [dcpl.get_filter(i)[0] for i in range(dcpl.get_nfilters())]
    d = {
        "path": name,
        "shape": list(obj.shape),
        "dtype": dtype_text(obj.dtype),
        "chunks": list(obj.chunks) if obj.chunks else None,
        "compression": obj.compression,
        "filters": [FILTER_NAMES.get(i, f"filter {i}") for i in ids],
        "compression_filter": next((FILTER_NAMES.get(i, f"filter {i}") for i in ids if i not in NOT_COMPRESSING), None),
        "shuffle": bool(obj.shuffle),
        "fletcher32": bool(obj.fletcher32),
        "scaleoffset": obj.scaleoffset,
        "layout": {0: "compact", 1: "contiguous", 2: "chunked"}.get(dcpl.get_layout(), "other"),
        "attrs": {k: attr_json(v) for k, v in obj.attrs.items()},
        "labels": labels_of(obj),
    }
    if obj.dtype.kind in "iuf":
        try:
            arr = obj[()]
        except OSError as e:
            d["unreadable"] = str(e)
            return d
        a = np.asarray(arr, dtype=np.float64)
        d["stats"] = {"count": int(a.size), "min": float(a.min()), "max": float(a.max()), "mean": float(a.mean())}
        d["probes"] = probes_of(np.asarray(arr))
    return d


def expected(files):
    out = []
    for name in files:
        entries = []
        with h5py.File(path_of(name), "r") as f:

            def visit(n, obj):
                if isinstance(obj, h5py.Dataset):
                    entries.append(describe(n, obj))

            f.visititems(visit)
        out.append({"file": name, "bytes": os.path.getsize(path_of(name)), "datasets": entries})
    return out


def main():
    makers = [
        ("chunked_gzip_u16.h5", chunked_gzip_u16),
        ("chunked_shuffle_gzip_f32.h5", chunked_shuffle_gzip_f32),
        ("contiguous_f32_f64.h5", contiguous_float),
        ("big_endian_i16.h5", big_endian_i16),
        ("zyxc_dimension_labels_u8.h5", zyxc_dimension_labels),
        ("axistags_tyxc_u8.h5", axistags),
        ("tzyx_u16.h5", tzyx_4d),
        ("bdv_pyramid.h5", bigdataviewer),
        ("multi_rank.h5", multi_rank),
        ("string_attributes.h5", string_attributes),
        ("nested_groups.h5", nested_groups),
        ("latest_format.h5", latest_format),
        ("filters.h5", filters),
        ("unsupported_types.h5", unsupported_types),
    ]
    for _, make in makers:
        make()
    doc = {
        "written_by": f"h5py {h5py.version.version} (HDF5 {h5py.version.hdf5_version}), numpy {np.__version__}",
        "order": "visititems order (depth first, names sorted); indices slowest axis first",
        "files": expected([n for n, _ in makers]),
    }
    with open(path_of("expected.json"), "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
