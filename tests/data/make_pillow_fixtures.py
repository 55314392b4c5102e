"""Write the DDS, PNG and EXR fixtures with Pillow and OpenEXR.

Every image holds the pattern value(i, j) = i + 10*j (+ 100*k for slice k),
i along x. Run with Pillow 13.0.0, OpenEXR 3.5.3 and numpy 2.4.6:

    python3 -m venv /tmp/pilenv
    /tmp/pilenv/bin/pip install pillow==13.0.0 OpenEXR==3.5.3 numpy==2.4.6
    /tmp/pilenv/bin/python tests/data/make_pillow_fixtures.py
"""
import os

import numpy as np
import OpenEXR
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
W, H, D = 8, 6, 3


def pattern(k=0):
    j, i = np.mgrid[0:H, 0:W]
    return i + 10 * j + 100 * k


# A 2D DDS is what Pillow writes; volscope reads it as one slice.
Image.fromarray(pattern().astype(np.uint8), "L").save(os.path.join(HERE, "pillow_l8.dds"))
rgba = np.stack([pattern(), pattern() + 1, pattern() + 2, np.full((H, W), 255)], -1).astype(np.uint8)
Image.fromarray(rgba, "RGBA").save(os.path.join(HERE, "pillow_rgba8.dds"))

# A numbered PNG stack: 8-bit grey slices 0..2 (value = pattern + 40·k to stay in u8).
for k in range(D):
    img = (pattern() + 40 * k).astype(np.uint8)
    Image.fromarray(img, "L").save(os.path.join(HERE, "pillow_stack", f"slice_{k}.png"))
# One 16-bit grey PNG.
Image.fromarray((pattern() * 100).astype(np.uint16)).save(os.path.join(HERE, "pillow_u16.png"))

# EXR: one float32 grey (Y) image and one half RGB image.
y = (pattern() + 0.5).astype(np.float32)
OpenEXR.File({"type": OpenEXR.scanlineimage}, {"Y": y}).write(os.path.join(HERE, "openexr_f32_y.exr"))
rgb = np.stack([pattern(), pattern() + 1, pattern() + 2], -1).astype(np.float16)
OpenEXR.File({"type": OpenEXR.scanlineimage}, {"RGB": rgb}).write(os.path.join(HERE, "openexr_f16_rgb.exr"))
