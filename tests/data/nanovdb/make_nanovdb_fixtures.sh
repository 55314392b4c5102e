#!/usr/bin/env bash
# Regenerates the NanoVDB fixtures in this folder and their expected.json.
#
# Needs Debian's python3-openvdb, libopenvdb-dev (with libboost-dev), libnanovdb-dev,
# libnanovdb-tools (nanovdb_convert), libblosc-dev, zlib1g-dev and g++:
#   apt-get install -y python3-openvdb libopenvdb-dev libboost-dev libnanovdb-dev \
#       libnanovdb-tools libblosc-dev zlib1g-dev g++
#
# The grids are written as OpenVDB files (make_nanovdb_fixtures.py, plus
# write_int32_vdb.cpp because the Python bindings have no Int32Grid), converted by
# nanovdb_convert with each quantisation and codec, and read back through
# NanoVDB's own headers by nvdb_expected.cpp for the reference values.
# Uncompressed NanoVDB files carry at least one 270 KB upper node per grid, so the
# NONE-codec fixtures are stored gzip'd (.nvdb.gz); the reader sees the bytes
# after gunzip, which are exactly what nanovdb_convert wrote.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

/usr/bin/python3 "$here/make_nanovdb_fixtures.py" "$work"
g++ -std=c++17 -O1 -w "$here/write_int32_vdb.cpp" -o "$work/write_int32_vdb" -lopenvdb -ltbb
"$work/write_int32_vdb" "$work/int32.vdb"
g++ -std=c++17 -O1 -w "$here/nvdb_expected.cpp" -o "$work/nvdb_expected" -lz -lblosc

cd "$work"
nanovdb_convert -f tiles.vdb tiles_none.nvdb
nanovdb_convert -f -b tiles.vdb tiles_blosc.nvdb
nanovdb_convert -f --fp4 -z sphere.vdb sphere_fp4_zip.nvdb
nanovdb_convert -f --fp16 -b sphere.vdb sphere_fp16_blosc.nvdb
nanovdb_convert -f int32.vdb mixed_a.vdb mixed_b.vdb mixed_none.nvdb
nanovdb_convert -f -z int32.vdb mixed_a.vdb mixed_b.vdb mixed_zip.nvdb

"$work/nvdb_expected" \
    tiles_none.nvdb.gz=tiles_none.nvdb \
    tiles_blosc.nvdb=tiles_blosc.nvdb \
    sphere_fp4_zip.nvdb=sphere_fp4_zip.nvdb \
    sphere_fp16_blosc.nvdb=sphere_fp16_blosc.nvdb \
    mixed_none.nvdb.gz=mixed_none.nvdb \
    mixed_zip.nvdb=mixed_zip.nvdb \
    | /usr/bin/python3 "$here/format_expected.py" > "$here/expected.json"

for f in tiles_none mixed_none; do
    gzip -9 -n -c "$f.nvdb" > "$here/$f.nvdb.gz"
done
cp tiles_blosc.nvdb sphere_fp4_zip.nvdb sphere_fp16_blosc.nvdb mixed_zip.nvdb "$here/"
ls -l "$here"
