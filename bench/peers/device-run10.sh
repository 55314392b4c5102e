#!/usr/bin/env bash
# The lent-GPU run behind README "Performance" (run 10): the march's
# ablations (prefetch included), then bench/peers/device.sh with VTK over
# 256³, 512³ and 1024³ and the bricked rows at 1024³ (a pool past a 3D
# limit of 512, and streamed under a 256 MiB budget).
#   bench/peers/device-run10.sh OUT
set -uo pipefail
out=${1:?usage: device-run10.sh OUT}
mkdir -p "$out"
for f in .gl/*.deb; do dpkg -x "$f" / >/dev/null; done; ldconfig
export XDG_RUNTIME_DIR=/tmp/xdg; mkdir -p $XDG_RUNTIME_DIR
xz -dc .bin/volscope.xz >/tmp/volscope && chmod +x /tmp/volscope
date +%T >"$out/marks.txt"
/tmp/volscope perf --size 1024 --dims 256,512 --slices 512 --frames 10 --error-size 128 --ablate \
    --out "$out/ablate" >"$out/ablate.log" 2>&1
date +%T >>"$out/marks.txt"
PEERS=vtk_volume DIMS=256,512,1024 SLICES=512,1024 BRICKED=1 bash bench/peers/device.sh "$out/perf" \
    >"$out/device.log" 2>&1
date +%T >>"$out/marks.txt"
