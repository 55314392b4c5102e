#!/usr/bin/env bash
# Reproduce the Performance table of the README on this machine: volscope's
# sweep (`volscope perf`), then the peers (VTK's GPU ray caster and pygfx)
# on the very same volumes, camera and image size, in one run.
#
#   pip install vtk==9.7.2 pygfx==0.17.0     # the peers, from PyPI
#   bench/peers/run.sh [OUT]                  # default OUT: perf-out
#
# Environment: VOLSCOPE (the binary; default target/release/volscope),
# SIZE (1024), DIMS (256,512), SLICES (256,512,1024), FRAMES (10),
# ERROR_SIZE (128), WORKGROUPS (the device's own), PEERS ("vtk_volume pygfx_volume"),
# PERF_ARGS (more `volscope perf` arguments, e.g. --ablate), BRICKED (set:
# bricked rows at the largest size, see below),
# MODES_N (128) and MODES_SIZE (512) for modes.py. A peer that does not import is skipped with a message.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-perf-out}
bin=${VOLSCOPE:-target/release/volscope}
size=${SIZE:-1024}
dims=${DIMS:-256,512}
frames=${FRAMES:-10}
mkdir -p "$out"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
wg=(); [ -n "${WORKGROUPS:-}" ] && wg=(--workgroups "$WORKGROUPS")
"$bin" perf --size "$size" "${wg[@]}" --dims "$dims" --slices "${SLICES:-256,512,1024}" \
    --frames "$frames" --error-size "${ERROR_SIZE:-128}" --out "$out" \
    --save-volumes "$out/volumes" ${PERF_ARGS:-} || exit 1
if [ -n "${BRICKED:-}" ]; then
    # The largest size again at 512 slices, bricked: past a 3D limit of
    # half its edge (a pool that holds all of it), and streamed under a
    # GPU budget of a quarter of its bytes.
    n=${dims##*,}
    "$bin" perf --size "$size" --dims "$n" --slices 512 --frames "$frames" --error-size "${ERROR_SIZE:-128}" \
        --max-texture-3d $((n / 2)) --out "$out/bricked-pool" 2>&1 | tee "$out/bricked-pool.log"
    "$bin" perf --size "$size" --dims "$n" --slices 512 --frames "$frames" --error-size "${ERROR_SIZE:-128}" \
        --gpu-budget $((n * n * n / 4)) --out "$out/bricked-stream" 2>&1 | tee "$out/bricked-stream.log"
fi
: >"$out/peers.jsonl"
for n in ${dims//,/ }; do
    raw="$out/volumes/turbulence_${n}x${n}x${n}_u8.raw"
    for peer in ${PEERS:-vtk_volume pygfx_volume}; do
        echo "== $peer $n³" >&2
        timeout 600 python3 "$here/$peer.py" "$out" "$raw" "$n" --size "$size" --frames "$frames" \
            >>"$out/peers.jsonl" 2>>"$out/peers.log" || echo "$peer $n³ failed (see $out/peers.log)" >&2
    done
done
python3 "$here/summary.py" "$out" | tee "$out/peers.md"
# The render modes at equal mode: volscope, VTK (MIP and iso-surface blend
# modes) and pygfx (MIP), against volscope's f64 reference of each mode.
VOLSCOPE="$bin" timeout 1200 python3 "$here/modes.py" "$out/modes" --n "${MODES_N:-128}" --size "${MODES_SIZE:-512}" \
    --frames "$frames" 2>>"$out/peers.log" | tee "$out/modes.md"
