#!/usr/bin/python3
"""Writes the small OpenVDB fixtures in this folder and expected.json beside them.

The real-file corpus has only float grids (and empty or points grids), so these cover the
rest: bool, vec3s (also saved as half floats), a float grid whose active bounding box holds
inactive tiles and every kind of stored inactive leaf value, the same saved as half floats,
a frustum transform, a root-level tile too large to resample, and a grid that is an
instance of another (shares its tree). OpenVDB's Python module
(Debian's python3-openvdb) writes those; it cannot write double, int32 or mask grids, nor
choose zip compression, so make_vdb_fixtures.cpp (built here with g++ against Debian's
libopenvdb-dev) writes those four.

expected.json holds what OpenVDB itself reports when it reads each file back: the Python
module for the files it writes, the C++ program for the files that program writes.

    apt-get install python3-openvdb libopenvdb-dev g++
    /usr/bin/python3 make_vdb_fixtures.py
"""
import json
import math
import os
import subprocess
import sys

import pyopenvdb as vdb

HERE = os.path.dirname(os.path.abspath(__file__))


def write(name, grid):
    vdb.write(os.path.join(HERE, name), grids=[grid])


def make_bool():
    g = vdb.BoolGrid(False)
    g.name = "flags"
    acc = g.getAccessor()
    for i in range(12):
        for j in range(6):
            for k in range(5):
                if (i + j + k) % 4 == 0:
                    acc.setValueOn((i, j, k), (i * j) % 3 == 0)  # active, either value
                elif (i + k) % 5 == 0:
                    acc.setValueOff((i, j, k), True)  # inactive, not the background
    g.fill((16, 0, 0), (23, 7, 7), True, True)  # an active tile
    write("bool.vdb", g)
    return "bool.vdb", [(3, 2, 1), (5, 0, 0), (0, 1, 4), (20, 4, 4), (14, 3, 3)]


def make_vec3s(half):
    g = vdb.Vec3SGrid((0.5, -1.0, 2.0))
    g.name = "velocity"
    g.gridClass = vdb.GridClass.STAGGERED
    g.saveFloatAsHalf = half
    g.transform = vdb.createLinearTransform(0.2)
    acc = g.getAccessor()
    for i in range(13):
        for j in range(8):
            for k in range(0, 7):
                if (i * i + j * j + k) % 3 != 1:
                    acc.setValueOn((i, j, k), (i * 0.3, j * -0.7, k * 0.1 + 0.05))
                elif k == 3:
                    acc.setValueOff((i, j, k), (9.0, 8.0, 7.0))
    name = "vec3s_half.vdb" if half else "vec3s.vdb"
    write(name, g)
    return name, [(0, 0, 0), (1, 0, 3), (8, 5, 6), (4, 2, 3), (20, 20, 20)]


def make_float_inactive(half):
    """One leaf per kind of stored inactive values (the per-node metadata byte)."""
    bg = 0.5
    g = vdb.FloatGrid(bg)
    g.name = "density"
    g.gridClass = vdb.GridClass.FOG_VOLUME
    g.saveFloatAsHalf = half
    g.transform = vdb.createLinearTransform(
        [[0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 0.75, 0], [-1.0, 2.0, 3.5, 1]])
    acc = g.getAccessor()
    inactive = {
        0: lambda n: bg,                                    # background only
        1: lambda n: -bg,                                   # minus background
        2: lambda n: 7.25,                                  # one other value
        3: lambda n: bg if n % 2 else 2.5,                  # background and one other
        4: lambda n: 2.5 if n % 2 else -3.75,               # two other values
        5: lambda n: 10.0 + n * 0.125,                      # many values
        6: lambda n: bg if n % 3 else -bg,                  # +/- background
    }
    for leaf, value_of in inactive.items():
        x0 = 8 * leaf
        n = 0
        for i in range(8):
            for j in range(8):
                for k in range(8):
                    ijk = (x0 + i, j, k)
                    if (i + j + k) % 3 == 0:
                        acc.setValueOn(ijk, 0.01 * (i + 8 * j + 64 * k) + leaf)
                    elif leaf != 0:
                        acc.setValueOff(ijk, value_of(n))
                        n += 1
    g.fill((0, 8, 0), (7, 15, 7), 3.0, False)    # an inactive tile inside the bbox
    g.fill((8, 8, 0), (15, 15, 7), 1.5, True)    # an active tile
    acc.setValueOn((55, 23, 15), -2.0)           # widens the bbox over both tiles
    name = "float_inactive_half.vdb" if half else "float_inactive.vdb"
    write(name, g)
    probes = [(0, 0, 0), (1, 0, 0), (9, 0, 0), (17, 1, 0), (25, 1, 0), (26, 1, 0), (33, 1, 0),
              (34, 1, 0), (41, 1, 0), (42, 1, 0), (49, 1, 0), (50, 0, 0), (3, 12, 4),
              (12, 12, 4), (30, 20, 10), (55, 23, 15)]
    return name, probes


def make_frustum():
    g = vdb.FloatGrid(0.0)
    g.name = "frustum"
    g.transform = vdb.createFrustumTransform((0, 0, 0), (15, 15, 15), 0.5, 2.0, 0.1)
    g.fill((2, 2, 2), (9, 9, 9), 1.0, True)
    write("frustum.vdb", g)
    return "frustum.vdb", [(2, 2, 2), (5, 5, 5)]


