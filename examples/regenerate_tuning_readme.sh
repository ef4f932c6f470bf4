#!/usr/bin/env bash
# Regenerates the simulated tuning figures of tuning/README.md ("On the
# simulator"), written between the README's markers (examples/regenerate_common.sh):
#   block walker-noise   the cost's noise per rollout at the TC and AC20, both
#                        compliant terrains, both time normalisations, λ_L
#                        weighted or not (build/bench/tuning_walker_noise_bench 5 200:
#                        40 rollouts of 200 strides, about 5 CPU minutes)
#   block sim-tuning     `ankletune tune examples/tune_simulated.toml -j 2`:
#                        tuned set and fresh-seed costs of tuned, TC, AC10-20 per
#                        terrain (2 × 30 evaluations × 2 seeds + 3 fresh seeds ×
#                        5 settings; about 11 min on two cores, 22 CPU minutes);
#                        also README.md's block tuning-outcome (the same, one sentence)
# Usage: examples/regenerate_tuning_readme.sh [OUT_DIR] [noise|tuning|both|pending]
#   (default out/tuning_readme, both). `pending` runs nothing: it writes into
#   the tuning blocks that they are not measured on this version (for a change
#   that invalidates them when the 22 CPU minutes cannot be spent at once). ANKLETUNE=path/to/ankletune (default:
#   the Release build); NOISE_BENCH (default build/bench/tuning_walker_noise_bench).
# Run it after a change to sim/, gait/ or the cost and commit tuning/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
source examples/regenerate_common.sh
out=${1:-out/tuning_readme}
what=${2:-both}
bin=$(ankletune_binary)
mkdir -p "$out"
script=examples/regenerate_tuning_readme.sh

if [ "$what" = pending ]; then
  {
    echo "Not measured on this version of the walker and the stride rule: run"
    echo "\`examples/regenerate_tuning_readme.sh OUT tuning\` (about 22 CPU minutes) to"
    echo "write the table here. The last table measured, on an earlier walker and"
    echo "fixed fresh seeds, is in the git history of tuning/README.md."
  } > "$out/sim-tuning.md"
  {
    echo "not measured on this version (\`examples/regenerate_tuning_readme.sh OUT"
    echo "tuning\`, about 22 CPU minutes, writes the outcome here)."
  } > "$out/tuning-outcome.md"
  write_generated_block tuning/README.md "$script" sim-tuning "$out/sim-tuning.md"
  write_generated_block README.md "$script" tuning-outcome "$out/tuning-outcome.md"
  exit 0
fi

if [ "$what" = noise ] || [ "$what" = both ]; then
  bench=${NOISE_BENCH:-build/bench/tuning_walker_noise_bench}
  [ -x "$bench" ] || { echo "$bench: not built (cmake --build build --target tuning_walker_noise_bench)" >&2; exit 1; }
  start=$(date +%s)
  "$bench" 5 200 > "$out/noise_table.md"
  seconds=$(( $(date +%s) - start ))
  {
    echo "The cost's noise per rollout, SD over seeds 1000-1004 (5 rollouts of 200"
    echo "strides each, the reference the TC mean over the same seeds, no"
    echo "regularisation; \`build/bench/tuning_walker_noise_bench 5 200\`, $seconds s):"
    echo
    cat "$out/noise_table.md"
    echo
    /usr/bin/python3 - "$out/noise_table.md" <<'EOF'
import sys
sd = {"λ_L 0": [], "λ_L weighted": []}
for line in open(sys.argv[1], encoding="utf-8"):
    c = [x.strip() for x in line.strip().strip("|").split("|")]
    if len(c) == 6 and c[2] in sd:
        sd[c[2]] += [float(c[3]), float(c[4])]
print("SD per rollout with λ_L unweighted %.3f-%.3f, with λ_L weighted %.3f-%.3f." % (
    min(sd["λ_L 0"]), max(sd["λ_L 0"]), min(sd["λ_L weighted"]), max(sd["λ_L weighted"])))
EOF
  } > "$out/walker-noise.md"
  write_generated_block tuning/README.md "$script" walker-noise "$out/walker-noise.md"
