#!/usr/bin/env python3
"""Write the Analyze 7.5 and NIfTI-1/NIfTI-2 .hdr/.img pairs of tests/data/pairs.

    python3 make_pair_fixtures.py      (needs nibabel and numpy)

Each pair is small (a few KB) and written by nibabel, whose reading of it
(shape, dtype, affine, probe values) goes to expected.json beside it; the
tests compare volscope with that, not with itself.
"""

import json
import os

import nibabel as nib
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def data(shape, dtype):
    n = int(np.prod(shape))
    a = (np.arange(n, dtype=np.float64) * 7 % 251).reshape(shape, order="F")
    return a.astype(dtype)


def cases():
    aff = np.array([[0.0, -2.0, 0.0, 30.0], [1.5, 0.0, 0.0, -12.0], [0.0, 0.0, 3.0, 4.5], [0, 0, 0, 1]])
    yield "analyze_i16", nib.AnalyzeImage(data((6, 5, 4), np.int16), None), "analyze_i16.hdr"
    img = nib.AnalyzeImage(data((7, 4, 3), np.uint8), None)
    img.header.set_zooms((0.5, 2.0, 1.25))
    yield "analyze_u8_zooms", img, "analyze_u8_zooms.hdr"
    img = nib.AnalyzeImage(data((5, 4, 3), np.float32), None, nib.AnalyzeHeader(endianness=">"))
    yield "analyze_f32_be", img, "analyze_f32_be.hdr"
    yield "nifti1_pair_f32", nib.Nifti1Pair(data((6, 5, 4), np.float32), aff), "nifti1_pair_f32.hdr"
    yield "nifti2_pair_i16", nib.Nifti2Pair(data((4, 6, 5), np.int16), aff), "nifti2_pair_i16.hdr"
    yield "nifti1_pair_gz", nib.Nifti1Pair(data((5, 5, 5), np.uint16), aff), "nifti1_pair_gz.hdr.gz"


def main():
    out = {}
    for name, img, fname in cases():
        path = os.path.join(HERE, fname)
        nib.save(img, path)
        # The class that wrote it reads it (nib.load would take an Analyze
        # header as SPM's, which places it the same when no origin is set).
        back = type(img).load(path)
        arr = np.asarray(back.dataobj)
        shape = arr.shape
        probes = []
        for ijk in [(0, 0, 0), tuple(s - 1 for s in shape), (1, 2, 1), (shape[0] - 1, 0, shape[2] - 1)]:
            probes.append({"ijk": list(ijk), "value": float(arr[ijk])})
        out[name] = {
            "header": fname,
            "image": fname.replace(".hdr", ".img"),
            "class": type(back).__name__,
            "shape": list(shape),
            "dtype": str(back.get_data_dtype()),
            "affine": back.affine.tolist(),
            "axcodes": list(nib.aff2axcodes(back.affine)),
            "probes": probes,
            "min": float(arr.min()),
            "max": float(arr.max()),
            "mean": float(arr.mean()),
        }
    with open(os.path.join(HERE, "expected.json"), "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
