"""Writes the OpenVDB sources of the NanoVDB fixtures into the folder given as argv[1].

Run by make_nanovdb_fixtures.sh with Debian's /usr/bin/python3 and python3-openvdb.
Each grid is small (at most 48 voxels a side in its active bounding box) and is
built to reach one part of the NanoVDB tree: leaf voxels both active and
inactive, active and inactive tiles in lower nodes, an inactive tile in an
upper node, an inactive tile in the root, a non-zero background, level-set and
fog classes, rotated and non-uniform transforms, a vector grid, a bool grid
(which a dense reader must refuse) and an empty grid.
"""

import math
import sys

import pyopenvdb as vdb

out = sys.argv[1]


def tiles():
    """Leaf, lower-tile and upper-tile values inside a 32^3 active box."""
    g = vdb.FloatGrid(0.5)
    g.name = "tiles"
    g.gridClass = vdb.GridClass.FOG_VOLUME
    acc = g.getAccessor()
    for z in range(120, 128):
        for y in range(120, 128):
            for x in range(120, 128):
                v = (x - 120) + 8 * (y - 120) + 64 * (z - 120) + 0.25
                if (x + y + z) % 3 == 0:
                    acc.setValueOn((x, y, z), v)
                else:
                    acc.setValueOff((x, y, z), -v)
    g.fill((112, 112, 112), (119, 119, 119), 4.0, True)  # active tile, lower node
    g.fill((120, 112, 112), (127, 119, 119), 6.0, False)  # inactive tile, lower node
    g.fill((128, 0, 0), (255, 127, 127), 3.0, False)  # inactive tile, upper node
    acc = g.getAccessor()
    acc.setValueOn((143, 143, 143), 9.0)
    acc.setValueOn((140, 113, 141), -2.5)
    g.transform = vdb.createLinearTransform(0.25)
    return g


def root_tile():
    """An inactive root tile and background regions inside a 12^3 active box."""
    g = vdb.FloatGrid(-1.0)
    g.name = "roottile"
    acc = g.getAccessor()
    acc.setValueOn((4090, 4090, 4090), 1.0)
    acc.setValueOn((4101, 4101, 4101), 2.0)
    acc.setValueOn((4091, 4099, 4093), 1.5)
    g.fill((4096, 0, 0), (8191, 4095, 4095), 5.0, False)  # inactive tile, root node
    g.transform = vdb.createLinearTransform(
        [[0.5, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 2.0, 0], [-3.0, 4.0, 0.125, 1]]
    )
    return g


def level_set():
    g = vdb.createLevelSetSphere(8.0, (0.25, -0.5, 1.0), 0.5, 3.0)
    g.name = "ls"
    return g


def fog():
    g = vdb.FloatGrid(0.0)
    g.name = "fog"
    g.gridClass = vdb.GridClass.FOG_VOLUME
    acc = g.getAccessor()
    for z in range(-10, 11):
        for y in range(-10, 11):
            for x in range(-10, 11):
                r = math.sqrt(x * x + y * y + z * z)
                if r <= 10.0:
                    acc.setValueOn((x, y, z), math.cos(r * 0.15) * (1.0 + 0.01 * x))
    g.transform = vdb.createLinearTransform(0.1)
    return g


def density_rotated():
    g = vdb.FloatGrid(0.0)
    g.name = "density"
    g.gridClass = vdb.GridClass.FOG_VOLUME
    acc = g.getAccessor()
    for z in range(-6, 10):
        for y in range(-3, 9):
            for x in range(0, 20):
                if (x * 7 + y * 3 + z) % 5 != 0:
                    acc.setValueOn((x, y, z), 0.01 * (x + 1) * (y + 4) - 0.003 * z)
    c, s, k = math.cos(math.radians(30)), math.sin(math.radians(30)), 0.25
    g.transform = vdb.createLinearTransform(
        [[k * c, k * s, 0, 0], [-k * s, k * c, 0, 0], [0, 0, k, 0], [1.0, 2.0, 3.0, 1]]
    )
    return g


def velocity():
    g = vdb.Vec3SGrid((0.5, -0.5, 1.0))
    g.name = "velocity"
    g.gridClass = vdb.GridClass.STAGGERED
    acc = g.getAccessor()
    for z in range(0, 16):
        for y in range(0, 16):
            for x in range(0, 16):
                if x in (0, 15) or y in (0, 15) or z in (0, 15):
                    acc.setValueOn((x, y, z), (x * 0.1, -y * 0.2, z * 0.3 + 1.0))
    g.transform = vdb.createLinearTransform(
        [[0.5, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 2.0, 0], [0, 0, 0, 1]]
    )
    return g


def mask():
    g = vdb.BoolGrid(False)
    g.name = "mask"
    acc = g.getAccessor()
    for i in range(8):
        acc.setValueOn((i, i, i), True)
    return g


def empty():
    g = vdb.FloatGrid(2.0)
    g.name = "empty"
    return g


vdb.write(f"{out}/tiles.vdb", [tiles(), root_tile()])
vdb.write(f"{out}/sphere.vdb", [level_set(), fog()])
vdb.write(f"{out}/mixed_a.vdb", [velocity(), density_rotated()])
vdb.write(f"{out}/mixed_b.vdb", [mask(), empty()])
