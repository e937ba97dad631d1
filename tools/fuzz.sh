#!/usr/bin/env bash
# Runs every libFuzzer harness (fuzz/) for SECONDS each (default 60) and prints executions
# and findings per harness. Builds them first in build-fuzz/ with clang-15
# (-DPROBGRASP_FUZZ=ON: libraries with ASan + UBSan + fuzzer coverage). Seed corpora come
# from the repository's fixtures (and, when build/bin/probgrasp exists, from files it
# writes: a volume, a collision map, an FC LUT); findings go to build-fuzz/findings/.
#   tools/fuzz.sh [SECONDS] [HARNESS...]
# Exit status 1 when any harness found something.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
build=build-fuzz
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
cmake --build "$build" --target "${targets[@]}" -j "${PROBGRASP_FUZZ_JOBS:-$(nproc)}"

# Seeds: fixture files per harness (first-byte selectors included where a harness has one).
seed() {  # seed NAME FILE [PREFIX_BYTE]
  local dir="$build/corpus/$1"
  mkdir -p "$dir"
  [ -f "$2" ] || return 0
  if [ $# -ge 3 ]; then { printf "\\x$3"; cat "$2"; } >"$dir/seed-$3-$(basename "$2")"; else cp "$2" "$dir/"; fi
}
fx=datasets/fixtures/robi_tiny
for f in "$fx"/Tiny/Scene_1/*/Depth/*.png "$fx"/Tiny/Scene_1/GT_Depth_Raw/*.png datasets/handeye/*/images/0.png; do seed depth_png "$f"; done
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
    --voxel-size 0.01 --out-cloud "$tmp/c.ply" --out-volume "$build/corpus/volume_pgv/v.pgv" --out "$tmp/f.json" || true
  [ -f "$build/corpus/fc_lut/fc.bin" ] || "$cli" --quiet fc-lut --out "$build/corpus/fc_lut/fc.bin" >/dev/null 2>&1 || true
  [ -f "$build/corpus/collision_map/m.pgcmap" ] || "$cli" --quiet robot collision-map build --robot jaco6 --step-deg 60 \
    --map "$build/corpus/collision_map/m.pgcmap" >/dev/null 2>&1 || true
fi

mkdir -p "$build/findings"
printf '%-16s %14s %10s %s\n' harness executions findings corpus
status=0
for h in "${harnesses[@]}"; do
  bin="$build/fuzz/fuzz_$h"
  corpus="$build/corpus/$h"
  mkdir -p "$corpus"
  dict=()
  [ -f "fuzz/dict/$h.dict" ] && dict=(-dict="fuzz/dict/$h.dict")
  log="$build/findings/$h.log"
  before=$(find "$build/findings" -name "$h-*" | wc -l)
  # -timeout=1: an input running over 1 s is a hang; -rss_limit_mb: memory over 2 GB a finding.
  "$bin" "$corpus" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/findings/$h-" "${dict[@]}" >"$log" 2>&1 || true
  after=$(find "$build/findings" -name "$h-*" | wc -l)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n1)
  found=$((after - before))
  [ "$found" -gt 0 ] && status=1
  printf '%-16s %14s %10s %s\n' "$h" "${execs:-?}" "$found" "$(find "$corpus" -type f | wc -l) files"
done
exit "$status"
