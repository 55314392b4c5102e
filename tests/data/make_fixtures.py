"""Write the third-party test fixtures under tests/data/.

Every volume holds a known pattern so that tests can check values against the
formula, not against volscope's own output:

    value(i, j, k) = i + 10*j + 100*k      (i along x, fastest in memory)

with per-fixture offsets noted below. Run from the repository root:

    python3 -m venv /tmp/fixenv
    /tmp/fixenv/bin/pip install pynrrd==1.1.3 SimpleITK==2.5.8 nibabel==5.5.0 numpy==2.4.6
    /tmp/fixenv/bin/python tests/data/make_fixtures.py
"""

import os
import struct

import nibabel as nib
import nrrd
import numpy as np
import SimpleITK as sitk

OUT = os.path.dirname(os.path.abspath(__file__))
W, H, D = 5, 4, 3


def pattern(dtype, offset=0):
    """Array indexed [i, j, k] (x, y, z) holding i + 10j + 100k + offset."""
    i, j, k = np.meshgrid(np.arange(W), np.arange(H), np.arange(D), indexing="ij")
    return (i + 10 * j + 100 * k + offset).astype(dtype)


def out(name):
    return os.path.join(OUT, name)


def nrrd_fixtures():
    lps = {
        "space": "left-posterior-superior",
        "space directions": np.diag([0.5, 1.5, 2.5]),
        "space origin": np.array([10.0, 20.0, 30.0]),
        "kinds": ["domain", "domain", "domain"],
    }
    # uint8, raw, little endian, space directions + origin.
    nrrd.write(out("nrrd_u8_raw.nrrd"), pattern(np.uint8),
               dict(lps, encoding="raw"), index_order="F")
    # int16 big endian, gzip, value - 100.
    nrrd.write(out("nrrd_i16_gzip.nrrd"), pattern(">i2", -100),
               dict(lps, encoding="gzip"), index_order="F")
    # float32, detached header (.nhdr + .raw), plain spacings, value + 0.5.
    nrrd.write(out("nrrd_f32_detached.nhdr"), pattern(np.float32, 0.5),
               {"encoding": "raw", "spacings": [2.0, 3.0, 4.0]},
               detached_header=True, index_order="F")
    # uint16, ascii encoding.
    nrrd.write(out("nrrd_u16_ascii.nrrd"), pattern(np.uint16, 1000),
               {"encoding": "ascii"}, index_order="F")
    # float64, gzip: loaded as f32.
    nrrd.write(out("nrrd_f64_gzip.nrrd"), pattern(np.float64, 0.25),
               {"encoding": "gzip"}, index_order="F")
    # 3-channel uint8 colour, first axis = channels: value + 10*c... kept
    # below 256: channel c holds pattern + c.
    rgb = np.stack([pattern(np.uint8, c) for c in range(3)], axis=0)
    nrrd.write(out("nrrd_rgb_u8.nrrd"), rgb,
               {"encoding": "gzip", "kinds": ["RGB-color", "domain", "domain", "domain"]},
               index_order="F")
    # 3 axes, no kinds and no space fields, fastest axis of 3: an RGB image
    # of 5x4 pixels (as VTK reads it), channel c of pixel (i, j) = i + 10j + 100c.
    img = np.stack([pattern(np.uint8)[:, :, 0] + 100 * c for c in range(3)], axis=0)
    nrrd.write(out("nrrd_rgb_image_u8.nrrd"), img.astype(np.uint8),
               {"encoding": "raw"}, index_order="F")


def metaimage_fixtures():
    def image(arr, vector=False):
        # SimpleITK wants [z, y, x] (plus channel last for vector images).
        a = np.transpose(arr, (2, 1, 0, 3) if vector else (2, 1, 0))
        img = sitk.GetImageFromArray(np.ascontiguousarray(a), isVector=vector)
        img.SetSpacing((0.5, 1.5, 2.5))
        img.SetOrigin((-1.0, 2.0, -3.0))
        return img

    # int16 .mha, uncompressed, value - 100.
    sitk.WriteImage(image(pattern(np.int16, -100)), out("mha_i16.mha"), useCompression=False)
    # uint16 .mha, zlib-compressed, value + 1000.
    sitk.WriteImage(image(pattern(np.uint16, 1000)), out("mha_u16_zlib.mha"), useCompression=True)
    # float32 .mhd + .raw (detached data file), value + 0.5.
    sitk.WriteImage(image(pattern(np.float32, 0.5)), out("mhd_f32.mhd"), useCompression=False)
    # 3-channel uint8 vector image: channel c holds value + c.
    rgb = np.stack([pattern(np.uint8, c) for c in range(3)], axis=-1)
    sitk.WriteImage(image(rgb, vector=True), out("mha_rgb_u8.mha"), useCompression=False)


def nifti_fixtures():
    aff = np.array([[1.5, 0, 0, -5.0], [0, 2.0, 0, 6.0], [0, 0, 2.5, 7.0], [0, 0, 0, 1]])
    # NIfTI-1 int16 with scl_slope 0.5, scl_inter -10: physical value =
    # 0.5 * (i + 10j + 100k) - 10. nibabel recomputes scaling on save, so the
    # two fields are patched in place (offsets 112 and 116, little endian).
    img = nib.Nifti1Image(pattern(np.int16), aff)
    img.header.set_data_dtype(np.int16)
    nib.save(img, out("nifti1_i16_slope.nii"))
    with open(out("nifti1_i16_slope.nii"), "r+b") as f:
        f.seek(112)
        f.write(struct.pack("<ff", 0.5, -10.0))
    # NIfTI-2 uint8, uncompressed.
    img2 = nib.Nifti2Image(pattern(np.uint8), aff)
    img2.header.set_data_dtype(np.uint8)
    nib.save(img2, out("nifti2_u8.nii"))
    # 4D float32, gzip: volume t holds value + 1000*t, 3 volumes.
    vols = np.stack([pattern(np.float32, 1000 * t) for t in range(3)], axis=-1)
    img4 = nib.Nifti1Image(vols, aff)
    img4.header.set_data_dtype(np.float32)
    nib.save(img4, out("nifti1_f32_4d.nii.gz"))


if __name__ == "__main__":
    nrrd_fixtures()
    metaimage_fixtures()
    nifti_fixtures()
