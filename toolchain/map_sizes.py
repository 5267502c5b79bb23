#!/usr/bin/env python3
"""Flash and RAM bytes per module from a GNU ld .map file (arm-none-eabi, the tn_add_image -Map output).

Usage: toolchain/map_sizes.py build/stm32f405/bin/tetranav.map [--by-object]

Sums the input sections that were kept in the link (after --gc-sections) by where they came from: a tetranav
library (tn_math, tn_calib, tn_drivers, tn_app), the image's own objects (board, startup, bench), or the
toolchain (libgcc soft-float/division helpers, newlib libc/libm, libstdc++). Flash = .text/.rodata/.data
(initial values) and the vector table; SRAM = .data/.bss in the main SRAM, CCM = .ccmbss (TN_CCM_BSS, the
board's core-coupled RAM; 0 in the QEMU images). --by-object splits libraries into their object files.
A link-time optimised image (-DTETRANAV_LTO=ON) has its modules merged into the link's
partitions: configure with -DTETRANAV_LTO=OFF for the per-module table.
"""
import re
import sys
from collections import defaultdict

FLASH_PREFIXES = (".text", ".rodata", ".isr_vector", ".vectors", ".ARM.exidx", ".ARM.extab", ".init_array",
                  ".preinit_array", ".fini_array", ".init", ".fini", ".glue_7", ".vfp11_veneer", ".v4_bx")
RAM_PREFIXES = (".bss", ".noinit", "COMMON")
CCM_PREFIXES = (".ccm",)


def owner(path, by_object):
    path = path.strip()
    if ".ltrans" in path:  # link-time optimisation: the link's partitions mix every module
        return "lto partitions (all modules)"
    m = re.search(r"lib(tn_[a-z_]+)\.a\(([^)]+)\)", path)
    if m:
        return m.group(1) + ("/" + m.group(2).replace(".cpp.obj", "") if by_object else "")
    m = re.search(r"/(lib[a-z_+]+)(?:_nano)?\.a\(([^)]+)\)", path)
    if m:
        lib = m.group(1)
        return "toolchain " + lib + ("/" + m.group(2) if by_object else "")
    if path.endswith(".obj") or path.endswith(".o"):
        base = path.rsplit("/", 1)[-1].replace(".cpp.obj", "").replace(".obj", "")
        if "crt" in base or "/gcc/" in path or "/lib/" in path and "arm-none-eabi" in path:
            return "toolchain crt"
        return "image " + base
    return "other"


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    by_object = "--by-object" in sys.argv[2:]
    lines = open(sys.argv[1], encoding="utf-8", errors="replace").read().splitlines()
    try:
        start = next(i for i, l in enumerate(lines) if l.startswith("Linker script and memory map"))
    except StopIteration:
        print("map_sizes: no memory map in " + sys.argv[1], file=sys.stderr)
        return 1
    flash = defaultdict(int)
    ram = defaultdict(int)
    ccm = defaultdict(int)
    pending = None
    entry = re.compile(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
    discarding = False
    for l in lines[start:]:
        if l.startswith("/DISCARD/"):  # discarded input sections, up to the next output section (.ccmbss)
            discarding = True
            continue
        if discarding:
            if not l.startswith("."):
                continue
            discarding = False
        if l.startswith(" ") and not l.startswith("  ") and len(l) > 1 and l[1] in ".C":
            parts = l.split()
            name = parts[0]
            rest = l[1 + len(name):]
            m = entry.match(rest) if len(parts) > 1 else None
            if len(parts) == 1:
                pending = name
                continue
        else:
            name = pending
            m = entry.match(l) if pending else None
        pending = None
        if not m or name is None:
            continue
        addr, size, path = int(m.group(1), 16), int(m.group(2), 16), m.group(3)
        if size == 0 or addr == 0:
            continue
        who = owner(path, by_object)
        if name.startswith(".data"):
            flash[who] += size
            ram[who] += size
        elif name.startswith(FLASH_PREFIXES):
            flash[who] += size
        elif name.startswith(CCM_PREFIXES):
            ccm[who] += size
        elif name.startswith(RAM_PREFIXES):
            ram[who] += size
    if "lto partitions (all modules)" in flash:
        print("map_sizes: a link-time optimised image: its modules are merged into the link's partitions "
              "(configure with -DTETRANAV_LTO=OFF for the per-module table)", file=sys.stderr)
    keys = sorted(set(flash) | set(ram) | set(ccm), key=lambda k: -(flash[k] + ram[k] + ccm[k]))
    print("%-44s %10s %10s %10s" % ("module", "flash_B", "sram_B", "ccm_B"))
    for k in keys:
        print("%-44s %10d %10d %10d" % (k, flash[k], ram[k], ccm[k]))
    print("%-44s %10d %10d %10d" % ("total (input sections)", sum(flash.values()), sum(ram.values()),
                                    sum(ccm.values())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
