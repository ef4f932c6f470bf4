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
  # A new directory each time: evaluations of an earlier walker must not be resumed.
  run=$(mktemp -d "$out/tune_simulated.XXXXXX")
  start=$(date +%s)
  "$bin" tune examples/tune_simulated.toml --out "$run" -j 2 > "$run.txt"
  seconds=$(( $(date +%s) - start ))
  /usr/bin/python3 - "$run/result.json" "$seconds" "$out/sim-tuning.md" <<'EOF'
import json, sys
path, seconds, dest = sys.argv[1:4]
r = json.load(open(path))
lines = ["`ankletune tune examples/tune_simulated.toml -j 2` (%s s on this machine; fresh" % seconds,
         "seeds %s drawn from the job key %s; costs on them, lower is more" % (
             ", ".join(str(s) for s in r["runs"][0]["fresh_seeds"]), r["fresh_seed_key"]),
         "stable, TC 3 by construction):", "",
         "| terrain | tuned K_d / K / B_d | tuned | TC | AC10 | AC15 | AC20 |",
         "|---|---|---:|---:|---:|---:|---:|"]
margins = []
for run in r["runs"]:
    o, c = run["optimum"], run["cost"]
    terrain = " + ".join("%s kN/m" % t for t in run["terrains"])
    lines.append("| %s | %.2f / %.3f / %.3g | %.3f | %.3f | %.3f | %.3f | %.3f |" % (
        terrain, o["K_d_nm_per_deg"], o["K"], o["B_d_nms_per_deg"], c["tuned"], c["tc"],
        c["ac10"], c["ac15"], c["ac20"]))
    best = min(("tc", "ac10", "ac15", "ac20"), key=lambda k: c[k])
    margins.append((terrain, c[best] - c["tuned"], best.upper(),
                    run.get("tuned_falls_on_fresh_seeds", 0)))
lines.append("")
lines.append("Tuned minus the best reference: " + "; ".join(
    "%s %+.3f against %s%s" % (t, -m, b, ", %d falls on fresh seeds" % f if f else "")
    for t, m, b, f in margins) + ".")
open(dest, "w", encoding="utf-8").write("\n".join(lines) + "\n")
# README.md's "Known limits": the outcome in one sentence.
outcome = []
for run in r["runs"]:
    o, c = run["optimum"], run["cost"]
    best = min(("tc", "ac10", "ac15", "ac20"), key=lambda k: c[k])
    d = c["tuned"] - c[best]
    outcome.append("on %s the tuned set (K_d %.2f N·m/deg, K %.3f, B_d %.3g N·m·s/deg) %s %s, the "
                   "best of the TC and the paper's AC10, AC15 and AC20, by %.3f (cost %.3f against %.3f)" % (
                       " + ".join("%s kN/m" % t for t in run["terrains"]), o["K_d_nm_per_deg"], o["K"],
                       o["B_d_nms_per_deg"], "beats" if d < 0 else "loses to", best.upper(), abs(d),
                       c["tuned"], c[best]))
import textwrap
text = "Fresh seeds %s: %s." % (", ".join(str(x) for x in r["runs"][0]["fresh_seeds"]), "; ".join(outcome))
open(dest.replace("sim-tuning", "tuning-outcome"), "w", encoding="utf-8").write(
    "\n".join(textwrap.wrap(text, 76, break_on_hyphens=False, break_long_words=False)) + "\n")
EOF
  write_generated_block tuning/README.md "$script" sim-tuning "$out/sim-tuning.md"
  write_generated_block README.md "$script" tuning-outcome "$out/tuning-outcome.md"
fi
