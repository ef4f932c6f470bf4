#!/usr/bin/env bash
# The 8-seeds-per-evaluation walker measurement (issue 22): the paper-scale job
# with 8 seeds per evaluation, 8 candidates per iteration, 16 fresh seeds and
# λ_L weighted, once per time normalisation (stride, run). Prints, per job, the
# wall time and the summary's fresh-seed statistics (the tuned set's paired
# difference to TC and AC10/15/20 per terrain, ± SE, p).
# A killed run is resumed where it stopped when the script is run again with
# the same OUT (the job's checkpoints), so its wall time is then only the
# rest's.
#
#   nice -n 19 bench/eight_seed_tuning.sh build/app/ankletune OUT [-j N | mpirun]
set -euo pipefail
if [ $# -lt 2 ] || [ ! -x "$1" ]; then
  echo "usage: bench/eight_seed_tuning.sh ANKLETUNE OUT [-j N | mpirun [RANKS]] (ANKLETUNE: an executable, got '${1:-}')" >&2
  exit 2
fi
bin=$(readlink -f "$1"); out=$2; shift 2
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
echo "commit $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown), $(nproc) cores, $*"
for norm in stride run; do
  dir="$out/$norm"; resume=()
  [ -d "$dir" ] && resume=(--resume)
  t0=$(date +%s.%N); rc=0
  if [ "${1:-}" = "mpirun" ]; then
    mpirun --allow-run-as-root --oversubscribe -n "${2:-3}" "$bin" tune \
        "$here/eight_seed_tuning/tune_8seeds_$norm.toml" --out "$dir" "${resume[@]}" > "$out/$norm.log" 2>&1 || rc=$?
  else
    "$bin" tune "$here/eight_seed_tuning/tune_8seeds_$norm.toml" --out "$dir" "${resume[@]}" "$@" \
        > "$out/$norm.log" 2>&1 || rc=$?
  fi
  t1=$(date +%s.%N)
  printf '%s normalisation: wall %.0f s%s, exit %d\n' "$norm" "$(echo "$t1 - $t0" | bc)" \
      "${resume:+ (resumed)}" "$rc"
  # A stopped job (SIGTERM, exit 75) is resumed by running the script again;
  # the next normalisation waits for it.
  if [ "$rc" -eq 75 ]; then echo "stopped; run the script again to resume"; exit 75; fi
  grep -E "beats|does not beat|loses|tuned|TC" "$out/$norm.log" | tail -20 || true
done
