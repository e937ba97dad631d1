#!/usr/bin/env bash
# Runs a probgrasp sweep on Slurm as a job array plus a dependent merge job:
#
#   tools/slurm/sweep.sh KIND --shards N --out FILE [options] -- ARGS...
#
# KIND is eval, montecarlo or sim; ARGS are the probgrasp flags of that subcommand (and
# global flags such as --config or --seed). Array task i (1..N) runs
#   probgrasp KIND ARGS --shard i/N --out WORK/shard-i-of-N.json    (sim: i-1/N, .jsonl)
# and a job depending on the whole array (afterok) runs `probgrasp merge` of the N shard
# files into FILE: the bytes one process writes with `probgrasp KIND ARGS --out FILE`.
# Every output is written atomically (temp file + rename), so a cancelled or requeued
# task never leaves a half file, and a rerun of the same command skips the shards whose
# file exists: resubmit after a failure or scancel and only the missing shards run.
#
# Options:
#   --shards N        array size (number of shards)                   (required)
#   --out FILE        merged output                                   (required)
#   --work DIR        shard files, logs, the recorded command          (default FILE.shards)
#   --partition P     Slurm partition                                  (default: the cluster's)
#   --time T          time limit per array task, Slurm syntax (e.g. 2:00:00) (default: the partition's)
#   --cpus C          CPUs per task; passed to probgrasp as --threads  (default 1)
#   --mem M           memory per task, Slurm syntax (e.g. 8G)          (default: the partition's)
#   --probgrasp BIN   the probgrasp binary                             (default: probgrasp on PATH)
#   --wait            block until the merge job ends (sbatch --wait); exit status = the merge's
#   --sbatch-arg A    one more sbatch argument for every job (repeatable, e.g. --sbatch-arg=--account=X)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 1 ] || usage
kind="$1"; shift
case "$kind" in eval|montecarlo|sim) ;; -h|--help) usage ;; *) echo "sweep.sh: KIND must be eval, montecarlo or sim, not '$kind'" >&2; exit 2 ;; esac

shards="" out="" work="" partition="" time_limit="" cpus=1 mem="" bin="probgrasp" wait=0
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --partition) partition="$2"; shift 2 ;;
    --time) time_limit="$2"; shift 2 ;;
    --cpus) cpus="$2"; shift 2 ;;
    --mem) mem="$2"; shift 2 ;;
    --probgrasp) bin="$2"; shift 2 ;;
    --wait) wait=1; shift ;;
    --sbatch-arg=*) extra+=("${1#--sbatch-arg=}"); shift ;;
    --sbatch-arg) extra+=("$2"); shift 2 ;;
    --) shift; break ;;
    -h|--help) usage ;;
    *) echo "sweep.sh: unknown option $1 (probgrasp flags go after --)" >&2; exit 2 ;;
  esac
done
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "sweep.sh: --shards must be a positive integer, got '$shards'" >&2; exit 2; }
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || { echo "sweep.sh: --cpus must be a positive integer, got '$cpus'" >&2; exit 2; }
[ -n "$out" ] || { echo "sweep.sh: --out FILE is required" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "sweep.sh: sbatch not found (is this a Slurm login node?)" >&2; exit 1; }
bin="$(command -v "$bin" || true)"
[ -x "$bin" ] || { echo "sweep.sh: probgrasp binary not found (--probgrasp BIN)" >&2; exit 1; }
for a in "$@"; do
  case "$a" in --shard|--shard=*|--out|--out=*) echo "sweep.sh: do not pass $a after --: the sweep sets it" >&2; exit 2 ;; esac
done

out="$(realpath -m "$out")"
work="$(realpath -m "${work:-$out.shards}")"
mkdir -p "$work/logs" "$(dirname "$out")"
# The recorded command: a rerun must be the same sweep, or its shards would be mixed.
recorded="$work/command"
current="$(printf '%q ' "$kind" "$shards" "$@")"
if [ -f "$recorded" ] && [ "$(cat "$recorded")" != "$current" ]; then
  echo "sweep.sh: $work holds shards of another sweep:" >&2
  echo "  recorded: $(cat "$recorded")" >&2
  echo "  this one: $current" >&2
  echo "use another --work folder or delete it" >&2
  exit 2
fi
printf '%s' "$current" >"$recorded.tmp.$$" && mv "$recorded.tmp.$$" "$recorded"

common=(--parsable --chdir "$work" "${extra[@]}")
[ -n "$partition" ] && common+=(--partition "$partition")
[ -n "$time_limit" ] && common+=(--time "$time_limit")
[ -n "$mem" ] && common+=(--mem "$mem")

ext=json
[ "$kind" = sim ] && ext=jsonl
# Only the shards without a file run (resumable).
missing=()
for i in $(seq 1 "$shards"); do
  [ -f "$work/shard-$i-of-$shards.$ext" ] || missing+=("$i")
done
dependency=()
if [ ${#missing[@]} -gt 0 ]; then
  list="$(IFS=,; echo "${missing[*]}")"
  array_id=$(sbatch "${common[@]}" --job-name "probgrasp-$kind" --array "$list" --cpus-per-task "$cpus" \
    --output "$work/logs/task-%a.log" \
    "$here/shard-task.sh" "$bin" "$kind" "$shards" "$cpus" "$work" "$@")
  array_id="${array_id%%;*}"
  echo "sweep.sh: array job $array_id runs shards $list of $shards" >&2
  dependency=(--dependency "afterok:$array_id" --kill-on-invalid-dep=yes)
else
  echo "sweep.sh: all $shards shards are complete; merging" >&2
fi
files=()
for i in $(seq 1 "$shards"); do files+=("$work/shard-$i-of-$shards.$ext"); done
merge_cmd="$(printf '%q ' "$bin" --quiet merge "${files[@]}" --out "$out")"
waitarg=()
[ "$wait" = 1 ] && waitarg=(--wait)
merge_id=$(sbatch "${common[@]}" "${dependency[@]}" "${waitarg[@]}" --job-name "probgrasp-$kind-merge" \
  --cpus-per-task 1 --output "$work/logs/merge.log" --wrap "$merge_cmd")
echo "sweep.sh: merge job ${merge_id%%;*} writes $out" >&2
