#!/usr/bin/env bash
# The lent-GPU run behind README "Performance" (run 10), kept short:
#  1. the march's ablations (prefetch included) at 256³ and 512³, 512 slices;
#  2. 1024³ turbulence past a 3D limit of 512 (a pool that holds it all),
#     saved for VTK, and the same streamed under a 256 MiB budget;
#  3. VTK's GPU ray caster on that 1024³ volume at volscope's sample
#     distances (bench/peers/vtk_volume.py).
# Logs go straight to OUT (they come back even if the run is cut short);
# the perf folders are packed into OUT/r10.tgz at the end.
#   bench/peers/device-run10.sh OUT
set -uo pipefail
out=${1:?usage: device-run10.sh OUT}
w=/tmp/r10
mkdir -p "$out" "$w"
. "$(dirname "$0")/device-setup.sh"
/tmp/volscope perf --size 1024 --dims 256,512 --slices 512 --frames 10 --error-size 128 --ablate \
    --out "$w/ablate" >"$out/ablate.log" 2>&1
date +%T >>"$out/marks.txt"
/tmp/volscope perf --size 1024 --dims 1024 --slices 512 --frames 10 --error-size 128 \
    --max-texture-3d 512 --save-volumes "$w/volumes" --out "$w/pool" >"$out/bricked.log" 2>&1
date +%T >>"$out/marks.txt"
/tmp/volscope perf --size 1024 --dims 1024 --slices 512 --frames 10 --error-size 0 \
    --gpu-budget 256M --out "$w/stream" >>"$out/bricked.log" 2>&1
date +%T >>"$out/marks.txt"
vtk_peer 300 "$w/pool" "$w/volumes/turbulence_1024x1024x1024_u8.raw" 1024
date +%T >>"$out/marks.txt"
tar czf "$out/r10.tgz" --exclude='*.raw' --exclude='*.png' -C /tmp r10
