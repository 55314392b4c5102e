#!/usr/bin/env python3
"""Write a torus as a binary glTF (positions, normals, UVs, 16-bit
indices) for the scene preview's real-window test: make-torus-glb.py OUT."""
import json
import math
import struct
import sys

R, r, NU, NV = 0.7, 0.3, 48, 24
pos, nrm, uv, idx = [], [], [], []
for j in range(NV + 1):
    v = 2 * math.pi * j / NV
    for i in range(NU + 1):
        u = 2 * math.pi * i / NU
        c = (math.cos(v) * math.cos(u), math.sin(v), math.cos(v) * math.sin(u))
        pos += [(R + r * math.cos(v)) * math.cos(u), r * math.sin(v), (R + r * math.cos(v)) * math.sin(u)]
        nrm += list(c)
        uv += [i / NU, j / NV]
for j in range(NV):
    for i in range(NU):
        a = j * (NU + 1) + i
        b, c, d = a + 1, a + NU + 1, a + NU + 2
        idx += [a, c, d, a, d, b]
n = len(pos) // 3
bp = struct.pack(f"<{len(pos)}f", *pos)
bn = struct.pack(f"<{len(nrm)}f", *nrm)
bu = struct.pack(f"<{len(uv)}f", *uv)
bi = struct.pack(f"<{len(idx)}H", *idx)
bi += b"\0" * (-len(bi) % 4)
blob = bp + bn + bu + bi
views = []
off = 0
for b in (bp, bn, bu, bi):
    views.append({"buffer": 0, "byteOffset": off, "byteLength": len(b)})
    off += len(b)
lo = [min(pos[k::3]) for k in range(3)]
hi = [max(pos[k::3]) for k in range(3)]
doc = {
    "asset": {"version": "2.0"},
    "buffers": [{"byteLength": len(blob)}],
    "bufferViews": views,
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi},
        {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": len(idx), "type": "SCALAR"},
    ],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3}]}],
    "nodes": [{"mesh": 0}],
    "scenes": [{"nodes": [0]}],
    "scene": 0,
}
js = json.dumps(doc).encode()
js += b" " * (-len(js) % 4)
total = 12 + 8 + len(js) + 8 + len(blob)
with open(sys.argv[1], "wb") as f:
    f.write(b"glTF" + struct.pack("<II", 2, total))
    f.write(struct.pack("<I", len(js)) + b"JSON" + js)
    f.write(struct.pack("<I", len(blob)) + b"BIN\0" + blob)
