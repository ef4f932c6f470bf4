#!/usr/bin/env bash
# The firmware tests (tests/firmware/CMakeLists.txt registers each step):
#   firmware_test.sh build   WORK SRC ANKLETUNE PUSH_TOOL
#       exports the boot set as a C header with `ankletune export --format
#       header`, records a push of a tuned set with `ankletune push --iface
#       sim --log`, and builds firmware/ with cmake/arm-none-eabi.cmake
#   firmware_test.sh golden  WORK GOLDEN_TOOL
#       records the golden trajectories on the host, replays them in QEMU,
#       compares bit for bit
#   firmware_test.sh push    WORK PUSH_TOOL MUTATION
#       replays the recorded push (MUTATION: none, drop-segment, flip-segment,
#       flip-commit, truncate) through the device side in QEMU and checks it
#   firmware_test.sh budget  WORK GOLDEN_TOOL
#       runs step_cost.elf under -icount on recorded golden inputs: every
#       scenario's worst Step() must stay within the instruction budget
#   firmware_test.sh no-heap WORK SRC
#       builds heap_probe.elf, which calls malloc and new: the link must fail
# QEMU runs under a timeout and reports the firmware's exit status through
# semihosting (SYS_EXIT_EXTENDED).
set -euo pipefail

qemu_timeout_s=120
step="$1"
work="$2"

# Worst stack depth the firmware may reach (16 KiB reserved, mps2_an500.ld):
# the painted high-water mark it prints must stay below this.
stack_limit_bytes=4096

# Goals of the issue: a controller step within 2 000 instructions (a 1 kHz
# loop on a 200 MHz Cortex-M7 spends <= 1 % in it), the device's controllers/
# RAM (controller, CAN receiver and hooks, their statics, stack) within
# 32 KiB. Instruction counts under -icount are deterministic (no timing).
step_budget_instructions=2000
ram_budget_bytes=32768

check_ram() {  # LOG MAP: PushReplayDevice + controllers/ statics + stack
  local device stack statics total
  device=$(sed -n 's/.*sizeof PushReplayDevice \([0-9]*\).*/\1/p' "$1" | tail -1)
  stack=$(sed -n 's/.*stack high-water bytes \([0-9]*\).*/\1/p' "$1" | tail -1)
  statics=$(/usr/bin/python3 "$(dirname "$0")/../../firmware/footprint.py" "$2" |
    awk '$1 == "controllers/" { print $3 }')
  [ -n "$device" ] && [ -n "$stack" ] && [ -n "$statics" ] ||
    { echo "firmware_test: RAM figures missing" >&2; return 1; }
  total=$((device + statics + stack))
  echo "device RAM: $device (objects) + $statics (controllers/ statics) + $stack (stack) = $total bytes (limit $ram_budget_bytes)"
  [ "$total" -le "$ram_budget_bytes" ]
}

check_stack() {  # LOG
  local used
  used=$(sed -n 's/.*stack high-water bytes \([0-9]*\).*/\1/p' "$1" | tail -1)
  [ -n "$used" ] || { echo "firmware_test: no stack high-water mark reported" >&2; return 1; }
  echo "stack high-water mark: $used bytes (limit $stack_limit_bytes)"
  [ "$used" -le "$stack_limit_bytes" ]
}

run_qemu() {  # ELF ARGS...
  local elf="$1"
  shift
  local semi="enable=on,target=native,arg=$(basename "$elf" .elf)"
  for a in "$@"; do semi+=",arg=$a"; done
  local status=0
  timeout "$qemu_timeout_s" qemu-system-arm -M mps2-an500 -nographic -monitor none -serial none \
    -semihosting-config "$semi" -kernel "$elf" || status=$?
  if [ "$status" -eq 124 ]; then
    echo "firmware_test: $(basename "$elf") did not finish within ${qemu_timeout_s} s" >&2
  elif [ "$status" -ne 0 ]; then
    echo "firmware_test: $(basename "$elf") exited with status $status" >&2
  fi
  return "$status"
}

