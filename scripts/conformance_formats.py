"""The real-formats corpus (../shared/data/real-formats/manifest.json) for scripts/conformance.

That manifest has its own schema (see its README): a top-level object with
`entries`, each written by the independent reader of its field (OpenVDB and
NanoVDB C++, mrcfile and gemmi, VTK, h5py, zarr-python), with indices in the
file's own convention. Each checker here brings those to volscope's:

- OpenVDB/NanoVDB: the volume is the grid's active (index) bounding box,
  voxel 0 at `index_origin` = the box minimum; every grid is read with
  `--grid N` and compared, the default grid is the first fog volume, else
  the first float grid; a points grid and an empty grid must be refused
  with a message saying so.
- MRC: voxel axes are x, y, z (mapc/mapr/maps undone); the manifest's
  storage-order probe (column, row, section) is found at its
  `xyz_grid_index` minus `index_origin` (nxstart… in x, y, z order).
- VTK: point index i fastest; cell arrays open as a volume of cells whose
  centres sit half a spacing inside the points.
- HDF5: the largest dataset of three or more dimensions, shape reversed.
- Zarr: the array's shape reversed (fastest axis first), a 1-D or 2-D
  array padded with 1s; for OME-Zarr the axes by name (t, c, z, y, x when
  NGFF 0.1-0.3 names none), `c` as channels, every level listed, and the
  world placement of level 0 from the manifest's matrix (rows in the
  axes' order) or, where the manifest leaves it null (0.6-dev), composed
  here from the JSON it quotes (`multiscales_raw`).

Only the Python standard library is used.
"""

import math

AFFINE_TOL = 1e-4
MEAN_REL = 1e-6
F32_REL = 2.0 ** -24
SCALE = {"u8": 255.0, "u16": 65535.0, "i8": 127.0, "i16": 32767.0}

FORMAT_NAMES = {
    "OpenVDB": "vdb",
    "NanoVDB": "nanovdb",
    "MRC/CCP4": "mrc",
    "VTK ImageData (.vti)": "vti",
    "VTK legacy STRUCTURED_POINTS (.vtk)": "vtk",
    "HDF5": "hdf5",
    "Zarr (plain array, not OME)": "zarr",
    "OME-Zarr": "ome-zarr",
}


def num(x):
    if isinstance(x, str):
        return {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}[x]
    return float(x)


def close(a, b, abs_tol=0.0, rel_tol=0.0):
    a, b = num(a), num(b)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b or abs(a - b) <= max(abs_tol, rel_tol * max(abs(a), abs(b)))


def mat_apply(m, v):
    return [sum(m[r][c] * v[c] for c in range(3)) + m[r][3] for r in range(3)]


class Run:
    """One volscope `info --json` call and its parsed output."""

    def __init__(self, run, binary, path):
        self.run, self.binary, self.path = run, binary, path

    def info(self, extra, probes=()):
        args = ["info", "--json", self.path] + list(extra)
        for p in probes:
            args += ["--probe", ",".join(str(int(x)) for x in p)]
        rc, out, err, note = self.run(self.binary, args)
        if note:
            return None, f"crash: {note}"
        if rc != 0:
            return None, "refused: " + last_line(err)
        try:
            import json

            return json.loads(out), None
        except ValueError:
            return None, "output is not JSON"

    def refusal(self, extra):
        """The error message of a run that must fail, or why it did not."""
        rc, out, err, note = self.run(self.binary, ["info", "--json", self.path] + list(extra))
        if note:
            return None, f"crash: {note}"
        if rc == 0:
            return None, "read, but it must be refused"
        return last_line(err), None


def last_line(text):
    lines = [l for l in text.strip().splitlines() if l.strip()]
    return lines[-1][:200] if lines else ""


def values_of(info, got):
    """A probe's values in stored units (integers as stored)."""
    st = info["sample_type"]
    return got["stored"] if st in SCALE else got["value"]


