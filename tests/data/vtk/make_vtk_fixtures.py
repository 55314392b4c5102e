"""Write the small VTK image-data fixtures and the values VTK itself reads back.

Run with the `vtk` package from PyPI (tested with VTK 9.7.2):

    python3 -m venv /tmp/vtkvenv && /tmp/vtkvenv/bin/pip install vtk
    /tmp/vtkvenv/bin/python tests/data/vtk/make_vtk_fixtures.py

The real-file corpus has no raw appended data with a UInt64 header and
several zlib blocks, no big-endian or ASCII .vti, no legacy COLOR_SCALARS in
binary, and no legacy cell data or lookup table; these fixtures cover those.
`expected.json` holds what vtkXMLImageDataReader and vtkStructuredPointsReader
report for each file (geometry, every array's type name and every value), so
a reader is checked against VTK, not against itself.
"""

import json
import math
import os

import vtk

HERE = os.path.dirname(os.path.abspath(__file__))


def path(name):
    return os.path.join(HERE, name)


def image(extent, origin, spacing, direction=None):
    im = vtk.vtkImageData()
    im.SetExtent(*extent)
    im.SetOrigin(*origin)
    im.SetSpacing(*spacing)
    if direction is not None:
        im.SetDirectionMatrix(*direction)
    return im


