#!/usr/bin/env python3
"""Flash and RAM of a firmware ELF by origin, from its GNU ld map file.

    footprint.py build-firmware/push_replay.map

Sums the input sections the linker placed (after --gc-sections) by where
they came from: controllers/ (libcontrollers.a), this folder's runtime
(startup, semihosting, ...), the program's own objects, newlib-nano
(libc_nano.a, libm.a), libgcc / libstdc++ support. Flash = .isr_vector,
.text, .rodata, .ARM.exidx, .init_array, .data (its load image); RAM =
.data, .bss, .stack; NV = .nv_slots (the CAN receiver's image slots in the
flash region, written at run time, not part of the loaded image).
"""
import re
import sys

RUNTIME = ("startup", "semihosting", "stack_paint", "cycle_counter", "command_line", "host_file")


def origin(obj):
    if "libcontrollers.a" in obj:
        return "controllers/"
    if "libc_nano.a" in obj or "libc.a" in obj or "libm.a" in obj:
        return "newlib-nano (libc, libm)"
    if "libgcc" in obj or "libstdc++" in obj or "libsupc++" in obj:
        return "libgcc/libstdc++"
    if "runtime.dir" in obj and any(r in obj for r in RUNTIME):
        return "startup/runtime (firmware/)"
    if obj.strip() == "" or "linker stubs" in obj:
        return "linker"
    if "boot_parameter_set" in obj:
        return "compiled-in parameter set (kImage)"
    return "program (firmware/*_main, replay)"


def main(path):
    flash, ram, nv = {}, {}, {}
    out_section = None
    pending = None
    in_memory_map = False
    same_line = re.compile(r"^ (\S+)\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
    name_only = re.compile(r"^ (\S+)\s*$")
    continued = re.compile(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
    for line in open(path, encoding="utf-8", errors="replace"):
        line = line.rstrip("\n")
        if line.startswith("Linker script and memory map"):
            in_memory_map = True
            continue
        if not in_memory_map:
            continue
        m = re.match(r"^(\.[A-Za-z_.]+)(\s|$)", line)
        if m:
            out_section = m.group(1)
            pending = None
            continue
        entry = None
        m = same_line.match(line)
        if m:
            entry = (m.group(1), int(m.group(3), 16), m.group(4))
        elif pending is not None and continued.match(line):
            c = continued.match(line)
            entry = (pending, int(c.group(2), 16), c.group(3))
        pending = None
        if entry is None:
            m = name_only.match(line)
            if m and not m.group(1).startswith("*("):
                pending = m.group(1)
            continue
        name, size, obj = entry
        if size == 0 or name.startswith((".debug", ".comment", ".ARM.attributes")):
            continue
        o = "alignment fill" if name == "*fill*" else origin(obj)
        if out_section in (".isr_vector", ".text", ".ARM.exidx", ".data"):
            flash[o] = flash.get(o, 0) + size
        if out_section in (".data", ".bss"):
            ram[o] = ram.get(o, 0) + size
        if out_section == ".nv_slots":
            nv[o] = nv.get(o, 0) + size
    stack = 0
    for line in open(path, encoding="utf-8", errors="replace"):
        m = re.match(r"^\s+0x[0-9a-f]+\s+__stack_size__ = 0x([0-9a-f]+)", line)
        if m:
            stack = int(m.group(1), 16)
    if stack:
        ram["main stack (linker script)"] = stack
    print(f"{'origin':34s} {'flash B':>9s} {'RAM B':>9s} {'NV B':>9s}")
    keys = set(flash) | set(ram) | set(nv)
    for o in sorted(keys, key=lambda k: -(flash.get(k, 0) + ram.get(k, 0) + nv.get(k, 0))):
        print(f"{o:34s} {flash.get(o, 0):9d} {ram.get(o, 0):9d} {nv.get(o, 0):9d}")
    print(f"{'total':34s} {sum(flash.values()):9d} {sum(ram.values()):9d} {sum(nv.values()):9d}")


if __name__ == "__main__":
    main(sys.argv[1])
