#!/usr/bin/env bash
# Strong scaling of the paper-scale tuning job (examples/tune_simulated.toml:
# 2 terrains, 3 variables, 30 evaluations x 2 seeds, 3 fresh seeds) under a
# real mpirun: rank 0 searches, W = ranks - 1 workers run the rollouts.
# Prints one line per worker count: wall time, load average before/after, and
# whether result.json equals the first run's byte for byte.
#
#   nice -n 10 bench/paper_scale_mpi_scaling.sh build/app/ankletune [W ...]   (default W: 1 2)
#   PIN_CPUS=0 bench/paper_scale_mpi_scaling.sh build/app/ankletune 1   (the run on core 0 alone)
set -euo pipefail
bin=$(readlink -f "$1"); shift
workers=("$@"); [ ${#workers[@]} -gt 0 ] || workers=(1 2)
here=$(cd "$(dirname "$0")/.." && pwd)
job="$here/examples/tune_simulated.toml"
tmp=$(mktemp -d /tmp/ankletune_scaling.XXXXXX)
first=""
echo "commit $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown), $(nproc) cores"
for w in "${workers[@]}"; do
  out="$tmp/w$w"
  load0=$(cut -d' ' -f1 /proc/loadavg)
  t0=$(date +%s.%N)
  # A job whose tuned set falls on a fresh seed still finishes (result.json
  # written, export refused, exit status non-zero): its wall time counts.
  rc=0
  ${PIN_CPUS:+taskset -c "$PIN_CPUS"} mpirun --allow-run-as-root --oversubscribe -n $((w + 1)) \
      "$bin" tune "$job" --out "$out" -q > "$tmp/w$w.log" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  if [ ! -f "$out/result.json" ]; then echo "W=$w failed (exit $rc):"; tail -20 "$tmp/w$w.log"; exit 1; fi
  load1=$(cut -d' ' -f1 /proc/loadavg)
  same="-"
  if [ -n "$first" ]; then
    if cmp -s "$first" "$out/result.json"; then same="identical"; else same="DIFFERENT"; fi
  else
    first="$out/result.json"
  fi
  printf 'W=%d workers (mpirun -n %d%s): wall %.0f s, exit %d, load average %s -> %s, result.json vs first: %s\n' \
      "$w" $((w + 1)) "${PIN_CPUS:+, cpus $PIN_CPUS}" "$(echo "$t1 - $t0" | bc)" "$rc" "$load0" "$load1" "$same"
done
echo "outputs in $tmp"
