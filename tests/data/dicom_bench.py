#!/usr/bin/env python3
"""Time `volscope info` on a folder of many small DICOM slices.

    python3 tests/data/dicom_bench.py [COUNT] [DIR]

Writes COUNT (default 1000) 64x64 int16 CT slices of one series with
pydicom into DIR (default /tmp/volscope-dicom-bench), in shuffled order
under random names, then runs target/release/volscope info on the folder
three times and prints the best wall time. Needs pydicom and numpy.
"""

import os
import random
import subprocess
import sys
import time

import numpy as np
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.uid import CTImageStorage, ExplicitVRLittleEndian

count = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
out = sys.argv[2] if len(sys.argv) > 2 else "/tmp/volscope-dicom-bench"
root = "1.2.826.0.1.3680043.10.1436.99"
os.makedirs(out, exist_ok=True)
for f in os.listdir(out):
    os.remove(os.path.join(out, f))
rng = random.Random(7)
order = list(range(count))
rng.shuffle(order)
y, x = np.mgrid[0:64, 0:64]
for n, p in enumerate(order):
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = CTImageStorage
    meta.MediaStorageSOPInstanceUID = f"{root}.{p + 1}"
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = Dataset()
    ds.file_meta = meta
    ds.SOPClassUID = CTImageStorage
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.Modality = "CT"
    ds.SeriesInstanceUID = root
    ds.InstanceNumber = p + 1
    ds.ImagePositionPatient = [0.0, 0.0, 1.25 * p]
    ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
    ds.PixelSpacing = [0.5, 0.5]
    ds.RescaleIntercept = -1024
    ds.RescaleSlope = 1
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    ds.Rows = ds.Columns = 64
    ds.BitsAllocated = ds.BitsStored = 16
    ds.HighBit = 15
    ds.PixelRepresentation = 1
    ds.PixelData = ((x + y + p) % 2000).astype("<i2").tobytes()
    ds.save_as(os.path.join(out, "%08x" % rng.getrandbits(32)), enforce_file_format=True)

exe = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "target", "release", "volscope")
best = None
for _ in range(3):
    t = time.perf_counter()
    r = subprocess.run([exe, "info", out], capture_output=True, text=True)
    dt = time.perf_counter() - t
    if r.returncode != 0:
        sys.exit(r.stderr)
    best = dt if best is None else min(best, dt)
print(r.stdout.splitlines()[1])
print(f"{count} files: best of 3 `volscope info` = {best * 1000:.0f} ms")