def check_stats(info, want, why, rel=0.0, channels=None):
    """`want` is over every element, all channels together."""
    st = info["sample_type"]
    scale = SCALE.get(st, 1.0) if info.get("normalized") and st in SCALE else 1.0
    cs = info["channels_stats"]
    if channels is not None:
        cs = [cs[c] for c in channels]
    if any(c is None for c in cs):
        why.append("a channel has no finite value")
        return
    lo = min(c["min"] for c in cs) * scale
    hi = max(c["max"] for c in cs) * scale
    mean = sum(c["mean"] for c in cs) / len(cs) * scale
    if not close(lo, want["min"], 0.0, rel):
        why.append(f"min {lo} != {want['min']}")
    if not close(hi, want["max"], 0.0, rel):
        why.append(f"max {hi} != {want['max']}")
    if want.get("mean") is not None and not close(mean, want["mean"], 1e-9, max(rel, MEAN_REL)):
        why.append(f"mean {mean:.10g} != {want['mean']}")


def check_probes(info, probes, why, rel=0.0):
    """`probes`: (volscope ijk, expected value or list) pairs."""
    by = {tuple(p["ijk"]): p for p in info.get("probes", [])}
    for ijk, want in probes:
        got = by.get(tuple(ijk))
        if got is None:
            why.append(f"probe {list(ijk)} not printed")
            continue
        vals = values_of(info, got)
        wants = want if isinstance(want, list) else [want]
        for c, w in enumerate(wants):
            if w is None:
                continue  # a channel the manifest has no probe of
            if c >= len(vals) or not close(vals[c], w, 0.0, rel):
                why.append(f"probe {list(ijk)} channel {c}: {vals[c] if c < len(vals) else None} != {w}")
                break


def check_affine(info, want_world, why):
    """`want_world(v)`: the world point of volscope voxel v, from the manifest."""
    g = info.get("world_from_voxel")
    if g is None:
        why.append("no world_from_voxel printed")
        return
    w, h, d = info["dims"]
    worst = 0.0
    for k in (0, d - 1):
        for j in (0, h - 1):
            for i in (0, w - 1):
                a = want_world((i, j, k))
                b = mat_apply(g, (i, j, k))
                worst = max(worst, max(abs(x - y) for x, y in zip(a, b)))
    if worst > AFFINE_TOL:
        why.append(f"affine off by {worst:.4g} at a corner")


def check_common(info, fmt, why):
    want = FORMAT_NAMES.get(fmt)
    if want and info.get("format") != want:
        why.append(f"format {info.get('format')} != {want}")
    if info.get("frame") != "none":
        why.append(f"frame {info.get('frame')} != none")


# ---------------------------------------------------------------- VDB, NanoVDB


def is_points(g):
    t = (g.get("type") or "") + (g.get("value_type") or "")
    return "ptdata" in t or g.get("point_count") is not None


def default_grid(grids):
    """The first fog volume, else the first float grid (VDB and NanoVDB
    spell the class differently)."""
    for i, g in enumerate(grids):
        if (g.get("class") or "").lower() in ("fog volume", "fog") and g.get("active_voxel_count"):
            return i
    for i, g in enumerate(grids):
        t = (g.get("value_type") or g.get("type") or "").lower()
        if t.startswith("float") or t.startswith("fp") or t == "float8":
            if g.get("active_voxel_count") and not is_points(g):
                return i
    return None


