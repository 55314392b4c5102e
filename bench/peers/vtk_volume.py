"""VTK's GPU ray-cast mapper (vtkGPUVolumeRayCastMapper, composite blend)
on the volume, camera and transfer function of `volscope perf`, offscreen.

For each row of volscope's perf.json with the given volume size, VTK renders
with its sample distance set to volscope's slice spacing for that row (so
both take the same number of samples per ray), at the same image size. VTK
stops rays at opacity 0.99 on its own, so its fair partner is volscope's
compute path with termination 0.99.

TF semantics: volscope's extinction τ per voxel becomes VTK's opacity
1 − e^(−τ) at a unit distance of one voxel; VTK corrects it for its sample
distance as 1 − (1 − α)^(Δ/1), which is volscope's 1 − e^(−τΔ). VTK
interpolates α rather than τ between control points, a second-order
difference for the small τ of the presets.

Usage: python3 vtk_volume.py PERF_DIR VOLUME_RAW N [--size 1024] [--frames 10]
Prints one JSON object per line.
"""

import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402

# Only the modules this needs (not `import vtk`, which loads all 370
# libraries), so the script also runs from a trimmed copy of the wheel.
from vtkmodules import vtkCommonCore, vtkCommonDataModel, vtkRenderingCore  # noqa: E402
from vtkmodules import vtkRenderingVolume  # noqa: E402,F401
from vtkmodules import vtkRenderingOpenGL2, vtkRenderingVolumeOpenGL2  # noqa: E402,F401
from vtkmodules.util import numpy_support  # noqa: E402


class _Vtk:
    """The few names used below, from the modules above."""

    vtkImageData = vtkCommonDataModel.vtkImageData
    vtkColorTransferFunction = vtkRenderingCore.vtkColorTransferFunction
    vtkPiecewiseFunction = vtkCommonDataModel.vtkPiecewiseFunction
    vtkVolumeProperty = vtkRenderingCore.vtkVolumeProperty
    vtkGPUVolumeRayCastMapper = vtkRenderingVolume.vtkGPUVolumeRayCastMapper
    vtkVolume = vtkRenderingCore.vtkVolume
    vtkRenderer = vtkRenderingCore.vtkRenderer
    vtkRenderWindow = vtkRenderingCore.vtkRenderWindow
    vtkWindowToImageFilter = vtkRenderingCore.vtkWindowToImageFilter
    vtkVersion = vtkCommonCore.vtkVersion
    VTK_UNSIGNED_CHAR = vtkCommonCore.VTK_UNSIGNED_CHAR


vtk = _Vtk


def build(vol, tf, n):
    img = vtk.vtkImageData()
    img.SetDimensions(n, n, n)
    img.SetSpacing(1.0, 1.0, 1.0)
    # volscope's voxel centres sit at i + 0.5 − n/2; VTK's at origin + i.
    o = -(n - 1) / 2.0
    img.SetOrigin(o, o, o)
    arr = numpy_support.numpy_to_vtk(vol.ravel(order="C"), deep=True, array_type=vtk.VTK_UNSIGNED_CHAR)
    img.GetPointData().SetScalars(arr)

    lo, hi = tf["domain"]
    to_scalar = lambda x: (lo + x * (hi - lo)) * 255.0  # noqa: E731
    colour = vtk.vtkColorTransferFunction()
    for p in tf["colour"]:
        colour.AddRGBPoint(to_scalar(p["x"]), *p["rgb"])
    opacity = vtk.vtkPiecewiseFunction()
    for p in tf["opacity"]:
        opacity.AddPoint(to_scalar(p["x"]), 1.0 - math.exp(-p["tau"]))
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(1.0)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    mapper = vtk.vtkGPUVolumeRayCastMapper()
    mapper.SetInputData(img)
    mapper.SetBlendModeToComposite()
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetUseJittering(0)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    return volume, mapper


def window(volume, n, size):
    ren = vtk.vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(volume)
    rw = vtk.vtkRenderWindow()
    rw.SetOffScreenRendering(1)
    rw.AddRenderer(ren)
    rw.SetSize(size, size)
    cam = ren.GetActiveCamera()
    c = common.camera(n)
    cam.SetPosition(*c["eye"])
    cam.SetFocalPoint(0, 0, 0)
    cam.SetViewUp(*c["up"])
    cam.SetViewAngle(c["fov"])
    ren.ResetCameraClippingRange()
    return rw


def grab(rw, size):
    f = vtk.vtkWindowToImageFilter()
    f.SetInput(rw)
    f.SetInputBufferTypeToRGB()
    f.ReadFrontBufferOff()
    f.Update()
    a = numpy_support.vtk_to_numpy(f.GetOutput().GetPointData().GetScalars())
    # VTK's rows start at the bottom.
    return a.reshape(size, size, 3)[::-1].astype(np.float64) / 255.0


def main():
    a = common.args()
    vol = common.load_raw(a.raw, a.n)
    tf = common.load_tf(os.path.join(a.perf_dir, "tf.json"))
    meta = json.load(open(os.path.join(a.perf_dir, "perf.json")))
    err_size = meta["error_size"]
    ref = common.reference(a.perf_dir, a.n, meta["tf"], err_size) if err_size else None
    volume, mapper = build(vol, tf, a.n)
    rw = window(volume, a.n, a.size)
    rw_small = window(volume, a.n, err_size) if ref is not None else None
    info = None
    seen = set()
    for row in meta["rows"]:
        if row["dims"] != a.n or row["path"] != "compute" or row["classify"] != "post" or row["termination"] >= 1:
            continue
        if row["slices"] in seen:
            continue
        seen.add(row["slices"])
        mapper.SetSampleDistance(row["delta"])
        rw.Render()
        rw.WaitForCompletion()
        if info is None:
            info = rw.ReportCapabilities().splitlines()
            info = [l.strip() for l in info if "renderer" in l.lower() or "vendor" in l.lower()][:2]
        def draw():
            volume.Modified()
            rw.Render()
            rw.WaitForCompletion()

        ms = common.median_ms(draw, a.frames)
        rmse = max_lsb = float("nan")
        if rw_small is not None:
            rw_small.Render()
            rw_small.WaitForCompletion()
            rmse, max_lsb = common.error(grab(rw_small, err_size), ref)
        print(json.dumps({
            "peer": "vtk " + vtk.vtkVersion.GetVTKVersion(),
            "gl": info, "dims": a.n, "size": a.size, "slices_equiv": row["slices"],
            "sample_distance": row["delta"], "ms": ms, "timing": "wall (Render + WaitForCompletion)",
            "volscope_ms": row["ms"], "ratio": ms / row["ms"], "rmse": rmse, "max_lsb": max_lsb,
            "volscope_rmse": row["rmse"], "volscope_max_lsb": row["max_lsb"],
        }), flush=True)


if __name__ == "__main__":
    main()
