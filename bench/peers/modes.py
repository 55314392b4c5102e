"""The render modes against peers at equal mode, camera, image and sampling:
volscope's compute path, VTK's GPU ray caster (vtkGPUVolumeRayCastMapper in
MAXIMUM_INTENSITY and ISOSURFACE blend modes) and pygfx (VolumeMipMaterial),
each timed at SIZE² and measured against volscope's f64 reference of the
same mode (`volscope render --reference`) at ERR² in linear RGB.

The volume is volscope's baked turbulence (`volscope bake turbulence`) as
raw u8; the camera is volscope's default (azimuth 30°, elevation 20°, 3
bounding radii, 40° field of view). MIP shows the maximum through a grey
ramp over [0, 1], opaque; the iso-surface is the 0.5 crossing, coloured
ivory and lit by a headlight with ambient 0.2, diffuse 0.7, specular 0.3,
shininess 32 (VTK's shading has the same terms; its specular power and
light follow the same camera). All peers step the same distance along each
ray where they let it be set (VTK: SetSampleDistance; pygfx fixes its own).

Usage: python3 modes.py OUT [--n 128] [--size 512] [--err 96] [--frames 5]
Environment: VOLSCOPE (the binary). Writes OUT/modes.jsonl and prints a
markdown table.
"""

import argparse
import json
import math
import os
import pathlib
import re
import subprocess
import sys
import time

import numpy as np
from PIL import Image

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402

BIN = os.environ.get("VOLSCOPE", "target/release/volscope")
IVORY = (0.9, 0.86, 0.78)


def srgb_to_linear(a):
    a = a.astype(np.float64) / 255.0
    return np.where(a <= 0.04045, a / 12.92, ((a + 0.055) / 1.055) ** 2.4)


def volscope(raw, mode, size, out, frames=0, reference=False, spacing=0.5):
    args = [BIN, "render", str(raw), "-o", str(out), "--size", f"{size}x{size}", "--mode", mode,
            "--tf", "grey", "--range", "0,1", "--path", "compute", "--spacing", str(spacing)]
    if mode == "iso":
        args += ["--iso", "0.5"]
    if reference:
        args.append("--reference")
    if frames:
        args += ["--frames", str(frames)]
    r = subprocess.run(args, capture_output=True, text=True, check=True)
    m = re.search(r"GPU timestamps ([0-9.]+) ms median", r.stdout) or re.search(r"wall ([0-9.]+) ms/frame median", r.stdout)
    return float(m.group(1)) if m else None


def linear_png(path):
    return srgb_to_linear(np.asarray(Image.open(path).convert("RGB")))


def err(rgb, ref):
    """RMSE and max error (8-bit steps) over the pixels whose 3×3
    neighbourhood the reference covers: rays that graze the box's edges
    (one renderer has a sample there, the other none) are left out, for
    every renderer alike."""
    covered = ref.max(axis=2) > 0
    inner = covered.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            inner &= np.roll(np.roll(covered, dy, axis=0), dx, axis=1)
    d = (rgb - ref)[inner]
    return float(np.sqrt(np.mean(d * d))), float(np.max(np.abs(d)) * 255.0)


def vtk_rows(vol, n, mode, size, err_size, spacing, frames, ref):
    import vtk_volume as vv
    from vtkmodules import vtkCommonDataModel, vtkRenderingCore

    tf = {"domain": [0.0, 1.0], "colour": [{"x": 0.0, "rgb": [0, 0, 0]}, {"x": 1.0, "rgb": [1, 1, 1]}],
          "opacity": [{"x": 0.0, "tau": 40.0}, {"x": 1.0, "tau": 40.0}]}
    volume, mapper = vv.build(vol, tf, n)
    prop = volume.GetProperty()
    if mode == "mip":
        mapper.SetBlendModeToMaximumIntensity()
        op = vtkCommonDataModel.vtkPiecewiseFunction()
        op.AddPoint(0.0, 1.0)
        op.AddPoint(255.0, 1.0)
        prop.SetScalarOpacity(op)
    else:
        mapper.SetBlendModeToIsoSurface()
        prop.GetIsoSurfaceValues().SetValue(0, 0.5 * 255.0)
        col = vtkRenderingCore.vtkColorTransferFunction()
        col.AddRGBPoint(0.0, *IVORY)
        col.AddRGBPoint(255.0, *IVORY)
        prop.SetColor(col)
        op = vtkCommonDataModel.vtkPiecewiseFunction()
        op.AddPoint(0.0, 1.0)
        op.AddPoint(255.0, 1.0)
        prop.SetScalarOpacity(op)
        prop.ShadeOn()
        prop.SetAmbient(0.2)
        prop.SetDiffuse(0.7)
        prop.SetSpecular(0.3)
        prop.SetSpecularPower(32.0)
    mapper.SetSampleDistance(spacing)
    rw = vv.window(volume, n, size)
    rw.Render()

    def draw():
        volume.Modified()
        rw.Render()
        rw.WaitForCompletion()

    ms = common.median_ms(draw, frames)
    small = vv.window(volume, n, err_size)
    small.Render()
    small.WaitForCompletion()
    rmse, mx = err(vv.grab(small, err_size), ref)
    return {"peer": "vtk " + vv.vtk.vtkVersion.GetVTKVersion(), "ms": ms, "rmse": rmse, "max_lsb": mx}


