#!/usr/bin/env bash
# One array task of tools/slurm/sweep.sh (not for direct use):
#   shard-task.sh BIN KIND N CPUS WORK ARGS...   (index from SLURM_ARRAY_TASK_ID)
# Skips a shard whose file exists (complete: files are renamed into place whole).
set -euo pipefail
bin="$1" kind="$2" n="$3" cpus="$4" work="$5"
shift 5
i="${SLURM_ARRAY_TASK_ID:?shard-task.sh runs as a Slurm array task}"
ext=json
shard="$i/$n"
if [ "$kind" = sim ]; then ext=jsonl; shard="$((i - 1))/$n"; fi  # sim numbers its shards from 0
file="$work/shard-$i-of-$n.$ext"
if [ -f "$file" ]; then
  echo "shard-task: $file is complete; skipped"
  exit 0
fi
# Temp files of a task killed with SIGKILL (probgrasp removes its own on SIGTERM/SIGINT).
rm -f "$file".tmp-*
echo "shard-task: $kind shard $shard on $(hostname) -> $file"
exec "$bin" --quiet --threads "$cpus" "$kind" "$@" --shard "$shard" --out "$file"
