#!/usr/bin/env python3
"""Write the small DICOM fixtures under tests/data/ that tests/dicom.rs reads.

Needs pydicom (3.x), numpy and Pillow (for the JPEG file):
    pip install pydicom numpy pillow
Run from anywhere; it writes next to itself. The output is deterministic
except for pydicom's implementation version tag, so the committed files only
change when this script does.

What it writes:
- dicom_series/: one CT series of 8 slices, 16x16 int16, RescaleIntercept
  -1024, at z = 0, 2.5, ... 20 with the slice at z = 12.5 left out. File names
  are random and InstanceNumbers are shuffled, so that only
  ImagePositionPatient gives the order. Stored value of slice at position
  index p (0..8) at (x, y) is 1000 + 100 p + x + 16 y.
- dicom_series_b/: a second series (MR, 3 slices 8x8 uint16) for the
  several-series cases.
- dicom_mixed/: two files of one series with different sizes.
- dicom_enhanced.dcm: an enhanced CT multi-frame file, 4 frames 8x8, frames
  stored from the top down (z = 9, 6, 3, 0) with per-frame positions.
- dicom_deflate.dcm: one 8x8 slice in deflated explicit VR little endian.
- dicom_jpeg.dcm: one 16x16 8-bit slice, JPEG baseline.
- dicom_j2k.dcm: a JPEG 2000 file whose fragment is not a real codestream:
  enough to test the "not supported" error.
"""

import io
import os
import random

import numpy as np
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.encaps import encapsulate
from pydicom.uid import (
    CTImageStorage,
    DeflatedExplicitVRLittleEndian,
    EnhancedCTImageStorage,
    ExplicitVRLittleEndian,
    JPEG2000Lossless,
    JPEGBaseline8Bit,
    MRImageStorage,
    SecondaryCaptureImageStorage,
)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = "1.2.826.0.1.3680043.10.1436"  # a test UID root


def base(sop_class, uid, ts):
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = sop_class
    meta.MediaStorageSOPInstanceUID = uid
    meta.TransferSyntaxUID = ts
    meta.ImplementationClassUID = ROOT + ".0"
    ds = Dataset()
    ds.file_meta = meta
    ds.SOPClassUID = sop_class
    ds.SOPInstanceUID = uid
    ds.PatientName = "Test^Patient"
    ds.PatientID = "TEST-0001"
    ds.PatientBirthDate = "19700101"
    ds.StudyInstanceUID = ROOT + ".1"
    return ds


def mono(ds, rows, cols, bits, signed):
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    ds.Rows = rows
    ds.Columns = cols
    ds.BitsAllocated = bits
    ds.BitsStored = bits
    ds.HighBit = bits - 1
    ds.PixelRepresentation = 1 if signed else 0


def slice_ds(series_uid, n, z, rows, cols, modality, sop, pixels, signed, bits=16):
    uid = f"{series_uid}.{n}"
    ds = base(sop, uid, ExplicitVRLittleEndian)
    ds.Modality = modality
    ds.SeriesInstanceUID = series_uid
    ds.SeriesDescription = f"test {modality} series"
    ds.InstanceNumber = n
    ds.ImagePositionPatient = [-10.0, -20.0, z]
    ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
    ds.PixelSpacing = [0.75, 0.5]  # rows (y), columns (x)
    ds.SliceThickness = 2.5
    mono(ds, rows, cols, bits, signed)
    ds.PixelData = pixels.tobytes()
    return ds


def clean(d):
    os.makedirs(d, exist_ok=True)
    for f in os.listdir(d):
        os.remove(os.path.join(d, f))


def series():
    rng = random.Random(1436)
    d = os.path.join(HERE, "dicom_series")
    clean(d)
    uid = ROOT + ".2"
    positions = [p for p in range(9) if p != 5]
    instances = list(range(1, len(positions) + 1))
    rng.shuffle(instances)
    for p, inst in zip(positions, instances):
        y, x = np.mgrid[0:16, 0:16]
        px = (1000 + 100 * p + x + 16 * y).astype("<i2")
        ds = slice_ds(uid, inst, 2.5 * p, 16, 16, "CT", CTImageStorage, px, True)
        ds.RescaleIntercept = -1024
        ds.RescaleSlope = 1
        ds.RescaleType = "HU"
        ds.WindowCenter = 40
        ds.WindowWidth = 400
        name = "%08x.dcm" % rng.getrandbits(32)
        ds.save_as(os.path.join(d, name), enforce_file_format=True)


