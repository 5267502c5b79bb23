#!/usr/bin/env python3
"""Fails when the board image is over its memory limits (toolchain/test_all.sh runs it after the builds).

Usage: toolchain/check_board_size.py [build/stm32f405/bin/tetranav.elf] [--size arm-none-eabi-size]
                                    [--skip-missing] [--expect-over]

Reads `arm-none-eabi-size -A` (section sizes and addresses):
  flash     = every allocated section in the flash (0x0800 0000 ..) plus .data (its initial values are in
              flash): limit 90 % of the 256 KB board budget, 235,930 B, so that the features still to come
              find room (docs/performance.md, "Flash and RAM by module")
  main SRAM = .data + .bss and anything else at 0x2000 0000 ..: limit 64 KB (65,536 B); the stack comes on
              top (the linker script keeps at least 8 KB for it)
  CCM       = sections at 0x1000 0000 .. (.ccmbss): reported, at most 64 KB by the linker script; this check
              also wants 10 KB of it free (room for the estimator's NavSystem to grow)
Exit status 0 within the limits, 1 over a limit, 2 on a usage or read error (no such file, no size tool);
77 (ctest's skip) with --skip-missing when the image has not been built; --expect-over inverts 0 and 1 (the
check's own test: the QEMU image, which has no CCM, is over the main-SRAM limit).
"""
import os
import subprocess
import sys

FLASH_BUDGET = 256 * 1024
FLASH_LIMIT = (FLASH_BUDGET * 9 + 9) // 10  # 90 %, rounded up: 235,930 B
SRAM_LIMIT = 64 * 1024
CCM_SIZE = 64 * 1024
CCM_FREE_MIN = 10 * 1024


def region(addr):
    if 0x08000000 <= addr < 0x08100000:
        return "flash"
    if 0x20000000 <= addr < 0x20020000:
        return "sram"
    if 0x10000000 <= addr < 0x10010000:
        return "ccm"
    return None


def main(argv):
    elf = "build/stm32f405/bin/tetranav.elf"
    size_tool = "arm-none-eabi-size"
    skip_missing = False
    expect_over = False
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--size" and args:
            size_tool = args.pop(0)
        elif a == "--skip-missing":
            skip_missing = True
        elif a == "--expect-over":
            expect_over = True
        elif a.startswith("-"):
            print(__doc__, file=sys.stderr)
            return 2
        else:
            elf = a
    if skip_missing and not os.path.exists(elf):
        print("check_board_size: %s not built (cmake --preset stm32f405): skipped" % elf)
        return 77
    try:
        out = subprocess.run([size_tool, "-A", elf], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        print("check_board_size: cannot read %s with %s: %s" % (elf, size_tool, e), file=sys.stderr)
        return 2
    total = {"flash": 0, "sram": 0, "ccm": 0}
    sections = 0
    for line in out.splitlines():
        parts = line.split()
        if len(parts) != 3 or not parts[0].startswith("."):
            continue
        try:
            name, size, addr = parts[0], int(parts[1]), int(parts[2])
        except ValueError:
            continue
        where = region(addr)
        if where is None or size == 0:
            continue
        sections += 1
        total[where] += size
        if name == ".data":
            total["flash"] += size  # load image of the initial values
    if sections == 0:
        print("check_board_size: no allocated sections in %s" % elf, file=sys.stderr)
        return 2
    ok = True
    report = [("flash", total["flash"], FLASH_LIMIT), ("main SRAM static", total["sram"], SRAM_LIMIT)]
    for what, used, limit in report:
        verdict = "ok" if used <= limit else "OVER"
        ok = ok and used <= limit
        print("%-17s %7d B of %7d B (%5.1f %%) %s" % (what, used, limit, 100.0 * used / limit, verdict))
    ccm_free = CCM_SIZE - total["ccm"]
    ccm_ok = ccm_free >= CCM_FREE_MIN
    ok = ok and ccm_ok
    print("%-17s %7d B of %7d B, %d B free (want >= %d) %s" %
          ("CCM", total["ccm"], CCM_SIZE, ccm_free, CCM_FREE_MIN, "ok" if ccm_ok else "OVER"))
    if not ok:
        print("check_board_size: %s is over its limits (docs/performance.md, Memory)" % elf, file=sys.stderr)
    if expect_over:
        return 1 if ok else 0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