def check_sparse(r, e, lines_why):
    grids = e["grids"]
    used = "exact"
    for n, g in enumerate(grids):
        why = []
        bbox = g.get("active_bbox") or g.get("index_bbox")
        if is_points(g):
            msg, bad = r.refusal(["--grid", str(n)])
            if bad:
                why.append(bad)
            elif "point" not in msg.lower():
                why.append(f"refused without saying it holds points: {msg}")
        elif not g.get("active_voxel_count") or bbox is None:
            msg, bad = r.refusal(["--grid", str(n)])
            if bad:
                why.append(bad)
            elif "empty" not in msg.lower():
                why.append(f"refused without saying the grid is empty: {msg}")
        else:
            lo = bbox[0]
            dims = [bbox[1][a] - bbox[0][a] + 1 for a in range(3)]
            inside = []
            for p in g.get("probes", []):
                v = [p["ijk"][a] - lo[a] for a in range(3)]
                if all(0 <= v[a] < dims[a] for a in range(3)):
                    inside.append((v, p["value"]))
            info, bad = r.info(["--grid", str(n)], [v for v, _ in inside])
            if bad:
                why.append(bad)
            else:
                check_common(info, e["format"], why)
                if info["dims"] != dims:
                    why.append(f"dims {info['dims']} != {dims}")
                if info.get("index_origin") != lo:
                    why.append(f"index_origin {info.get('index_origin')} != {lo}")
                if info.get("active_voxels") != g["active_voxel_count"]:
                    why.append(f"active_voxels {info.get('active_voxels')} != {g['active_voxel_count']}")
                st = g["stats"]
                a = info.get("active_stats") or {}
                for k in ("min", "max"):
                    if a.get(k) is None or not close(a[k], st[k], 0.0, F32_REL):
                        why.append(f"active {k} {a.get(k)} != {st[k]}")
                if a.get("mean") is None or not close(a["mean"], st["mean"], 1e-9, MEAN_REL):
                    why.append(f"active mean {a.get('mean')} != {st['mean']}")
                m = g["world_from_voxel"]
                if not why:
                    check_affine(info, lambda v: mat_apply(m, [v[i] + lo[i] for i in range(3)]), why)
                    check_probes(info, inside, why, F32_REL)
        if why:
            lines_why.append(f"grid {n} ({g.get('name')}): " + "; ".join(why[:3]))
    d = default_grid(grids)
    if d is None:
        msg, bad = r.refusal([])
        if bad:
            lines_why.append("default: " + bad)
        return "refused with its reason"
    info, bad = r.info([])
    if bad:
        lines_why.append("default grid: " + bad)
    elif info.get("grid_index") != d:
        lines_why.append(f"default grid {info.get('grid_index')} != {d}")
    return used


# ---------------------------------------------------------------- dense formats


def open_dense(r, e, dims, probes, why):
    """volscope's `info` of a dense entry with its probes, or None (with
    the reason in `why`) when it is refused or its dims differ."""
    info, bad = r.info([], [v for v, _ in probes])
    if bad:
        why.append(bad)
        return None
    check_common(info, e["format"], why)
    if info["dims"] != dims:
        why.append(f"dims {info['dims']} != {dims}")
        return None
    return info


# ---------------------------------------------------------------- MRC


def check_mrc(r, e, why):
    d = e["dims"]
    n = d["nx_ny_nz_columns_rows_sections"]
    axes = [m - 1 for m in d["mapc_mapr_maps"]]
    start = d["start_ncstart_nrstart_nsstart"]
    dims = [0, 0, 0]
    origin = [0, 0, 0]
    for a in range(3):
        dims[axes[a]] = n[a]
        origin[axes[a]] = start[a]
    probes = []
    for p in e["probes"]:
        v = [p["xyz_grid_index"][a] - origin[a] for a in range(3)]
        probes.append((v, p["value"]))
    info = open_dense(r, e, dims, probes, why)
    if info is None:
        return "exact"
    if info.get("index_origin") != origin:
        why.append(f"index_origin {info.get('index_origin')} != {origin}")
    if info["channels"] != 1:
        why.append(f"channels {info['channels']} != 1")
    units = (info.get("metadata") or {}).get("space units")
    if units != "Å":
        why.append(f"space units {units!r} != 'Å'")
    check_stats(info, e["stats"], why)
    check_probes(info, probes, why)
    m = e["world_from_voxel"]
    # volscope voxel v is storage (column, row, section) s with s[a] = v[axes[a]].
    check_affine(info, lambda v: mat_apply(m, [v[axes[a]] for a in range(3)]), why)
    return "exact"