def array(cls, name, comps, values):
    a = cls()
    a.SetName(name)
    a.SetNumberOfComponents(comps)
    a.SetNumberOfTuples(len(values) // comps)
    for i, v in enumerate(values):
        a.SetValue(i, v)
    return a


def vti_raw_appended_u64_zlib():
    """Raw appended, UInt64 headers, zlib in 64-byte blocks, rotated, offset extent."""
    im = image((2, 7, -1, 3, 0, 4), (1.5, -2.0, 0.25), (0.5, 0.25, 2.0),
               (0, -1, 0, 1, 0, 0, 0, 0, 1))
    n = im.GetNumberOfPoints()
    c = im.GetNumberOfCells()
    uv = []
    for i in range(n):
        uv += [(i * 437) % 65536, 65535 - i * 11]
    pd = im.GetPointData()
    pd.SetScalars(array(vtk.vtkUnsignedShortArray, "uv", 2, uv))
    pd.AddArray(array(vtk.vtkSignedCharArray, "s8", 1, [(i * 7) % 256 - 128 for i in range(n)]))
    cd = im.GetCellData()
    cd.AddArray(array(vtk.vtkTypeInt64Array, "big", 1, [i * 10_000_000_000 - 7 for i in range(c)]))
    cd.AddArray(array(vtk.vtkDoubleArray, "wave", 1, [math.sin(i * 0.37) * 1e3 for i in range(c)]))
    cd.AddArray(array(vtk.vtkTypeUInt32Array, "u32", 1, [4_000_000_000 - i * 3 for i in range(c)]))
    w = vtk.vtkXMLImageDataWriter()
    w.SetInputData(im)
    w.SetFileName(path("vti_appended_raw_u16x2_zlib_u64.vti"))
    w.SetDataModeToAppended()
    w.EncodeAppendedDataOff()
    w.SetHeaderTypeToUInt64()
    w.SetCompressorTypeToZLib()
    w.SetBlockSize(64)
    w.Write()


def vti_inline_base64_big_endian():
    """Inline base64, no compression, big-endian, UInt32 headers."""
    im = image((0, 3, 0, 2, 0, 1), (0.0, 0.0, -1.0), (1.0, 2.0, 3.0))
    n = im.GetNumberOfPoints()
    pd = im.GetPointData()
    vel = []
    for i in range(n):
        vel += [i * 0.5, -i * 0.25, 1.0 / (i + 1)]
    pd.SetVectors(array(vtk.vtkFloatArray, "vel", 3, vel))
    pd.AddArray(array(vtk.vtkIntArray, "label", 1, [i * 100003 - 1_000_000 for i in range(n)]))
    pd.AddArray(array(vtk.vtkShortArray, "i16", 1, [i * 1000 - 12000 for i in range(n)]))
    c = im.GetNumberOfCells()
    im.GetCellData().AddArray(array(vtk.vtkTypeUInt64Array, "u64", 1, [2**63 + i * 2**40 + i for i in range(c)]))
    w = vtk.vtkXMLImageDataWriter()
    w.SetInputData(im)
    w.SetFileName(path("vti_inline_base64_be.vti"))
    w.SetDataModeToBinary()
    w.SetCompressorTypeToNone()
    w.SetByteOrderToBigEndian()
    w.SetHeaderTypeToUInt32()
    w.Write()


def vti_ascii():
    """format="ascii" arrays, point and cell, 2-D image."""
    im = image((0, 4, 0, 3, 0, 0), (10.0, 20.0, 30.0), (0.1, 0.2, 1.0))
    n = im.GetNumberOfPoints()
    c = im.GetNumberOfCells()
    im.GetPointData().SetScalars(array(vtk.vtkUnsignedCharArray, "gray", 1, [(i * 13) % 256 for i in range(n)]))
    im.GetCellData().SetScalars(array(vtk.vtkDoubleArray, "area", 1, [i * 0.125 - 0.5 for i in range(c)]))
    w = vtk.vtkXMLImageDataWriter()
    w.SetInputData(im)
    w.SetFileName(path("vti_ascii.vti"))
    w.SetDataModeToAscii()
    w.Write()


def legacy_binary_color4():
    """BINARY legacy file: COLOR_SCALARS 4, VECTORS with metadata, FIELD, cell scalars."""
    im = image((0, 3, 0, 2, 0, 1), (-5.0, 2.5, 0.0), (0.5, 0.5, 1.5))
    n = im.GetNumberOfPoints()
    c = im.GetNumberOfCells()
    rgba = []
    for i in range(n):
        rgba += [(i * 10) % 256, 255 - i * 5, (i * 37) % 256, 200]
    pd = im.GetPointData()
    pd.SetScalars(array(vtk.vtkUnsignedCharArray, "rgba", 4, rgba))
    vel = array(vtk.vtkFloatArray, "vel", 3, [(i % 7) * 0.5 - 1 for i in range(3 * n)])
    vel.SetComponentName(0, "vx")
    vel.SetComponentName(1, "vy")
    vel.SetComponentName(2, "vz")
    pd.SetVectors(vel)
    pd.AddArray(array(vtk.vtkUnsignedShortArray, "extra", 1, [i * 1111 for i in range(n)]))
    im.GetCellData().SetScalars(array(vtk.vtkDoubleArray, "cellv", 1, [i / 3.0 for i in range(c)]))
    w = vtk.vtkStructuredPointsWriter()
    w.SetInputData(im)
    w.SetFileName(path("legacy_binary_color4.vtk"))
    w.SetFileTypeToBinary()
    w.Write()


LEGACY_ASCII = """# vtk DataFile Version 3.0
cell scalars with a lookup table
ASCII
DATASET STRUCTURED_POINTS
DIMENSIONS 4 3 2
SPACING 0.5 1 2
ORIGIN -1 0 3
CELL_DATA 6
SCALARS cellvals float 1
LOOKUP_TABLE ramp
0.0 0.2 0.4
0.6 0.8 1.0
LOOKUP_TABLE ramp 4
0 0 0 1
0.25 0.5 0.75 1
1 0.5 0 0.5
1 1 1 1
POINT_DATA 24
SCALARS pts int
LOOKUP_TABLE default
0 1 2 3 4 5 6 7 8 9 10 11
-12 -13 -14 -15 -16 -17 -18 -19 -20 -21 -22 -23
TEXTURE_COORDINATES tc 2 double
0 0 0.5 0 1 0 1.5 0 0 0.5 0.5 0.5 1 0.5 1.5 0.5 0 1 0.5 1 1 1 1.5 1
0 0 0.5 0 1 0 1.5 0 0 0.5 0.5 0.5 1 0.5 1.5 0.5 0 1 0.5 1 1 1 1.5 1
"""


def legacy_ascii_cell_lut():
    with open(path("legacy_ascii_cell_lut.vtk"), "w") as f:
        f.write(LEGACY_ASCII)


def values(a):
    return [a.GetValue(i) for i in range(a.GetNumberOfTuples() * a.GetNumberOfComponents())]


def describe(im, arrays_of):
    out = {
        "dims": list(im.GetDimensions()),
        "extent": list(im.GetExtent()),
        "origin": list(im.GetOrigin()),
        "spacing": list(im.GetSpacing()),
        "direction": [[im.GetDirectionMatrix().GetElement(r, c) for c in range(3)] for r in range(3)],
        "arrays": [],
    }
    for assoc, data in (("point", im.GetPointData()), ("cell", im.GetCellData())):
        for k in range(data.GetNumberOfArrays()):
            a = data.GetArray(k)
            entry = {
                "name": a.GetName(),
                "association": assoc,
                "vtk_type": a.GetDataTypeAsString(),
                "components": a.GetNumberOfComponents(),
                "tuples": a.GetNumberOfTuples(),
                "values": values(a),
            }
            lut = a.GetLookupTable()
            if lut is not None:
                entry["lookup_table"] = [list(lut.GetTableValue(i)) for i in range(lut.GetNumberOfTableValues())]
            out["arrays"].append(entry)
    return out


def read_xml(name):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(path(name))
    r.Update()
    return describe(r.GetOutput(), None)


def read_legacy(name):
    r = vtk.vtkStructuredPointsReader()
    r.SetFileName(path(name))
    r.ReadAllScalarsOn()
    r.ReadAllVectorsOn()
    r.ReadAllColorScalarsOn()
    r.ReadAllTCoordsOn()
    r.ReadAllFieldsOn()
    r.Update()
    d = describe(r.GetOutput(), None)
    d["header"] = r.GetHeader()
    d["version"] = "%d.%d" % (r.GetFileMajorVersion(), r.GetFileMinorVersion())
    return d


def main():
    vti_raw_appended_u64_zlib()
    vti_inline_base64_big_endian()
    vti_ascii()
    legacy_binary_color4()
    legacy_ascii_cell_lut()
    expected = {
        "reader": "VTK %s" % vtk.vtkVersion.GetVTKVersion(),
        "files": {
            "vti_appended_raw_u16x2_zlib_u64.vti": read_xml("vti_appended_raw_u16x2_zlib_u64.vti"),
            "vti_inline_base64_be.vti": read_xml("vti_inline_base64_be.vti"),
            "vti_ascii.vti": read_xml("vti_ascii.vti"),
            "legacy_binary_color4.vtk": read_legacy("legacy_binary_color4.vtk"),
            "legacy_ascii_cell_lut.vtk": read_legacy("legacy_ascii_cell_lut.vtk"),
        },
    }
    with open(path("expected.json"), "w") as f:
        json.dump(expected, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
