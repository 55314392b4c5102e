#!/usr/bin/env bash
# Run every fuzz target in turn, one process, one job, up to RUNS executions
# or SECS seconds each, and print a Markdown table row per target from
# libFuzzer's last status line (executions, cov:, ft:) and the wall time.
# Logs go to fuzz/logs/<target>.log; crashes to fuzz/artifacts/<target>/.
#   fuzz/campaign.sh [RUNS] [SECS] [TARGET...]
set -uo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1000000}
secs=${2:-3600}
shift 2 2>/dev/null || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(raw_name tf_json session_ron nrrd metaimage nifti dds ktx2 image stack_tiff exr dicom mesh_gltf mesh_obj vdb nanovdb mrc vti vtk hdf5 analyze_pair zarr_json zarray zattrs)
mkdir -p fuzz/logs
echo "| target | executions | cov | ft | seconds | result |"
echo "|---|---|---|---|---|---|"
for t in "${targets[@]}"; do
  mkdir -p "fuzz/corpus/$t"
  start=$(date +%s)
  RUSTC_BOOTSTRAP=1 cargo fuzz run --fuzz-dir fuzz "$t" "fuzz/corpus/$t" -- \
    -runs="$runs" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 >"fuzz/logs/$t.log" 2>&1
  rc=$?
  wall=$(( $(date +%s) - start ))
  last=$(grep -E '^#[0-9]+' "fuzz/logs/$t.log" | tail -n1)
  execs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "fuzz/logs/$t.log" | grep -Eo '[0-9]+$')
  [ -n "$execs" ] || execs=$(echo "$last" | grep -Eo '^#[0-9]+' | tr -d '#')
  cov=$(echo "$last" | grep -Eo 'cov: [0-9]+' | grep -Eo '[0-9]+')
  ft=$(echo "$last" | grep -Eo 'ft: [0-9]+' | grep -Eo '[0-9]+')
  result=ok; [ $rc -eq 0 ] || result="exit $rc (see fuzz/logs/$t.log)"
  echo "| \`$t\` | $execs | $cov | $ft | $wall | $result |"
done
