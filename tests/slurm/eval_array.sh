#!/usr/bin/env bash
# slurm.EvalArrayMergeAndResume: the eval sweep of the embedded synth:bin scenes at small
# settings as a 3-task Slurm array (tools/slurm/eval.sh) must merge to the bytes of the
# single-process run; and a sweep whose task 2 is cancelled mid-run (scancel of the array
# element) leaves no shard file, no temporary and no merged file, and its resubmission runs
# only shard 2 and gives the same bytes.
#   eval_array.sh PROBGRASP_BIN SCRATCH
set -euo pipefail
bin="$1"
scratch="$2"
repo="$(cd "$(dirname "$0")/../.." && pwd)"
cluster="$repo/tools/slurm/local-cluster.sh"
fail() { echo "FAIL: $*" >&2; exit 1; }

eval "$("$cluster" env)"
started=0
if ! sinfo -h >/dev/null 2>&1; then
  "$cluster" start
  started=1
fi
cleanup() { if [ "$started" = 1 ]; then "$cluster" stop || true; fi; }
trap cleanup EXIT

rm -rf "$scratch"
mkdir -p "$scratch"
args=(--variants proposed,traditional --voxel-size 0.0015 --truncation 0.0045)

echo "== single process"
"$bin" --quiet eval "${args[@]}" --out "$scratch/single.json"

echo "== 3-task array"
"$repo/tools/slurm/eval.sh" --shards 3 --out "$scratch/array.json" --wait --probgrasp "$bin" -- "${args[@]}"
cmp "$scratch/single.json" "$scratch/array.json" || fail "merged array output differs from the single-process run"
echo "merged array output == single-process output"

echo "== cancel task 2 mid-run, then resubmit"
work="$scratch/resume.work"
"$repo/tools/slurm/eval.sh" --shards 3 --out "$scratch/resume.json" --work "$work" --probgrasp "$bin" -- "${args[@]}" \
  2>"$scratch/submit.log"
cat "$scratch/submit.log"
array=$(sed -n 's/.*array job \([0-9]*\) .*/\1/p' "$scratch/submit.log")
merge=$(sed -n 's/.*merge job \([0-9]*\) .*/\1/p' "$scratch/submit.log")
[ -n "$array" ] && [ -n "$merge" ] || fail "no job ids in the sweep's output"
# Task 2 is mid-run once its log shows the probgrasp command line.
for _ in $(seq 1 600); do
  if grep -q "shard-task: eval shard 2/3" "$work/logs/task-2.log" 2>/dev/null; then break; fi
  sleep 0.2
done
grep -q "shard-task: eval shard 2/3" "$work/logs/task-2.log" || fail "task 2 never started"
sleep 2
[ ! -f "$work/shard-2-of-3.json" ] || fail "task 2 finished before it could be cancelled"
scancel "${array}_2"
# Wait until the array and the merge job (its dependency can no longer be met) are gone.
for _ in $(seq 1 600); do
  if [ -z "$(squeue -h -j "$array,$merge" -o %i 2>/dev/null)" ]; then break; fi
  sleep 0.5
done
[ -z "$(squeue -h -j "$array,$merge" -o %i 2>/dev/null)" ] || fail "jobs still queued after the cancel"
[ ! -e "$work/shard-2-of-3.json" ] || fail "the cancelled task left its shard file"
[ ! -e "$scratch/resume.json" ] || fail "the merge ran although a shard was cancelled"
leftovers=$(find "$work" "$scratch" -maxdepth 1 -name '*.tmp-*' | wc -l)
[ "$leftovers" = 0 ] || fail "temporary files left behind: $(find "$work" -name '*.tmp-*')"
echo "cancelled: no shard 2, no merged file, no temporaries"

"$repo/tools/slurm/eval.sh" --shards 3 --out "$scratch/resume.json" --work "$work" --wait --probgrasp "$bin" \
  -- "${args[@]}" 2>"$scratch/resubmit.log"
cat "$scratch/resubmit.log"
grep -q "runs shards 2 of 3" "$scratch/resubmit.log" || fail "the resubmission did not run shard 2 alone"
cmp "$scratch/single.json" "$scratch/resume.json" || fail "resumed sweep differs from the single-process run"
echo "resumed sweep output == single-process output"
