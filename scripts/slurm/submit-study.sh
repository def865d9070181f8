#!/usr/bin/env bash
# Run a cablespace study on a Slurm cluster as one job array, then merge.
#
#   scripts/slurm/submit-study.sh STUDY.toml OUT [extra sbatch args...]
#
# One array task per shard: task i runs
#   cablespace batch STUDY --shard i/N --out OUT
# N is $SHARDS (1 to 64), or one shard per 8 variants (at most 64). OUT must
# be on a file system every node sees. The script waits for the array, checks
# every task, and merges the shards into OUT/results.csv and OUT/results.json
# (removed before submitting, so they only ever hold a finished merge).
#
# Failures: a task that fails is named with its exit code and log
# (OUT/logs/task-I.log), and the script exits 1; the other shards' results
# stay. Run the same command again: only shards with unfinished variants are
# submitted, and finished variants inside them are skipped. One submit per
# OUT at a time: a second one, or a rerun while the array recorded in
# OUT/logs/job-id is still queued or running, is refused.
#
# GPU clusters: pass `--gres=gpu:1` (and a partition) as extra sbatch args.
# Each task's backend is $CABLESPACE_BACKEND: default cpu, or auto when the
# extra args ask for GPUs (--gres=gpu... or --gpus...).
#
# Environment: CABLESPACE (the binary; default: this checkout's
# target/release/cablespace, built with `cargo build --release` if missing),
# SHARDS, CABLESPACE_BACKEND.
set -euo pipefail

if [ $# -lt 2 ]; then
  awk 'NR > 1 && !/^#/ {exit} NR > 1 {sub(/^# ?/, ""); print}' "$0"
  exit 2
fi
die() { echo "submit-study.sh: $1" >&2; exit "${2:-1}"; }
study=$1
out=$2
shift 2
max_shards=64
if [ -n "${SHARDS:-}" ]; then
  [[ $SHARDS =~ ^[0-9]+$ ]] && [ $((10#$SHARDS)) -ge 1 ] && [ $((10#$SHARDS)) -le $max_shards ] \
    || die "SHARDS must be a whole number from 1 to $max_shards, not '$SHARDS'" 2
  SHARDS=$((10#$SHARDS))
fi
# Only a task that was given a GPU should look for one: on a CPU node `auto`
# would pick a software adapter, slower than the CPU backend.
backend=${CABLESPACE_BACKEND:-cpu}
if [ -z "${CABLESPACE_BACKEND:-}" ]; then
  case " $* " in *" --gres=gpu"* | *" --gres "gpu* | *" --gpus"*) backend=auto ;; esac
fi
repo=$(cd "$(dirname "$0")/../.." && pwd)
bin=${CABLESPACE:-$repo/target/release/cablespace}
if [ ! -x "$bin" ]; then
  (cd "$repo" && cargo build --release --quiet)
fi
[ -f "$study" ] || die "no study file $study" 2
command -v sbatch >/dev/null || die "sbatch not found (is this a Slurm cluster? see scripts/slurm/cluster.sh)" 2
study=$(cd "$(dirname "$study")" && pwd)/$(basename "$study")
created=0
[ -d "$out" ] || created=1
mkdir -p "$out"
out=$(cd "$out" && pwd)

# One submit per OUT: the lock guards against a concurrent one, the recorded
# job id against a rerun while the last array (e.g. after Ctrl-C) still runs.
exec 9> "$out/.submit.lock"
flock -n 9 || die "another submit-study.sh is running for $out"

# The array job ids of our queued or running jobs. squeue failing 3 times in
# a row (each try waits ~10 s) means the controller is gone, not that the
# jobs finished.
queued() {
  local try
  for try in 1 2 3; do
    squeue -h --name=cablespace -o %F 2>/dev/null && return
    sleep 1
  done
  die "cannot reach the Slurm controller (squeue failed 3 times; SLURM_CONF=${SLURM_CONF:-unset})"
}
if [ -f "$out/logs/job-id" ]; then
  last=$(cat "$out/logs/job-id")
  q=$(queued) || exit 1
  if grep -qx "$last" <<< "$q"; then
    die "job $last is still queued or running for $out: wait for it, or \`scancel $last\`, then rerun"
  fi
fi

# Validate the study, choose the shard count, find the unfinished shards.
if ! plan=$("$bin" batch "$study" --out "$out" --plan 1); then
  [ $created = 0 ] || rm -rf "$out"
  exit 2
fi
variants=$(echo "$plan" | awk '/^variants/ {print $2}')
shards=${SHARDS:-$(( (variants + 7) / 8 ))}
[ "$shards" -ge 1 ] || shards=1
[ "$shards" -le $max_shards ] || shards=$max_shards
[ "$shards" -le "$variants" ] || shards=$variants
todo=$("$bin" batch "$study" --out "$out" --plan "$shards" | sed -n 's/^incomplete *//p')
# The merge rewrites them; until then they would belong to an older run.
rm -f "$out/results.csv" "$out/results.json"

mkdir -p "$out/logs"
if [ -n "$todo" ]; then
  array=$(echo "$todo" | tr ' ' ',')
  for i in $todo; do rm -f "$out/logs/task-$i.exit" "$out/logs/task-$i.job-id"; done
  echo "study $(basename "$study"): $variants variants in $shards shards; submitting array tasks $array"
  t0=$(date +%s%N)
  # The task records its own job id and its exit code: accounting may be off
  # (no sacct). NODEVICE_SELECT=1 silences Mesa's device-select layer.
  job=$(sbatch --parsable --array="$array" --job-name="cablespace" \
    --output="$out/logs/task-%a.log" "$@" \
    --wrap "echo \$SLURM_JOB_ID > \"$out/logs/task-\$SLURM_ARRAY_TASK_ID.job-id\"; export NODEVICE_SELECT=1; \"$bin\" batch \"$study\" --shard \$SLURM_ARRAY_TASK_ID/$shards --out \"$out\" --backend \"$backend\" --quiet; rc=\$?; echo \$rc > \"$out/logs/task-\$SLURM_ARRAY_TASK_ID.exit\"; exit \$rc")
  job=${job%%;*}
  echo "$job" > "$out/logs/job-id"
  # Poll the queue (sbatch --wait backs off to tens of seconds).
  while :; do
    q=$(queued) || exit 1
    grep -qx "$job" <<< "$q" || break
    sleep 0.2
  done
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  echo "array job $job finished in $((ms / 1000)).$(printf %03d $((ms % 1000))) s"
  failed=0
  for i in $todo; do
    rc=$(cat "$out/logs/task-$i.exit" 2>/dev/null || echo "none")
    if [ "$rc" != 0 ]; then
      failed=1
      # The task's own job id (what its log names), once it has started.
      tjob="job $(cat "$out/logs/task-$i.job-id" 2>/dev/null)" || tjob="array job $job"
      if [ "$rc" = none ]; then
        echo "task $i ($tjob) was cancelled or killed (no exit status recorded); log: $out/logs/task-$i.log" >&2
      else
        echo "task $i ($tjob) failed (exit $rc); log: $out/logs/task-$i.log" >&2
      fi
      # A task cancelled before it started has no log.
      [ ! -f "$out/logs/task-$i.log" ] || tail -n 5 "$out/logs/task-$i.log" | sed 's/^/    /' >&2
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