case "$step" in
  build)
    src="$3"; ankletune="$4"; push_tool="$5"
    for tool in arm-none-eabi-g++ qemu-system-arm; do
      command -v "$tool" >/dev/null || { echo "firmware_test: $tool missing: run scripts/setup" >&2; exit 1; }
    done
    rm -rf "$work" && mkdir -p "$work" && cd "$work"
    "$push_tool" default-set boot.bin
    "$ankletune" export boot.bin --format header --out boot_set.h
    "$ankletune" export boot.bin --format bin --kd 20 --bd 0.05 --set-id 7 --generation 2 \
      --out tuned.bin
    "$ankletune" push tuned.bin --iface sim --log push.log --quiet
    generator=()
    command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
    launcher=()
    command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
    cmake -S "$src/firmware" -B build "${generator[@]}" "${launcher[@]}" \
      -DCMAKE_TOOLCHAIN_FILE="$src/cmake/arm-none-eabi.cmake" \
      -DANKLETUNE_FIRMWARE_PARAMETER_HEADER="$work/boot_set.h" >/dev/null
    cmake --build build -j2
    ;;
  golden)
    tool="$3"
    cd "$work"
    "$tool" record golden_in.bin golden_expected.bin
    run_qemu build/golden_replay.elf golden_in.bin golden_out.bin 2>&1 | tee golden_qemu.log
    check_stack golden_qemu.log
    "$tool" compare golden_in.bin golden_expected.bin golden_out.bin
    ;;
  push)
    tool="$3"; mutation="$4"
    cd "$work"
    "$tool" prepare push.log boot.bin "$mutation" "push_in_$mutation.bin"
    run_qemu build/push_replay.elf "push_in_$mutation.bin" "answers_$mutation.bin" \
      "steps_$mutation.bin" "summary_$mutation.bin" 2>&1 | tee "push_qemu_$mutation.log"
    check_stack "push_qemu_$mutation.log"
    check_ram "push_qemu_$mutation.log" build/push_replay.map
    "$tool" check push.log boot.bin tuned.bin "$mutation" "push_in_$mutation.bin" \
      "answers_$mutation.bin" "steps_$mutation.bin" "summary_$mutation.bin"
    ;;
  budget)
    tool="$3"
    cd "$work"
    "$tool" record budget_in.bin budget_expected.bin
    local_semi="enable=on,target=native,arg=step_cost,arg=budget_in.bin"
    status=0
    timeout "$qemu_timeout_s" qemu-system-arm -M mps2-an500 -nographic -monitor none -serial none \
      -icount shift=7,align=off -semihosting-config "$local_semi" -kernel build/step_cost.elf \
      > step_cost.log 2>&1 || status=$?
    cat step_cost.log
    [ "$status" -eq 0 ] || { echo "firmware_test: step_cost.elf exited with status $status" >&2; exit 1; }
    awk -v limit="$step_budget_instructions" '
      $1 == "step" && $3 == "max_instructions" { n++; if ($4 + 0 > limit) { bad++; print "over budget: " $2 " " $4 } }
      END { if (n < 16) { print "firmware_test: only " n " scenarios measured"; exit 1 }
            if (bad) exit 1
            print "all " n " scenarios within " limit " instructions per step" }' step_cost.log
    ;;
  no-heap)
    src="$3"
    cd "$work"
    rm -rf build-heap-probe
    launcher=()
    command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
    cmake -S "$src/firmware" -B build-heap-probe "${launcher[@]}" \
      -DCMAKE_TOOLCHAIN_FILE="$src/cmake/arm-none-eabi.cmake" \
      -DANKLETUNE_FIRMWARE_HEAP_PROBE=ON >/dev/null
    if cmake --build build-heap-probe --target heap_probe > heap_probe.log 2>&1; then
      echo "firmware_test: heap_probe.elf linked although it calls malloc and new" >&2
      exit 1
    fi
    grep -q "undefined reference to \`__wrap_malloc'" heap_probe.log
    grep -q "undefined reference to \`__wrap__Znwj'" heap_probe.log
    echo "heap_probe.elf refused at link time: malloc and operator new are poisoned"
    ;;
  *)
    echo "firmware_test: unknown step '$step'" >&2
    exit 2
    ;;
esac