fi

if [ "$what" = tuning ] || [ "$what" = both ]; then
  # A new directory each time: evaluations of an earlier walker must not be
  # resumed. REUSE=1 rewrites the text from the newest finished run in OUT.
  last=$(ls -td "$out"/tune_simulated.*/ 2>/dev/null | head -1 || true)
  if [ -n "${REUSE:-}" ] && [ -n "$last" ] && [ -f "$last/result.json" ] && [ -f "${last%/}.seconds" ]; then
    run=${last%/}
    seconds=$(cat "$run.seconds")
  else
    run=$(mktemp -d "$out/tune_simulated.XXXXXX")
    start=$(date +%s)
    "$bin" tune examples/tune_simulated.toml --out "$run" -j 2 > "$run.txt"
    seconds=$(( $(date +%s) - start ))
    echo "$seconds" > "$run.seconds"
  fi
  /usr/bin/python3 - "$run/result.json" "$seconds" "$out/sim-tuning.md" <<'EOF'
import json, sys
path, seconds, dest = sys.argv[1:4]
r = json.load(open(path))
stats0 = next(iter(r["runs"][0]["fresh_seed_statistics"].values()))
n_fresh = stats0["cost"]["tuned"]["n"]
lines = ["`ankletune tune examples/tune_simulated.toml -j 2` (%s s on this machine; %d fresh" % (seconds, n_fresh),
         "seeds %s drawn from the job key %s; cost on them as mean ± standard error," % (
             ", ".join(str(s) for s in r["runs"][0]["fresh_seeds"]), r["fresh_seed_key"]),
         "lower is more stable, each seed against the tuning seeds' TC; differences:",
         "%s):" % stats0["test"], "",
         "| terrain | tuned K_d / K / B_d | tuned | TC | AC10 | AC15 | AC20 |",
         "|---|---|---:|---:|---:|---:|---:|"]
keys = ("tuned", "tc", "ac10", "ac15", "ac20")
sentences = []
for run in r["runs"]:
    o = run["optimum"]
    terrain = " + ".join("%s kN/m" % t for t in run["terrains"])
    for name, st in run["fresh_seed_statistics"].items():
        c = st["cost"]
        lines.append("| %s | %.2f / %.3f / %.3g | %s |" % (
            "%s kN/m" % name, o["K_d_nm_per_deg"], o["K"], o["B_d_nms_per_deg"],
            " | ".join("%.3f ± %.3f" % (c[k]["mean"], c[k]["se"]) for k in keys)))
        falls = run.get("tuned_falls_on_fresh_seeds", 0)
        sentences.append("%s kN/m: the tuned set %s%s" % (
            name, "; ".join(st["summary"]), ", %d falls on fresh seeds" % falls if falls else ""))
lines.append("")
lines += ["- " + x + "." for x in sentences]
open(dest, "w", encoding="utf-8").write("\n".join(lines) + "\n")
# README.md's "Known limits": the outcome in one sentence.
outcome = []
for run in r["runs"]:
    o = run["optimum"]
    for name, st in run["fresh_seed_statistics"].items():
        outcome.append("on %s kN/m the tuned set (K_d %.2f N·m/deg, K %.3f, B_d %.3g N·m·s/deg) %s" % (
            name, o["K_d_nm_per_deg"], o["K"], o["B_d_nms_per_deg"], ", ".join(st["summary"])))
import textwrap
text = "On %d fresh seeds (paired t-test, two-sided): %s." % (n_fresh, "; ".join(outcome))
open(dest.replace("sim-tuning", "tuning-outcome"), "w", encoding="utf-8").write(
    "\n".join(textwrap.wrap(text, 76, break_on_hyphens=False, break_long_words=False)) + "\n")
EOF
  write_generated_block tuning/README.md "$script" sim-tuning "$out/sim-tuning.md"
  write_generated_block README.md "$script" tuning-outcome "$out/tuning-outcome.md"
fi
