#!/usr/bin/env bash
# Run a cablespace study on a Slurm cluster as one job array, then merge.
#
#   scripts/slurm/submit-study.sh STUDY.toml OUT [extra sbatch args...]
#
# One array task per shard: task i runs
#   cablespace batch STUDY --shard i/N --out OUT
# N is $SHARDS, or one shard per 8 variants (1 to 64). OUT must be on a file
# system every node sees. The script waits for the array, checks every task,
# and merges the shards into OUT/results.csv and OUT/results.json.
#
# Failures: a task that fails is named with its exit code and log
# (OUT/logs/task-I.log), and the script exits 1; the other shards' results
# stay. Run the same command again: only shards with unfinished variants are
# submitted, and finished variants inside them are skipped.
#
# GPU clusters: pass `--gres=gpu:1` (and a partition) as extra sbatch args.
# Each task picks its backend with $CABLESPACE_BACKEND (default auto: the
# task's GPU when Slurm gives it one, else the CPU backend).
#
# Environment: CABLESPACE (the binary; default: this checkout's
# target/release/cablespace, built if missing), SHARDS, CABLESPACE_BACKEND.
set -euo pipefail

if [ $# -lt 2 ]; then
  sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
study=$1
out=$2
shift 2
repo=$(cd "$(dirname "$0")/../.." && pwd)
bin=${CABLESPACE:-$repo/target/release/cablespace}
if [ ! -x "$bin" ]; then
  (cd "$repo" && cargo build --release --quiet)
fi
[ -f "$study" ] || { echo "submit-study.sh: no study file $study" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "submit-study.sh: sbatch not found (is this a Slurm cluster? see scripts/slurm/cluster.sh)" >&2; exit 2; }
study=$(cd "$(dirname "$study")" && pwd)/$(basename "$study")
mkdir -p "$out"
out=$(cd "$out" && pwd)

# Validate the study, choose the shard count, find the unfinished shards.
variants=$("$bin" batch "$study" --out "$out" --plan 1 | awk '/^variants/ {print $2}')
shards=${SHARDS:-$(( (variants + 7) / 8 ))}
[ "$shards" -ge 1 ] || shards=1
[ "$shards" -le 64 ] || [ -n "${SHARDS:-}" ] || shards=64
[ "$shards" -le "$variants" ] || shards=$variants
todo=$("$bin" batch "$study" --out "$out" --plan "$shards" | sed -n 's/^incomplete *//p')

mkdir -p "$out/logs"
if [ -n "$todo" ]; then
  array=$(echo "$todo" | tr ' ' ',')
  for i in $todo; do rm -f "$out/logs/task-$i.exit"; done
  echo "study $(basename "$study"): $variants variants in $shards shards; submitting array tasks $array"
  t0=$(date +%s%N)
  # The task records its exit code: accounting may be off (no sacct).
  job=$(sbatch --parsable --array="$array" --job-name="cablespace" \
    --output="$out/logs/task-%a.log" "$@" \
    --wrap "\"$bin\" batch \"$study\" --shard \$SLURM_ARRAY_TASK_ID/$shards --out \"$out\" --backend \"${CABLESPACE_BACKEND:-auto}\" --quiet; rc=\$?; echo \$rc > \"$out/logs/task-\$SLURM_ARRAY_TASK_ID.exit\"; exit \$rc")
  job=${job%%;*}
  echo "$job" > "$out/logs/job-id"
  # Poll the queue (sbatch --wait backs off to tens of seconds).
  while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do sleep 0.2; done
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  echo "array job $job finished in $((ms / 1000)).$(printf %03d $((ms % 1000))) s"
  failed=0
  for i in $todo; do
    rc=$(cat "$out/logs/task-$i.exit" 2>/dev/null || echo "none")
    if [ "$rc" != 0 ]; then
      failed=1
      echo "task $i of job $(cat "$out/logs/job-id") failed (exit $rc); log: $out/logs/task-$i.log" >&2
      tail -n 5 "$out/logs/task-$i.log" 2>/dev/null | sed 's/^/    /' >&2
    fi
  done
  if [ $failed = 1 ]; then
    echo "the other shards' results are kept; fix the cause and run the same command again" >&2
    exit 1
  fi
else
  echo "study $(basename "$study"): all $variants variants already finished"
fi
"$bin" merge "$out"
