# Writes the multi-page TIFF fixtures stack_*.tif used by src/formats/stack tests.
# Run from the repository root:  pip install tifffile numpy; python3 tests/data/stack_make_fixtures.py
import numpy as np
import tifffile

k, j, i = np.meshgrid(np.arange(5), np.arange(6), np.arange(8), indexing="ij")  # pages, rows, columns
u16 = (i + 10 * j + 100 * k).astype(np.uint16)
tifffile.imwrite("tests/data/stack_u16_8x6x5.tif", u16)

f32 = (i + 10 * j + 100 * k).astype(np.float32) * 0.5 - 7.25
tifffile.imwrite(
    "tests/data/stack_f32_8x6x5_imagej.tif",
    f32,
    imagej=True,
    resolution=(1 / 0.25, 1 / 0.5),
    metadata={"spacing": 2.0, "unit": "um", "axes": "ZYX"},
)

k, j, i, c = np.meshgrid(np.arange(2), np.arange(3), np.arange(4), np.arange(3), indexing="ij")
rgb = ((i + 4 * j + 12 * k) * 3 + c).astype(np.uint8)
tifffile.imwrite("tests/data/stack_rgb8_4x3x2_deflate.tif", rgb, photometric="rgb", compression="zlib")
