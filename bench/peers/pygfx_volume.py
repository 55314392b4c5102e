"""pygfx's ray-cast volume rendering (wgpu-py) on the volume and camera of
`volscope perf`, offscreen.

pygfx has no emission-absorption compositing, only MIP, MinIP and
isosurface ray casting, so this measures its MIP (VolumeMipMaterial) as the
peer for throughput: its shader steps 0.8 voxels along each ray for volumes
of 256³ and more (relative_step_size = clamp(sqrt(n)/20, 0.1, 0.8)), which is
volscope's spacing at 2·n slices for the default camera, so the partner row
is volscope's compute path at the slice count whose spacing is closest to
0.8. Error against volscope's reference cannot be measured: the TF
semantics differ (maximum vs emission-absorption).

canvas.draw() includes reading the image back; the time of drawing an empty
scene the same way is measured and subtracted, and both are printed.

Usage: python3 pygfx_volume.py PERF_DIR VOLUME_RAW N [--size 1024] [--frames 10]
"""

import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402

import numpy as np  # noqa: E402
import pygfx as gfx  # noqa: E402
from rendercanvas.offscreen import RenderCanvas  # noqa: E402


def timed_draw(canvas, frames):
    canvas.draw()
    return common.median_ms(canvas.draw, frames)


def main():
    a = common.args()
    n = a.n
    vol = common.load_raw(a.raw, n).astype(np.float32) / 255.0
    canvas = RenderCanvas(size=(a.size, a.size), pixel_ratio=1)
    renderer = gfx.WgpuRenderer(canvas)
    scene = gfx.Scene()
    empty = gfx.Scene()
    c = common.camera(n)
    camera = gfx.PerspectiveCamera(c["fov"], 1.0)
    camera.local.position = c["eye"]
    camera.look_at((0, 0, 0))
    tex = gfx.Texture(vol, dim=3)
    volume = gfx.Volume(gfx.Geometry(grid=tex), gfx.VolumeMipMaterial(clim=(0, 1), map=gfx.cm.inferno))
    volume.local.position = (-(n - 1) / 2.0,) * 3
    scene.add(volume)

    current = {"scene": empty}
    canvas.request_draw(lambda: renderer.render(current["scene"], camera))
    base = timed_draw(canvas, a.frames)
    current["scene"] = scene
    full = timed_draw(canvas, a.frames)
    img = np.asarray(canvas.draw())
    lit = int((img[:, :, :3].max(axis=2) > 0).sum())

    step = min(max(math.sqrt(n) / 20.0, 0.1), 0.8)
    rows = [r for r in common.perf_rows(a.perf_dir)
            if r["dims"] == n and r["path"] == "compute" and r["classify"] == "post" and r["termination"] >= 1]
    partner = min(rows, key=lambda r: abs(r["delta"] - step)) if rows else None
    adapter = renderer.device.adapter_info if hasattr(renderer.device, "adapter_info") else {}
    out = {
        "peer": "pygfx " + gfx.__version__ + " MIP", "adapter": {k: adapter.get(k) for k in ("device", "backend_type", "adapter_type")} if adapter else None,
        "dims": n, "size": a.size, "step_voxels": step, "ms_with_readback": full, "ms_empty_scene": base,
        "ms": max(full - base, 1e-3), "lit_pixels": lit,
    }
    if partner:
        out.update({"volscope_slices": partner["slices"], "volscope_delta": partner["delta"],
                    "volscope_ms": partner["ms"], "ratio": out["ms"] / partner["ms"]})
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
