#!/usr/bin/env bash
# Runs every libFuzzer harness (fuzz/) for SECONDS each (default 60) and prints executions,
# time and findings per harness. Builds them first in build-fuzz/ with clang-15
# (-DPROBGRASP_FUZZ=ON: libraries with ASan + UBSan + fuzzer coverage). Seed corpora come
# from the repository's fixtures and fuzz/corpus/ (and, when build/bin/probgrasp exists,
# from files it writes: a volume, a collision map, an FC LUT); findings go to
# build-fuzz/findings/.
#   tools/fuzz.sh [SECONDS] [HARNESS...]
# Environment: PROBGRASP_FUZZ_RUNS=N stops each harness after N executions (SECONDS stays
# the cap), PROBGRASP_FUZZ_SEED (libFuzzer's -seed, default 1: with a fixed seed and run count
# a run repeats the same inputs, and a shorter run tries a prefix of a longer one's), PROBGRASP_FUZZ_JOBS (build jobs, default 2), PROBGRASP_FUZZ_BUILD (build folder),
# PROBGRASP_FUZZ_NO_BUILD=1 (run the harnesses as built), PROBGRASP_FUZZ_TIMEOUT (seconds of
# wall time one input may take, default 1: raise it only on a loaded machine, and rerun
# any timeout reproducer alone to tell a hang from the load).
# Exit status 1 when any harness found something or did not run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
build="${PROBGRASP_FUZZ_BUILD:-build-fuzz}"
cc="${PROBGRASP_FUZZ_CC:-clang-15}" cxx="${PROBGRASP_FUZZ_CXX:-clang++-15}"
command -v "$cxx" >/dev/null || { echo "fuzz.sh: $cxx not found (apt-get install clang-15 libfuzzer-15-dev)" >&2; exit 1; }

if [ ! -f "$build/CMakeCache.txt" ]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
    -DPROBGRASP_FUZZ=ON -DPROBGRASP_BUILD_TESTS=OFF -DPROBGRASP_BUILD_BENCH=OFF -DPROBGRASP_PYTHON=OFF \
    -DPROBGRASP_WITH_OPEN3D=OFF -DPython3_EXECUTABLE=/usr/bin/python3 "${launcher[@]}" >/dev/null
fi
mapfile -t all < <(sed -n 's/^ *\([a-z_0-9]*\)=probgrasp::.*/\1/p' fuzz/CMakeLists.txt)
harnesses=("${@:-${all[@]}}")
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
[ -n "${PROBGRASP_FUZZ_NO_BUILD:-}" ] || cmake --build "$build" --target "${targets[@]}" -j "${PROBGRASP_FUZZ_JOBS:-2}"