def make_root_tile():
    g = vdb.FloatGrid(0.0)
    g.name = "huge"
    g.fill((0, 0, 0), (4095, 4095, 4095), 1.0, True)  # one root tile of 4096³ voxels
    write("root_tile.vdb", g)
    return "root_tile.vdb", [(0, 0, 0), (4095, 0, 17)]


def make_instance():
    """Two grids sharing one tree: OpenVDB writes the second as an instance of the first."""
    a = vdb.FloatGrid(-1.0)
    a.name = "original"
    acc = a.getAccessor()
    for i in range(6):
        for j in range(5):
            acc.setValueOn((i, j, 2 * i - j), i - 0.5 * j)
    b = a.copy()  # shares the tree
    b.name = "instance"
    b.transform = vdb.createLinearTransform(2.0)
    vdb.write(os.path.join(HERE, "instance.vdb"), grids=[a, b])
    return "instance.vdb", [(1, 1, 1), (3, 2, 4)]


def describe(name, probes):
    """What OpenVDB reports for every grid of `name`, read back from the file."""
    return [describe_grid(g, probes) for g in vdb.readAll(os.path.join(HERE, name))[0]]


def describe_grid(grid, probes):
    """What OpenVDB reports for one grid."""
    vec = grid.valueTypeName.startswith("vec3")

    def scalar(v):
        if vec:
            return math.sqrt(sum(c * c for c in v))
        return float(v)

    n, lo, hi, total = 0, math.inf, -math.inf, 0.0
    for item in grid.iterOnValues():
        v, count = scalar(item["value"]), item["count"]
        lo, hi, total, n = min(lo, v), max(hi, v), total + v * count, n + count
    bbox = grid.evalActiveVoxelBoundingBox()
    xf = grid.transform
    acc = grid.getConstAccessor()

    def plain(v):
        if isinstance(v, tuple):
            return [float(c) for c in v]
        return v if isinstance(v, bool) else float(v)

    world = None
    if xf.isLinear:
        t = xf.indexToWorld((0, 0, 0))
        cols = [[a - b for a, b in zip(xf.indexToWorld(e), t)]
                for e in ((1, 0, 0), (0, 1, 0), (0, 0, 1))]
        world = [[cols[0][r], cols[1][r], cols[2][r], t[r]] for r in range(3)] + [[0, 0, 0, 1]]
    stats = {"min": lo, "max": hi, "mean": total / n} if n else {}
    return {
        "name": grid.name,
        "type": "Tree_%s_%s" % (grid.valueTypeName, "_".join(map(str, grid.nodeLog2Dims()[1:]))),
        "value_type": grid.valueTypeName,
        "class": grid.gridClass,
        "saved_as_half": bool(grid.saveFloatAsHalf),
        "background": plain(grid.background),
        "active_voxel_count": grid.activeVoxelCount(),
        "active_bbox": [list(bbox[0]), list(bbox[1])] if n else None,
        "map_type": xf.typeName,
        "is_linear": bool(xf.isLinear),
        "voxel_size": list(xf.voxelSize()),
        "world_from_voxel": world,
        "stats": {"magnitude": stats} if vec else stats,
        "probes": [{"ijk": list(p), "value": plain(acc.getValue(p)), "active": acc.isValueOn(p)}
                   for p in ([tuple(bbox[0]), tuple(bbox[1])] if n else []) + list(probes)],
    }


def cpp_fixtures():
    """Builds and runs make_vdb_fixtures.cpp in this folder; returns its expected entries."""
    exe = os.path.join(HERE, "make_vdb_fixtures.bin")
    cmd = ["g++", "-std=c++17", "-O1", "-o", exe, os.path.join(HERE, "make_vdb_fixtures.cpp"),
           "-lopenvdb", "-ltbb", "-lImath-3_1"]
    subprocess.run(cmd, check=True)
    try:
        out = subprocess.run([exe], cwd=HERE, check=True, capture_output=True, text=True).stdout
    finally:
        os.remove(exe)
    return json.loads(out)


def main():
    files = []
    for name, probes in [make_bool(), make_vec3s(False), make_vec3s(True),
                         make_float_inactive(False), make_float_inactive(True),
                         make_frustum(), make_root_tile(), make_instance()]:
        files.append({"file": name, "reader": "pyopenvdb %s" % ".".join(map(str, vdb.LIBRARY_VERSION)),
                      "grids": describe(name, probes)})
    files += cpp_fixtures()
    files.sort(key=lambda f: f["file"])
    with open(os.path.join(HERE, "expected.json"), "w") as f:
        json.dump({"note": "Reference values from OpenVDB reading these files back; "
                           "written by make_vdb_fixtures.py",
                   "files": files}, f, indent=1)
        f.write("\n")
    for f in files:
        size = os.path.getsize(os.path.join(HERE, f["file"]))
        print("%-26s %7d bytes  %s" % (f["file"], size, f["reader"]))
    sys.stdout.flush()
    # pyopenvdb 10 can abort while the interpreter shuts down; the work is done by now.
    os._exit(0)


if __name__ == "__main__":
    main()