# ---------------------------------------------------------------- VTK


def check_vtk(r, e, why):
    arrays = e["arrays"]
    point = [a for a in arrays if a["association"] == "point"]
    arr = point[0] if point else arrays[0]
    pdims = e["dims"]["dims"]
    cell = arr["association"] == "cell"
    dims = [max(n - 1, 1) if cell else n for n in pdims]
    shift = [0.5 if cell and n > 1 else 0.0 for n in pdims]
    probes = []
    for p in e.get("probes") or []:
        probes.append((p["ijk"], p["value"]))
    info = open_dense(r, e, dims, probes, why)
    if info is None:
        return "exact"
    comps = arr["components"]
    if info["channels"] != comps:
        why.append(f"channels {info['channels']} != {comps}")
        return "exact"
    f64 = arr["vtk_type"] == "double"
    rel = F32_REL if f64 else 0.0
    check_stats(info, arr["stats"], why, rel)
    check_probes(info, probes, why, rel)
    m = e["world_from_voxel"]
    check_affine(info, lambda v: mat_apply(m, [v[a] + shift[a] for a in range(3)]), why)
    if "index_origin" in info:
        ext = e["dims"]["extent"]
        if info["index_origin"] != [ext[0], ext[2], ext[4]]:
            why.append(f"index_origin {info['index_origin']} != {[ext[0], ext[2], ext[4]]}")
    return "within f32 rounding of float64" if f64 else "exact"


# ---------------------------------------------------------------- HDF5


def check_hdf5(r, e, why):
    ds = e["datasets"]
    big = [d for d in ds if len(d["shape"]) >= 3]
    pick = max(big, key=lambda d: math.prod(d["shape"])) if big else None
    if pick is None:
        why.append("no dataset of 3 or more dimensions in the manifest")
        return "exact"
    dims = list(reversed(pick["shape"]))[:3]
    probes = [(p["ijk"], p["value"]) for p in pick.get("probes", [])]
    info = open_dense(r, e, dims, probes, why)
    if info is None:
        return "exact"
    rel = F32_REL if pick["dtype"] in ("float64", "int32", "int64", "uint32", "uint64") else 0.0
    check_stats(info, pick["stats"], why, rel)
    check_probes(info, probes, why, rel)
    if info.get("dataset") != pick["path"]:
        why.append(f"dataset {info.get('dataset')!r} != {pick['path']!r}")
    return "exact"


# ---------------------------------------------------------------- Zarr

UNIT_SYMBOLS = {"nanometer": "nm", "micrometer": "µm", "millimeter": "mm", "angstrom": "Å", "meter": "m"}


def zarr_axes(e, n):
    """Axis names of an n-D entry, slowest first."""
    names = (e.get("dims") or {}).get("axes")
    if names:
        return names
    raw = e.get("multiscales_raw") or {}
    if raw.get("coordinateSystems"):
        return [a["name"] for a in raw["coordinateSystems"][-1]["axes"]][-n:]
    return ["t", "c", "z", "y", "x"][-n:]


