"""Shared pieces of the peer benchmarks: the volume, the camera and the
transfer function exactly as `volscope perf` uses them, and the error
measure against volscope's f64 reference images (written by `volscope perf`
into its --out folder)."""

import argparse
import json
import math
import pathlib
import time

import numpy as np


def load_raw(path, n):
    """A turbulence_NxNxN_u8.raw file from `volscope perf --save-volumes`,
    as an array indexed [k, j, i] (x fastest on disk)."""
    data = np.fromfile(path, dtype=np.uint8)
    if data.size != n * n * n:
        raise SystemExit(f"{path}: expected {n**3} bytes, found {data.size}")
    return data.reshape(n, n, n)


def camera(n, azimuth=30.0, elevation=20.0, distance=3.0, fov=40.0):
    """volscope's default camera for an n³ box centred on the origin:
    the eye `distance` bounding-sphere radii from the centre, +y up."""
    radius = math.sqrt(3.0) * n / 2.0
    az, el = math.radians(azimuth), math.radians(elevation)
    d = (math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az))
    eye = tuple(c * distance * radius for c in d)
    return {"eye": eye, "up": (0.0, 1.0, 0.0), "fov": fov, "radius": radius}


def load_tf(path):
    """A transfer function JSON written by `volscope render --save-tf`."""
    return json.loads(pathlib.Path(path).read_text())


def reference(perf_dir, n, tf_name, size):
    """volscope's f64 reference image of the same scene (premultiplied
    linear RGBA, row 0 at the top), or None when `volscope perf` did not
    write one."""
    p = pathlib.Path(perf_dir) / f"turbulence{n}-{tf_name}-{size}.ref.json"
    if not p.exists():
        return None
    return np.array(json.loads(p.read_text()), dtype=np.float64).reshape(size, size, 4)


def error(rgb, ref):
    """RMSE and max error in 8-bit steps of linear RGB against the
    reference, the same measures as `volscope perf` (RGB only: peers keep
    no comparable alpha)."""
    d = rgb.astype(np.float64) - ref[:, :, :3]
    return float(np.sqrt(np.mean(d * d))), float(np.max(np.abs(d)) * 255.0)


def perf_rows(perf_dir):
    """The rows of volscope's perf.json in that folder."""
    return json.loads((pathlib.Path(perf_dir) / "perf.json").read_text())["rows"]


def args():
    """The command line both peers take: PERF_DIR VOLUME_RAW N [--size]
    [--frames]."""
    ap = argparse.ArgumentParser()
    ap.add_argument("perf_dir")
    ap.add_argument("raw")
    ap.add_argument("n", type=int)
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--frames", type=int, default=10)
    return ap.parse_args()


def median_ms(draw, frames):
    """The median wall time of `frames` calls of `draw` (which must wait for
    the frame to finish), in ms."""
    times = []
    for _ in range(frames):
        t = time.perf_counter()
        draw()
        times.append((time.perf_counter() - t) * 1e3)
    times.sort()
    return times[len(times) // 2]