# Seeds: fixture files per harness (first-byte selectors included where a harness has one).
seed() {  # seed NAME FILE [PREFIX_BYTE]
  local dir="$build/corpus/$1"
  mkdir -p "$dir"
  [ -f "$2" ] || return 0
  if [ $# -ge 3 ]; then { printf "\\x$3"; cat "$2"; } >"$dir/seed-$3-$(basename "$2")"; else cp "$2" "$dir/"; fi
}
seed_text() {  # seed_text NAME FILE PREFIX_BYTE TEXT
  mkdir -p "$build/corpus/$1"
  { printf "\\x$3"; printf '%s' "$4"; } >"$build/corpus/$1/$2"
}
for d in fuzz/corpus/*/; do
  [ -d "$d" ] && for f in "$d"*; do seed "$(basename "$d")" "$f"; done
done
fx=datasets/fixtures/robi_tiny
for f in "$fx"/Tiny/Scene_1/*/Depth/*.png "$fx"/Tiny/Scene_1/GT_Depth_Raw/*.png; do seed depth_png "$f"; done
mkdir -p "$build/corpus/dataset_spec"
printf '%s' "robi:/data/ROBI/Zigzag/Scene_1?gt=1" >"$build/corpus/dataset_spec/robi"
printf '%s' "synth:bin?fill=low&pose_error_mm=4&pose_error_deg=0.5" >"$build/corpus/dataset_spec/synth"
printf '%s' "bag:rec.bag?poses=poses.csv&depth_unit_m=0.001&frames=0:10" >"$build/corpus/dataset_spec/bag"
printf '%s' "dir:/data/7scenes/chess?flavour=7scenes&seq=1" >"$build/corpus/dataset_spec/dir"
seed robi "$fx/cam/Ensenso_DEPTH.yml" 00
seed robi "$fx/Tiny/Scene_1/Ensenso/Depth/DEPTH_view_71.json" 01
seed robi "$fx/Tiny/Scene_1/GT_world2obj.json" 02
mkdir -p "$build/corpus/pose_files"
printf '\x00# timestamp tx ty tz qx qy qz qw\n0.0 0 0 0.5 0 0 0 1\n0.1 0.01 0 0.5 0 0 0.0998 0.995\n' >"$build/corpus/pose_files/tum"
printf '\x01t,x,y,z,qx,qy,qz,qw\n0,0,0,0.5,0,0,0,1\n' >"$build/corpus/pose_files/csv"
printf '\x00# t q1..q7\n0 0 -0.785 0 -2.356 0 1.571 0.785\n' >"$build/corpus/pose_files/joints"
# dir_flavours: the byte picks 3DMatch pose / intrinsics, TUM groundtruth / depth list, dataset.json.
seed_text dir_flavours pose 00 $'1 0 0 0\n0 1 0 0\n0 0 1 0.5\n0 0 0 1\n'
seed_text dir_flavours intrinsics 01 $'5 0 4\n0 5 3\n0 0 1\n'
seed_text dir_flavours groundtruth 02 $'# timestamp tx ty tz qx qy qz qw\n0.0 0 0 0.5 0 0 0 1\n0.5 0.1 0 0.5 0 0 0.0998 0.995\n'
seed_text dir_flavours depth_list 03 $'# timestamp filename\n0.0 depth/0.png\n0.49 depth/0.png\n'
seed_text dir_flavours dataset_json 04 '{"format": "probgrasp-dir", "version": 1, "name": "fuzz", "intrinsics": {"width": 8, "height": 6, "fx": 5, "fy": 5, "cx": 4, "cy": 3, "depth_unit_m": 0.001}, "frames": [{"file": "depth/000000.png", "timestamp_s": 0.0, "T_W_C": [1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]}]}'
for f in configs/sensors/*.yaml; do seed config_yaml "$f" 00; done
for f in configs/robots/*.yaml; do seed config_yaml "$f" 01; done
seed_text config_yaml noise 02 $'gaussian: true\nmax_sigma_m: 0.05\nmin_depth_m: 0.1\nedge_smearing: {enabled: true, jump_m: 0.02, width_px: 2}\nmaterials:\n  - {name: metal, tau_abs_m: 0.001, dropout_prob: 0.1}\n'
for f in datasets/handeye/*/poses/0.* ; do seed handeye_files "$f" 00; done
seed handeye_files datasets/handeye/industrial_calibration_10x10/intrinsics.yaml 01
seed montecarlo_yaml configs/montecarlo.yaml
for f in datasets/ycb/*/*.obj datasets/ycb/*/*.stl; do [ -f "$f" ] && [ "$(stat -c %s "$f")" -lt 200000 ] && seed mesh "$f" 01; done 2>/dev/null || true
seed mesh "$fx/models/Tiny.ply" 00
mkdir -p "$build/corpus/bag" "$build/corpus/volume_pgv" "$build/corpus/collision_map" "$build/corpus/fc_lut"
printf '#ROSBAG V2.0\n' >"$build/corpus/bag/header-only"
cli=build/bin/probgrasp
if [ -x "$cli" ]; then
  tmp="$build/seeds"; mkdir -p "$tmp"
  [ -f "$build/corpus/volume_pgv/v.pgv" ] || "$cli" --quiet fuse "synth:tabletop?object=cylinder&views=1&frames_per_view=1" \
    --voxel-size 0.02 --out-cloud "$tmp/c.ply" --out-volume "$build/corpus/volume_pgv/v.pgv" --out "$tmp/f.json" >/dev/null 2>&1 || true
  [ -f "$build/corpus/fc_lut/fc.bin" ] || "$cli" --quiet fc-lut --out "$build/corpus/fc_lut/fc.bin" >/dev/null 2>&1 || true
  [ -f "$build/corpus/collision_map/m.pgcmap" ] || "$cli" --quiet robot collision-map build --robot jaco6 --step-deg 90 \
    --map "$build/corpus/collision_map/m.pgcmap" >/dev/null 2>&1 || true
  rm -f "$build/corpus/collision_map/"*.kdtree
fi

mkdir -p "$build/findings"
# Leaks inside third-party libraries we cannot fix (fuzz/lsan.supp names each).
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
# No llvm-symbolizer in the Debian set: without symbolize=0 ASan forks one (and fails) for
# every new function libFuzzer reports, which slows runs down (-print_funcs=0 as well).
export ASAN_OPTIONS="symbolize=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
limit=(-max_total_time="$seconds" -seed="${PROBGRASP_FUZZ_SEED:-1}")
[ -n "${PROBGRASP_FUZZ_RUNS:-}" ] && limit+=(-runs="$PROBGRASP_FUZZ_RUNS")
printf '%-16s %12s %8s %10s %9s %8s %s\n' harness executions seconds exec/s slowest_s findings corpus
status=0
for h in "${harnesses[@]}"; do
  bin="$build/fuzz/fuzz_$h"
  corpus="$build/corpus/$h"
  mkdir -p "$corpus"
  dict=()
  [ -f "fuzz/dict/$h.dict" ] && dict=(-dict="fuzz/dict/$h.dict")
  log="$build/findings/$h.log"
  before=$(find "$build/findings" -name "$h-*" | wc -l)
  start=$(date +%s)
  # -timeout=1: an input running over 1 s is a hang; -rss_limit_mb: memory over 2 GB a finding.
  "$bin" "$corpus" "${limit[@]}" -timeout="${PROBGRASP_FUZZ_TIMEOUT:-1}" -rss_limit_mb=2048 -print_final_stats=1 -print_funcs=0 \
    -artifact_prefix="$build/findings/$h-" "${dict[@]}" >"$log" 2>&1 || true
  took=$(($(date +%s) - start))
  after=$(find "$build/findings" -name "$h-*" | wc -l)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n1)
  slowest=$(sed -n 's/^stat::slowest_unit_time_sec: *//p' "$log" | tail -n1)
  found=$((after - before))
  # No statistics and no artifact: the harness did not run (see the log).
  [ -z "$execs" ] && [ "$found" = 0 ] && found="no-run"
  [ "$found" != 0 ] && status=1
  printf '%-16s %12s %8s %10s %9s %8s %s\n' "$h" "${execs:-?}" "$took" "${rate:-?}" "${slowest:-?}" "$found" \
    "$(find "$corpus" -type f | wc -l) files"
done
exit "$status"