def check_zarr(r, e, why):
    shape = e["dims"]["shape"]
    n = len(shape)
    names = zarr_axes(e, n) if e["format"] == "OME-Zarr" else ["t", "c", "z", "y", "x"][-n:] if n > 3 else ["z", "y", "x"][-n:]
    size = dict(zip(names, shape))
    dims = [size.get(a, 1) for a in ("x", "y", "z")]
    comps = size.get("c", 1)
    pos = {a: i for i, a in enumerate(names)}

    def vox(ai):
        return [ai[pos[a]] if a in pos else 0 for a in ("x", "y", "z")]

    probes = {}
    for p in e.get("probes") or []:
        ai = p["array_index"]
        if "t" in pos and ai[pos["t"]] != 0:
            continue
        v = tuple(vox(ai))
        c = ai[pos["c"]] if "c" in pos else 0
        probes.setdefault(v, {})[c] = p["value"]
    plist = [(list(v), [cs.get(c) for c in range(max(cs) + 1)]) for v, cs in probes.items()]
    info = open_dense(r, e, dims, [(v, w) for v, w in plist], why)
    if info is None:
        return "exact"
    if info["channels"] != comps:
        why.append(f"channels {info['channels']} != {comps}")
        return "exact"
    f64 = e["dtype"] in ("float64", "int32", "int64", "uint32", "uint64", ">f8", "<f8")
    rel = F32_REL if f64 else 0.0
    check_probes(info, plist, why, rel)
    check_stats(info, e["stats"], why, rel)
    if e["format"] != "OME-Zarr":
        return "within f32 rounding of float64" if f64 else "exact"
    levels = [x.get("shape") for x in (info.get("levels") or [])]
    if levels != e["dims"]["levels"]:
        why.append(f"levels {levels} != {e['dims']['levels']}")
    m = e.get("world_from_voxel")
    raw = e.get("multiscales_raw") or {}
    spatial = [a for a in names if a in ("x", "y", "z")]
    if m:
        rows = m["axes_rows"]
        mat = m["matrix"]

        def want_world(v):
            idx = [v[("x", "y", "z").index(a)] for a in rows]
            idx += [0] * (3 - len(idx))
            phys = mat_apply(mat, idx)
            return [phys[rows.index(a)] if a in rows else 0.0 for a in ("x", "y", "z")]

        check_affine(info, want_world, why)
    elif raw.get("coordinateSystems"):
        seq = raw["datasets"][0]["coordinateTransformations"][0]["transformations"]
        sc = next(t["scale"] for t in seq if t["type"] == "scale")
        tr = next((t["translation"] for t in seq if t["type"] == "translation"), [0] * len(sc))
        aff = raw["coordinateTransformations"][0]["affine"]

        def want_world(v):
            idx = [v[("x", "y", "z").index(a)] for a in spatial]
            phys = [sc[i] * idx[i] + tr[i] for i in range(len(idx))]
            world = [sum(aff[r][c] * phys[c] for c in range(3)) + aff[r][3] for r in range(3)]
            return [world[spatial.index(a)] for a in ("x", "y", "z")]

        check_affine(info, want_world, why)
    axes = raw.get("axes") or []
    units = {a.get("unit") for a in axes if a.get("type") == "space" and a.get("unit")}
    if len(units) == 1:
        u = units.pop()
        got = (info.get("metadata") or {}).get("space units")
        if got not in (u, UNIT_SYMBOLS.get(u)):
            why.append(f"space units {got!r} != {u!r}")
    return "within f32 rounding of float64" if f64 else "exact"


CHECKERS = {
    "Zarr (plain array, not OME)": check_zarr,
    "OME-Zarr": check_zarr,
    "OpenVDB": "sparse",
    "NanoVDB": "sparse",
    "MRC/CCP4": check_mrc,
    "VTK ImageData (.vti)": check_vtk,
    "VTK legacy STRUCTURED_POINTS (.vtk)": check_vtk,
    "HDF5": check_hdf5,
}


def check_entry(run, binary, root, e):
    """("PASS"|"FAIL", why) for one real-formats entry."""
    import os

    r = Run(run, binary, os.path.join(root, e["file"]))
    why = []
    fmt = e["format"]
    checker = CHECKERS.get(fmt)
    if checker is None:
        info, bad = r.info([])
        return "FAIL", bad or f"no checker for the format {fmt!r}"
    if checker == "sparse":
        used = check_sparse(r, e, why)
    else:
        used = checker(r, e, why)
    if why:
        return "FAIL", "wrong: " + "; ".join(why[:4]) + (f" (+{len(why) - 4})" if len(why) > 4 else "")
    return "PASS", used