def pygfx_rows(vol, n, size, err_size, frames, ref):
    import pygfx as gfx
    from rendercanvas.offscreen import RenderCanvas

    def make(sz):
        canvas = RenderCanvas(size=(sz, sz), pixel_ratio=1)
        renderer = gfx.WgpuRenderer(canvas)
        scene = gfx.Scene()
        c = common.camera(n)
        camera = gfx.PerspectiveCamera(c["fov"], 1.0)
        camera.local.position = c["eye"]
        camera.look_at((0, 0, 0))
        tex = gfx.Texture(vol.astype(np.float32) / 255.0, dim=3)
        # An opaque grey ramp (gfx.cm.gray fades alpha with the value).
        ramp = gfx.Texture(np.array([[0, 0, 0, 1], [1, 1, 1, 1]], np.float32), dim=1)
        v = gfx.Volume(gfx.Geometry(grid=tex), gfx.VolumeMipMaterial(clim=(0, 1), map=ramp))
        v.local.position = (-(n - 1) / 2.0,) * 3
        scene.add(v)
        canvas.request_draw(lambda: renderer.render(scene, camera))
        return canvas

    canvas = make(size)
    canvas.draw()
    ms = common.median_ms(canvas.draw, frames)
    small = make(err_size)
    img = np.asarray(small.draw())[:, :, :3]
    rmse, mx = err(srgb_to_linear(img), ref)
    return {"peer": "pygfx " + gfx.__version__, "ms": ms, "rmse": rmse, "max_lsb": mx,
            "note": "draw() includes the readback; its own step size; output read as sRGB"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--err", type=int, default=96)
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--spacing", type=float, default=0.5)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    raw = out / f"turbulence_{a.n}x{a.n}x{a.n}_u8.raw"
    subprocess.run([BIN, "bake", "turbulence", "--size", str(a.n), "-o", str(raw)], check=True, capture_output=True)
    vol = common.load_raw(raw, a.n)
    rows = []
    for mode in ["mip", "iso"]:
        t = time.perf_counter()
        volscope(raw, mode, a.err, out / f"ref-{mode}.png", reference=True)
        ref_s = time.perf_counter() - t
        ref = linear_png(out / f"ref-{mode}.png")
        ms = volscope(raw, mode, a.size, out / f"volscope-{mode}.png", frames=a.frames, spacing=a.spacing)
        volscope(raw, mode, a.err, out / f"volscope-{mode}-small.png", spacing=a.spacing)
        rmse, mx = err(linear_png(out / f"volscope-{mode}-small.png"), ref)
        rows.append({"mode": mode, "peer": "volscope", "ms": ms, "rmse": rmse, "max_lsb": mx, "reference_s": ref_s})
        for peer in ["vtk", "pygfx"]:
            if peer == "pygfx" and mode != "mip":
                continue
            try:
                r = (vtk_rows(vol, a.n, mode, a.size, a.err, a.spacing, a.frames, ref) if peer == "vtk"
                     else pygfx_rows(vol, a.n, a.size, a.err, a.frames, ref))
            except Exception as e:  # a peer that cannot run here is reported, not fatal
                r = {"peer": peer, "error": str(e)[:200]}
            r["mode"] = mode
            rows.append(r)
    with open(out / "modes.jsonl", "w") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    print(f"Volume turbulence {a.n}³ u8; timing at {a.size}², error at {a.err}² against volscope's f64 reference "
          f"of the same mode, in 8-bit steps of linear RGB (all images 8-bit).\n")
    print("| mode | renderer | ms | ratio to volscope | rmse | max LSB |")
    print("|---|---|---|---|---|---|")
    base = {r["mode"]: r["ms"] for r in rows if r["peer"] == "volscope"}
    for r in rows:
        if "error" in r:
            print(f"| {r['mode']} | {r['peer']} | failed: {r['error']} | | | |")
            continue
        ratio = r["ms"] / base[r["mode"]] if base.get(r["mode"]) else math.nan
        print(f"| {r['mode']} | {r['peer']} | {r['ms']:.2f} | {ratio:.2f} | {r['rmse']:.2e} | {r['max_lsb']:.1f} |")


if __name__ == "__main__":
    main()
