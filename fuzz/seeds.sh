#!/usr/bin/env bash
# Write seed corpora for the fuzz targets into fuzz/corpus/<target>/: small
# valid files made by volscope's own writers (bake + convert, from the
# release build: run `cargo build --release` in the repository first; the
# tf_json and session_ron seeds come from examples/fuzz_seeds.rs), plus
# the small fixtures under tests/data/. The corpus folders are not committed.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/target/release/volscope"
[ -x "$bin" ] || { echo "build $bin first: cargo build --release" >&2; exit 1; }
corpus="$root/fuzz/corpus"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

for t in dds ktx2 nrrd nifti metaimage image stack_tiff exr dicom raw_name tf_json session_ron vdb nanovdb vti vtk hdf5 mrc analyze_pair zarr_json zarray zattrs; do
  mkdir -p "$corpus/$t"
done

# Small baked volumes in several texel formats and shapes.
n=0
for spec in "sphere 8 r8" "sphere 4 r16" "noise 8 r16f" "sphere 6 r32f" \
            "marble 4 rgba8" "noise 4 rgba16f" "sphere 3 r8" "sphere 1 r8"; do
  set -- $spec
  n=$((n + 1))
  "$bin" bake "$1" -o "$work/v$n.raw" --size "$2" --format "$3" >/dev/null
  case $3 in
    r8) ty=u8; ch=1 ;; r16) ty=u16; ch=1 ;; r16f) ty=f16; ch=1 ;;
    r32f) ty=f32; ch=1 ;; rgba8) ty=u8; ch=4 ;; rgba16f) ty=f16; ch=4 ;;
  esac
  in=(--dims "$2x$2x$2" --type "$ty" --channels "$ch")
  conv() { "$bin" convert "${in[@]}" "$work/v$n.raw" "$@" >/dev/null 2>&1 || true; }
  conv "$corpus/nrrd/v$n.nrrd"
  conv "$corpus/nrrd/v${n}z.nrrd" --compress
  conv "$corpus/metaimage/v$n.mha"
  conv "$corpus/metaimage/v${n}z.mha" --compress
  conv "$corpus/dds/v$n.dds"
  conv "$corpus/ktx2/v$n.ktx2"
  conv "$corpus/ktx2/v${n}z.ktx2" --compress
  conv "$corpus/exr/v$n.exr" --format atlas-exr
  conv "$corpus/image/v$n.png" --format atlas-png
  if [ "$ty" = u8 ] && [ "$ch" -le 4 ]; then
    for bc in bc1 bc3 bc4 bc5; do conv "$corpus/dds/v${n}_$bc.dds" --bc "$bc"; done
  fi
done
# Raw name-convention inputs are plain names.
printf 'bonsai_256x256x256_uint8.raw' > "$corpus/raw_name/a"
printf 'v_8x8x8_float32.raw' > "$corpus/raw_name/b"
printf '64x64x32' > "$corpus/raw_name/c"
printf '512M' > "$corpus/raw_name/d"

# Transfer functions (every preset, GUI and CLI) and sessions, written by
# volscope's own savers.
(cd "$root" && cargo run --release --quiet --example fuzz_seeds -- "$corpus")

data="$root/tests/data"
cp "$data"/*.nii "$corpus/nifti/" 2>/dev/null || true
cp "$data"/*.nii.gz "$corpus/nifti/" 2>/dev/null || true
cp "$data"/*.tif "$corpus/stack_tiff/"
cp "$data"/*.mha "$corpus/metaimage/"
cp "$data"/nrrd_*.nrrd "$corpus/nrrd/"
cp "$data"/*.dcm "$corpus/dicom/"
for d in dicom_series dicom_series_b dicom_mixed; do
  for f in "$data/$d"/*.dcm; do cp "$f" "$corpus/dicom/${d}_$(basename "$f")"; done
done
# Small shared DICOM files, where the shared data is present.
for f in "$root"/../shared/data/dicom/*.dcm; do
  [ -f "$f" ] && [ "$(stat -c %s "$f")" -lt 200000 ] && cp "$f" "$corpus/dicom/shared_$(basename "$f")"
done
# Meshes: the glTF torus the real-window script drops, and a small OBJ.
mkdir -p "$corpus/mesh_gltf" "$corpus/mesh_obj"
python3 "$root/scripts/make-torus-glb.py" "$corpus/mesh_gltf/torus.glb"
printf 'v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nvt 0 0\nvt 1 0\nvn 0 0 -1\nf 1/1/1 2/2/1 3/1/1\nf 1 3 4\n' >"$corpus/mesh_obj/quad.obj"
# The formats outside textures and medical files: the project's fixtures
# (files written by OpenVDB, NanoVDB's tools, VTK, h5py and nibabel), and
# small MRC maps converted here; a pair is its header then its image.
mkdir -p "$corpus/vdb" "$corpus/nanovdb" "$corpus/vti" "$corpus/vtk" "$corpus/hdf5" "$corpus/mrc" "$corpus/analyze_pair"
cp "$data"/vdb/*.vdb "$corpus/vdb/"
cp "$data"/nanovdb/*.nvdb "$corpus/nanovdb/"
for f in "$data"/nanovdb/*.nvdb.gz; do gunzip -c "$f" >"$corpus/nanovdb/$(basename "$f" .gz)"; done
cp "$data"/vtk/*.vti "$corpus/vti/"
cp "$data"/vtk/*.vtk "$corpus/vtk/"
cp "$data"/hdf5/*.h5 "$corpus/hdf5/"
for f in "$data"/pairs/*.hdr; do cat "$f" "${f%.hdr}.img" >"$corpus/analyze_pair/$(basename "$f" .hdr)"; done
python3 - "$corpus/mrc" <<'PY'
import struct, sys
for n, (nc, nr, ns, mode, m) in enumerate([(4, 3, 2, 2, (2, 1, 3)), (3, 3, 3, 0, (1, 2, 3)), (2, 4, 2, 1, (3, 1, 2)), (5, 2, 1, 6, (1, 2, 3))]):
    h = bytearray(1024)
    struct.pack_into("<3ii3i3i3f3f3i", h, 0, nc, nr, ns, mode, 0, -1, 2, nc, nr, ns, nc, nr, ns, 90, 90, 90, *m)
    h[208:212] = b"MAP "; h[212:214] = b"DD"
    size = {0: 1, 1: 2, 2: 4, 6: 2}[mode]
    open(f"{sys.argv[1]}/m{n}.mrc", "wb").write(bytes(h) + bytes((i * 7) % 256 for i in range(nc * nr * ns * size)))
PY
for t in "$corpus"/*; do echo "$(basename "$t"): $(ls "$t" | wc -l) seeds"; done

# Zarr metadata: every zarr.json, .zarray and .zattrs of the fixtures.
n=0
while IFS= read -r f; do
  n=$((n + 1))
  case $(basename "$f") in
    zarr.json) cp "$f" "$corpus/zarr_json/m$n.json" ;;
    .zarray) cp "$f" "$corpus/zarray/m$n.json" ;;
    .zattrs) cp "$f" "$corpus/zattrs/m$n.json" ;;
  esac
done < <(find "$root/tests/data/zarr" -name zarr.json -o -name .zarray -o -name .zattrs)