def series_b():
    d = os.path.join(HERE, "dicom_series_b")
    clean(d)
    uid = ROOT + ".3"
    for p in range(3):
        px = np.full((8, 8), 10 * (p + 1), dtype="<u2")
        ds = slice_ds(uid, p + 1, 4.0 * p, 8, 8, "MR", MRImageStorage, px, False)
        ds.save_as(os.path.join(d, f"mr{p}.dcm"), enforce_file_format=True)


def mixed():
    d = os.path.join(HERE, "dicom_mixed")
    clean(d)
    uid = ROOT + ".4"
    for p, n in enumerate([16, 8]):
        px = np.zeros((n, n), dtype="<i2")
        ds = slice_ds(uid, p + 1, 2.0 * p, n, n, "CT", CTImageStorage, px, True)
        ds.save_as(os.path.join(d, f"slice{p}.dcm"), enforce_file_format=True)


def enhanced():
    uid = ROOT + ".5.1"
    ds = base(EnhancedCTImageStorage, uid, ExplicitVRLittleEndian)
    ds.Modality = "CT"
    ds.SeriesInstanceUID = ROOT + ".5"
    ds.SeriesDescription = "enhanced test"
    mono(ds, 8, 8, 16, True)
    ds.NumberOfFrames = 4
    shared = Dataset()
    pm = Dataset()
    pm.PixelSpacing = [0.8, 0.6]
    pm.SliceThickness = 3
    shared.PixelMeasuresSequence = [pm]
    po = Dataset()
    po.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
    shared.PlaneOrientationSequence = [po]
    voi = Dataset()
    voi.WindowCenter = 50
    voi.WindowWidth = 350
    shared.FrameVOILUTSequence = [voi]
    ds.SharedFunctionalGroupsSequence = [shared]
    frames = []
    per = []
    for i in range(4):
        f = Dataset()
        pp = Dataset()
        pp.ImagePositionPatient = [5.0, 6.0, 9.0 - 3.0 * i]
        f.PlanePositionSequence = [pp]
        pv = Dataset()
        pv.RescaleSlope = 1
        pv.RescaleIntercept = -1024
        pv.RescaleType = "HU"
        f.PixelValueTransformationSequence = [pv]
        per.append(f)
        frames.append(np.full((8, 8), 1000 + 10 * i, dtype="<i2"))
    ds.PerFrameFunctionalGroupsSequence = per
    ds.PixelData = np.stack(frames).tobytes()
    ds.save_as(os.path.join(HERE, "dicom_enhanced.dcm"), enforce_file_format=True)


def deflate():
    uid = ROOT + ".6.1"
    y, x = np.mgrid[0:8, 0:8]
    px = (x * 8 + y).astype("<i2")
    ds = slice_ds(ROOT + ".6", 1, 0.0, 8, 8, "CT", CTImageStorage, px, True)
    ds.SOPInstanceUID = uid
    ds.file_meta.MediaStorageSOPInstanceUID = uid
    ds.file_meta.TransferSyntaxUID = DeflatedExplicitVRLittleEndian
    ds.save_as(os.path.join(HERE, "dicom_deflate.dcm"), enforce_file_format=True)


def jpeg():
    from PIL import Image

    uid = ROOT + ".7.1"
    ds = base(SecondaryCaptureImageStorage, uid, JPEGBaseline8Bit)
    ds.Modality = "OT"
    ds.SeriesInstanceUID = ROOT + ".7"
    mono(ds, 16, 16, 8, False)
    # Flat 8x8 blocks survive baseline JPEG almost exactly.
    img = np.zeros((16, 16), dtype=np.uint8)
    img[:8, :8], img[:8, 8:], img[8:, :8], img[8:, 8:] = 16, 96, 160, 240
    buf = io.BytesIO()
    Image.fromarray(img, mode="L").save(buf, format="JPEG", quality=95)
    ds.PixelData = encapsulate([buf.getvalue()])
    ds["PixelData"].VR = "OB"
    ds.save_as(os.path.join(HERE, "dicom_jpeg.dcm"), enforce_file_format=True)


def j2k():
    uid = ROOT + ".8.1"
    ds = base(CTImageStorage, uid, JPEG2000Lossless)
    ds.Modality = "CT"
    ds.SeriesInstanceUID = ROOT + ".8"
    mono(ds, 8, 8, 16, True)
    ds.PixelData = encapsulate([b"\xff\x4f\xff\x51" + bytes(12)])
    ds["PixelData"].VR = "OB"
    ds.save_as(os.path.join(HERE, "dicom_j2k.dcm"), enforce_file_format=True)


if __name__ == "__main__":
    series()
    series_b()
    mixed()
    enhanced()
    deflate()
    jpeg()
    j2k()
