#!/usr/bin/env bash
# Regenerates the issue-21 figures in sim/README.md ("Status against issue
# 21") from examples/sim_status and examples/sim_findings (seed 1, 200
# strides, the 12 controller x terrain cells), written between the README's
# markers (examples/regenerate_common.sh):
#   block status-walker   sim_status with the default calibration
#   block status-healthy  sim_status --healthy (the healthy reference on the
#                         walker's phase map)
#   block status-healthy-pre-swing  sim_status --healthy --pre-swing (and the
#                         walker with a person's pre-swing knee flexion)
#   block phase-map-pre-swing       the TC's phase map per cell of that run
#   block status-healthy-terminal-swing  sim_status --healthy --pre-swing
#                         --terminal-swing (and the swing knee extended
#                         before the strike)
#   block phase-map-terminal-swing  the TC's phase map per cell of that run
#   block energetics      examples/ankle_energetics with the options of
#                         status-healthy-terminal-swing: the person's (Moore
#                         et al. 2015) ankle work per stride beside each cell's
#   block energetics-curves  its power, moment and angle every 2 % of the
#                         stride: the person, TC rigid and AC15 rigid
#   block status-own-belt sim_status --own-belt (each foot on its own belt)
#   block status-healthy-terminal-swing-own-belt  sim_status --healthy
#                         --pre-swing --terminal-swing --own-belt
#   block findings-qs-own-belt  sim_findings --own-belt: its quasi-stiffness
#   block phase-map       the TC's phase map per cell (default calibration)
#   block findings-qs     sim_findings: quasi-stiffness over 20-85 % stance
#   block findings-mos    sim_findings: MOS per side, the AC's effect's sign
# Usage: examples/regenerate_sim_issue21.sh [OUT_DIR]   (default out/sim_issue21)
#   BUILD=build dir holding examples/sim_status and sim_findings (default build);
#   REUSE=1 rewrites the blocks from the outputs already in OUT_DIR.
# Cost: 84 simulations of up to 200 strides and 24 analyses, about 11 CPU min.
set -euo pipefail
cd "$(dirname "$0")/.."
source examples/regenerate_common.sh
out=${1:-out/sim_issue21}
build=${BUILD:-build}
mkdir -p "$out"
if [[ "${REUSE:-0}" != 1 ]]; then
  "$build/examples/sim_status" 200 1 > "$out/status_walker.txt"
  "$build/examples/sim_status" 200 1 --healthy > "$out/status_healthy.txt" 2>/dev/null
  "$build/examples/sim_status" 200 1 --healthy --pre-swing > "$out/status_healthy_pre_swing.txt" 2>/dev/null
  "$build/examples/sim_status" 200 1 --healthy --pre-swing --terminal-swing \
      > "$out/status_healthy_terminal_swing.txt" 2>/dev/null
  "$build/examples/sim_status" 200 1 --own-belt > "$out/status_own_belt.txt" 2>/dev/null
  "$build/examples/sim_status" 200 1 --healthy --pre-swing --terminal-swing --own-belt \
      > "$out/status_healthy_terminal_swing_own_belt.txt" 2>/dev/null
  "$build/examples/sim_findings" 200 1 > "$out/findings.txt"
  "$build/examples/sim_findings" 200 1 --own-belt > "$out/findings_own_belt.txt"
  "$build/examples/ankle_energetics" 200 1 --healthy --pre-swing --terminal-swing \
      TC:rigid AC10:rigid AC15:rigid AC20:rigid TC:63 AC10:63 AC15:63 AC20:63 TC:25 AC10:25 AC15:25 AC20:25 \
      > "$out/energetics.txt" 2>/dev/null
fi
script=examples/regenerate_sim_issue21.sh
readme=sim/README.md
grep '^|' "$out/status_walker.txt" > "$out/status-walker.md"
grep '^|' "$out/status_healthy.txt" > "$out/status-healthy.md"
grep '^|' "$out/status_healthy_pre_swing.txt" > "$out/status-healthy-pre-swing.md"
grep '^- ' "$out/status_walker.txt" | sed 's/^/  /' > "$out/phase-map.md"
grep '^- ' "$out/status_healthy_pre_swing.txt" | sed 's/^/  /' > "$out/phase-map-pre-swing.md"
grep '^|' "$out/status_healthy_terminal_swing.txt" > "$out/status-healthy-terminal-swing.md"
grep '^- ' "$out/status_healthy_terminal_swing.txt" | sed 's/^/  /' > "$out/phase-map-terminal-swing.md"
grep '^|' "$out/energetics.txt" > "$out/energetics.md"
# The person (columns 2), TC rigid (3) and AC15 rigid (5) of the 2 % table.
awk -F' [|] ' '/^% stride/{on=1; print "| % stride | person P W/kg, M N·m/kg, angle deg | TC rigid | AC15 rigid |"; print "|---|---|---|---|"; next}
               on&&/^ *[0-9]+ [|]/{gsub(/^ +/, "", $1); print "| " $1 " | " $2 " | " $3 " | " $5 " |"}' \
    "$out/energetics.txt" > "$out/energetics-curves.md"
grep '^|' "$out/status_own_belt.txt" > "$out/status-own-belt.md"
grep '^|' "$out/status_healthy_terminal_swing_own_belt.txt" > "$out/status-healthy-terminal-swing-own-belt.md"
awk '/^\| cell \| 20 %/{on=1} on&&/^\|/{print "  " $0} on&&!/^\|/{on=0}' "$out/findings.txt" > "$out/findings-qs.md"
awk '/^\| cell \| MOS_ML/{on=1} on&&/^\|/{print "  " $0} on&&!/^\|/{on=0}' "$out/findings.txt" > "$out/findings-mos.md"
awk '/^\| cell \| 20 %/{on=1} on&&/^\|/{print "  " $0} on&&!/^\|/{on=0}' "$out/findings_own_belt.txt" \
    > "$out/findings-qs-own-belt.md"
for block in status-walker status-healthy status-healthy-pre-swing status-healthy-terminal-swing \
             energetics energetics-curves phase-map phase-map-pre-swing phase-map-terminal-swing findings-qs findings-mos \
             status-own-belt status-healthy-terminal-swing-own-belt findings-qs-own-belt; do
  write_generated_block "$readme" "$script" "$block" "$out/$block.md"
done
