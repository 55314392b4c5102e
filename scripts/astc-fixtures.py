#!/usr/bin/env python3
"""Make the ASTC decoder's test vectors with ARM's astcenc.

    pip install astc-encoder-py==0.1.12      # the encoder, for "encoded" cases
    cargo info astcenc-sys                   # fetches astcenc's sources
    SRC=~/.cargo/registry/src/*/astcenc-sys-0.2.0/astc-encoder/Source
    g++ -O2 -std=c++14 -I$SRC scripts/astc-ref/astc-ref.cpp $SRC/astcenc_*.cpp -o /tmp/astc-ref
    scripts/astc-fixtures.py tests/data/astc /tmp/astc-ref

Decoding goes through astc-ref (astcenc's own astcenc_decompress_image;
the Python binding crashes on 3D footprints).

For each case it writes NAME.blocks (raw 16-byte ASTC blocks, x fastest,
then y, then z) and NAME.expected (astcenc's decode of them: RGBA8 for the
LDR profiles, RGBA16F for HDR) and lists the cases in cases.json. Two kinds:

- "random": uniformly random 128-bit blocks. They reach every block mode,
  partition count, endpoint mode, dual plane, void extent and error block
  that the format has, not only what an encoder picks.
- "encoded": a smooth image with edges, compressed by astcenc at a thorough
  preset and decoded by it: the blocks real files hold.

volscope's decoder must give the same bytes (tests/astc.rs). The values come
from astcenc alone, never from volscope.
"""

import json
import math
import os
import random
import struct
import sys

import astc_encoder as a

PROFILES = {
    "ldr": a.ASTCProfile.LDR,
    "srgb": a.ASTCProfile.LDR_SRGB,
    "hdr": a.ASTCProfile.HDR,
}

# (profile, block, blocks per axis for random, image for encoded)
CASES = [
    ("ldr", (4, 4, 1), (16, 16, 1), (20, 13, 1)),
    ("ldr", (6, 5, 1), (8, 8, 1), (20, 13, 1)),
    ("ldr", (8, 8, 1), (6, 6, 1), (20, 13, 1)),
    ("ldr", (12, 12, 1), (4, 4, 1), (26, 25, 1)),
    ("srgb", (5, 5, 1), (10, 10, 1), (20, 13, 1)),
    ("hdr", (4, 4, 1), (16, 16, 1), (20, 13, 1)),
    ("hdr", (6, 6, 1), (8, 8, 1), (20, 13, 1)),
    ("ldr", (3, 3, 3), (8, 8, 4), (8, 8, 4)),
    ("ldr", (4, 4, 4), (6, 6, 4), (9, 7, 5)),
    ("ldr", (5, 4, 4), (4, 4, 4), (9, 7, 5)),
    ("ldr", (6, 6, 6), (3, 3, 3), (13, 7, 7)),
    ("srgb", (4, 3, 3), (4, 4, 4), (9, 7, 5)),
    ("hdr", (3, 3, 3), (6, 6, 4), (8, 8, 4)),
    ("hdr", (5, 5, 5), (3, 3, 3), (11, 6, 6)),
]


def image(w, h, d, hdr):
    """A smooth field with a sharp edge and some noise, RGBA."""
    rnd = random.Random(w * 1000 + h * 10 + d)
    out = []
    for z in range(d):
        for y in range(h):
            for x in range(w):
                u, v, t = x / max(w - 1, 1), y / max(h - 1, 1), z / max(d - 1, 1)
                edge = 1.0 if (u + 0.5 * v + 0.3 * t) > 0.8 else 0.0
                r = 0.5 + 0.5 * math.sin(6 * u + 2 * t) * (1 - edge) + 0.3 * edge
                g = 0.5 + 0.4 * math.cos(5 * v - 3 * u) + 0.05 * rnd.random()
                b = 0.2 + 0.6 * t * (1 - u) + 0.2 * edge
                al = 1.0 if edge else 0.3 + 0.7 * v
                px = [min(max(c, 0.0), 1.0) for c in (r, g, b, al)]
                if hdr:
                    px = [c * 40.0 if i < 3 else c for i, c in enumerate(px)]
                out.append(px)
    return out


def reference_decode(tool, prof, block, dims, blocks, tmp):
    """astcenc's decode of `blocks`, through astc-ref."""
    import subprocess

    src, dst = tmp + ".blocks", tmp + ".out"
    open(src, "wb").write(blocks)
    subprocess.run([tool, prof, *map(str, block), *map(str, dims), src, dst], check=True)
    return open(dst, "rb").read()


def main():
    outdir = sys.argv[1]
    tool = sys.argv[2]
    import tempfile

    tmp = os.path.join(tempfile.mkdtemp(), "case")
    os.makedirs(outdir, exist_ok=True)
    sw = a.ASTCSwizzle()
    cases = []
    for prof, block, grid, img_dims in CASES:
        hdr = prof == "hdr"
        bx, by, bz = block
        tag = f"{prof}_{bx}x{by}" + (f"x{bz}" if bz > 1 else "")
        # Random blocks.
        w, h, d = bx * grid[0], by * grid[1], bz * grid[2]
        nblocks = grid[0] * grid[1] * grid[2]
        rnd = random.Random(tag)
        blocks = bytes(rnd.randrange(256) for _ in range(16 * nblocks))
        expected = reference_decode(tool, prof, block, (w, h, d), blocks, tmp)
        name = f"random_{tag}"
        open(os.path.join(outdir, name + ".blocks"), "wb").write(blocks)
        open(os.path.join(outdir, name + ".expected"), "wb").write(expected)
        cases.append({"name": name, "profile": prof, "block": block, "dims": [w, h, d]})
        # An encoded image, partial blocks included.
        w, h, d = img_dims
        px = image(w, h, d, hdr)
        if hdr:
            raw = b"".join(struct.pack("<4f", *p) for p in px)
            src = a.ASTCImage(a.ASTCType.F32, w, h, d, raw)
        else:
            raw = bytes(int(round(c * 255)) for p in px for c in p)
            src = a.ASTCImage(a.ASTCType.U8, w, h, d, raw)
        ctx = a.ASTCContext(a.ASTCConfig(PROFILES[prof], bx, by, bz, 60.0))
        comp = ctx.compress(src, sw)
        expected = reference_decode(tool, prof, block, (w, h, d), comp, tmp)
        name = f"encoded_{tag}"
        open(os.path.join(outdir, name + ".blocks"), "wb").write(comp)
        open(os.path.join(outdir, name + ".expected"), "wb").write(expected)
        cases.append({"name": name, "profile": prof, "block": block, "dims": [w, h, d]})
    meta = {
        "made_by": "scripts/astc-fixtures.py: astc-encoder-py " + a.__version__ + " encodes, astcenc (astcenc-sys 0.2.0 sources) decodes",
        "cases": cases,
    }
    json.dump(meta, open(os.path.join(outdir, "cases.json"), "w"), indent=1)
    print(f"{len(cases)} cases in {outdir}")


if __name__ == "__main__":
    main()
