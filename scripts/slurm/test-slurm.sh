#!/usr/bin/env bash
# The Slurm tests (run by scripts/test.sh): a real single-node cluster runs
# the paper's mast-height study as a job array; the merged results must equal
# a local `cablespace batch` row for row; a failing array task is reported
# by name and log, and a rerun completes only its shard; a second submit into
# the same OUT while the first runs is refused.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${CABLESPACE:-$PWD/target/release/cablespace}
[ -x "$bin" ] || cargo build --release --quiet
export NODEVICE_SELECT=1 CABLESPACE_BACKEND=cpu
# Always a cluster of its own (own munged and ports): one already running,
# e.g. in the default directory, is left alone.
export CABLESPACE_SLURM_DIR=$(mktemp -d /tmp/cablespace-slurm-test.XXXXXX)
export SLURM_CONF=$CABLESPACE_SLURM_DIR/slurm.conf
tmp=$(mktemp -d /tmp/cablespace-slurm-out.XXXXXX)
study=$PWD/assets/studies/mast-height.toml
passed=0 failed=0

cleanup() {
  scripts/slurm/cluster.sh stop >/dev/null || true
  rm -rf "$tmp" "$CABLESPACE_SLURM_DIR"
}
trap cleanup EXIT

# The rows of results.json, without what may differ between runs.
same_results() {
  python3 - "$1" "$2" <<'PY'
import json, sys
def rows(d):
    rows = json.load(open(f"{d}/results.json"))
    for r in rows:
        r.pop("elapsed_s"); r.pop("backend"); r.pop("files"); r.pop("points_per_second")
    return rows
a, b = rows(sys.argv[1]), rows(sys.argv[2])
if a != b:
    print(f"results differ: {len(a)} vs {len(b)} rows")
    for x, y in zip(a, b):
        if x != y:
            print("first differing row:", x["variant"]); break
    sys.exit(1)
print(f"{len(a)} rows identical")
PY
}

check() { # name command...
  local name=$1; shift
  if "$@"; then echo "test slurm::$name ... ok"; passed=$((passed + 1)); else echo "test slurm::$name ... FAILED"; failed=$((failed + 1)); fi
}

scripts/slurm/cluster.sh start
"$bin" batch "$study" --backend cpu --quiet --out "$tmp/local"

array_equals_local_batch() {
  local t0 ms
  t0=$(date +%s%N)
  SHARDS=4 scripts/slurm/submit-study.sh "$study" "$tmp/array"
  ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  [ "$(ls "$tmp"/array/shard-*-of-4.json | wc -l)" = 4 ] || { echo "expected 4 shard files"; return 1; }
  echo "29 variants as 4 array tasks: ${ms} ms end to end"
  same_results "$tmp/local" "$tmp/array"
}

failing_task_is_named_and_rerun_completes_it() {
  local out=$tmp/failing hash log
  "$bin" batch "$study" --out "$out" --plan 4 >/dev/null
  # Variant 5 belongs to shard 1: block its directory with a file.
  hash=$(python3 -c "import json,sys; print(json.load(open('$out/study.json'))['variants'][5]['hash'])")
  mkdir -p "$out/variants" && echo blocked > "$out/variants/$hash"
  log=$tmp/failing.log
  if SHARDS=4 scripts/slurm/submit-study.sh "$study" "$out" > "$log" 2>&1; then
    echo "submit-study.sh succeeded with a failing task"; cat "$log"; return 1
  fi
  grep -q "task 1 (job [0-9]*) failed (exit 2); log: $out/logs/task-1.log" "$log" || { echo "failure not reported:"; cat "$log"; return 1; }
  for i in 0 2 3; do [ -f "$out/shard-$i-of-4.json" ] || { echo "shard $i lost"; return 1; }; done
  [ ! -f "$out/results.json" ] || { echo "results written despite a failed task"; return 1; }
  rm "$out/variants/$hash"
  SHARDS=4 scripts/slurm/submit-study.sh "$study" "$out" > "$log" 2>&1 || { cat "$log"; return 1; }
  grep -q "submitting array tasks 1$" "$log" || { echo "rerun did not submit only task 1:"; cat "$log"; return 1; }
  same_results "$tmp/local" "$out"
}

second_submit_into_one_out_is_refused() {
  local out=$tmp/twice log=$tmp/twice.log pid
  SHARDS=4 scripts/slurm/submit-study.sh "$study" "$out" > "$log" 2>&1 &
  pid=$!
  for _ in $(seq 100); do [ -s "$out/logs/job-id" ] && break; sleep 0.1; done
  if SHARDS=4 scripts/slurm/submit-study.sh "$study" "$out" > "$log.2" 2>&1; then
    echo "a second submit ran beside the first"; cat "$log.2"; return 1
  fi
  grep -q "another submit-study.sh is running for $out" "$log.2" || { echo "not refused:"; cat "$log.2"; return 1; }
  wait $pid || { cat "$log"; return 1; }
  same_results "$tmp/local" "$out"
}

check array_equals_local_batch array_equals_local_batch
check failing_task_is_named_and_rerun_completes_it failing_task_is_named_and_rerun_completes_it
check second_submit_into_one_out_is_refused second_submit_into_one_out_is_refused

echo "slurm: $passed passed, $failed failed"
[ "$failed" = 0 ]
