#!/usr/bin/env bash
# Footprint, stack depth and instructions per controller step of the
# firmware, for BENCHMARKS.md. Needs a test run first (the ELFs and the
# recorded inputs):
#   ctest --test-dir build -L firmware
#   firmware/measure.sh build/test_tmp/firmware
set -euo pipefail
work="$(cd "$1" && pwd)"
here="$(cd "$(dirname "$0")" && pwd)"
cd "$work"
qemu() {  # ELF [-icount] ARGS...
  local elf="$1"; shift
  local extra=()
  if [ "${1:-}" = "-icount" ]; then extra=(-icount shift=7,align=off); shift; fi
  local semi="enable=on,target=native,arg=$(basename "$elf" .elf)"
  for a in "$@"; do semi+=",arg=$a"; done
  timeout 300 qemu-system-arm -M mps2-an500 -nographic -monitor none -serial none \
    "${extra[@]}" -semihosting-config "$semi" -kernel "$elf"
}
echo "== arm-none-eabi-size"
arm-none-eabi-size build/golden_replay.elf build/step_cost.elf build/push_replay.elf
for elf in golden_replay push_replay; do
  echo "== $elf.elf by origin (linker map)"
  /usr/bin/python3 "$here/footprint.py" "build/$elf.map"
done
echo "== largest static stack frames (-fstack-usage), controllers/"
find build/CMakeFiles/controllers.dir -name '*.su' -exec cat {} + |
  sort -t$'\t' -k2 -n -r | head -8 | sed 's/^.*controllers\///'
echo "== step cost (QEMU -icount shift=7, SysTick) and stack painting"
qemu build/step_cost.elf -icount golden_in.bin
echo "== golden replay and push replay stack painting"
qemu build/golden_replay.elf golden_in.bin /dev/null 2>&1 | grep stack || true
qemu build/push_replay.elf push_in_none.bin /dev/null /dev/null /dev/null 2>&1 | grep -v frames || true
