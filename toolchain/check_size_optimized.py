#!/usr/bin/env python3
"""Fails when a file compiled for size (-Os) could supply code to the -O2 files (toolchain/test_all.sh, ctest).

Usage: toolchain/check_size_optimized.py [build/stm32f405] [--nm arm-none-eabi-nm] [--skip-missing]

The board presets compile the code off the 200 Hz path with -Os (tn_size_optimized in
toolchain/cmake/TetranavCommon.cmake). Out-of-line copies of templates and inline functions (weak symbols in
COMDAT groups: Eigen's small kernels, header templates) are emitted by every object that does not inline them,
and the linker keeps the first copy it loads, whichever object that is. A weak function that an -Os object and
an -O2 object both define can therefore reach the -O2 code compiled for size. This check reads the build's
compile_commands.json, splits its objects by -Os, lists the weak symbols each defines (`nm --defined-only`) and
reports every symbol that both kinds define, with the objects (one nm run per kind).
With link-time optimisation (-flto in the compile commands: the board presets) the objects hold GCC's
intermediate code, whose symbol table lists every template and inline function the file uses, inlined later or
not; GCC keeps each function's -O level through the link and gives an out-of-line copy the level of the object
whose copy the linker chose, while copies inlined into a caller take the caller's. So there the symbols both
kinds define count only when the linked images (bin/*.elf) still hold them out of line (GCC's clone suffixes,
.constprop.0 and the like, stripped).
Exit status 0 when there is none, 1 when there is one, 2 on a usage or read error (no compile_commands.json, an
object missing, no nm); 77 (ctest's skip) with --skip-missing when the build directory has not been made.
"""
import argparse
import glob
import json
import os
import shlex
import subprocess
import sys


def objects(build_dir):
    with open(os.path.join(build_dir, "compile_commands.json"), encoding="utf-8") as f:
        entries = json.load(f)
    size_objs, speed_objs = [], []
    lto = False
    for e in entries:
        args = e["arguments"] if "arguments" in e else shlex.split(e["command"])
        if "-o" not in args:
            continue
        lto = lto or any(a.startswith("-flto") and a != "-flto=none" for a in args)
        obj = args[args.index("-o") + 1]
        obj = obj if os.path.isabs(obj) else os.path.join(e.get("directory", build_dir), obj)
        # The last -O option is the one that counts (tn_size_optimized's -Os comes after the preset's -O2).
        levels = [a for a in args if a.startswith("-O")]
        (size_objs if levels and levels[-1] == "-Os" else speed_objs).append(obj)
    return size_objs, speed_objs, lto


def image_functions(nm, build_dir):
    """(images, names of the functions they hold out of line, clone suffixes stripped) of build_dir/bin/*.elf."""
    images = sorted(glob.glob(os.path.join(build_dir, "bin", "*.elf")))
    names = set()
    if images:
        out = subprocess.run([nm, "--defined-only", *images], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            parts = line.split()
            if len(parts) == 3 and parts[1] in ("T", "t", "W", "w"):
                names.add(parts[2].split(".")[0])  # mangled names have no '.': foo.constprop.0 -> foo
    return images, names


def weak_symbols(nm, objs):
    """{object: set of the weak symbols it defines}, from one nm run over all of them (-A: file name per line)."""
    syms = {o: set() for o in objs}
    if not objs:
        return syms
    out = subprocess.run([nm, "-A", "--defined-only", *objs], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        head, _, rest = line.partition(":")  # "object:address type symbol" (mangled names have no ':')
        parts = rest.split()
        if head in syms and len(parts) == 3 and parts[1] in ("W", "V"):
            syms[head].add(parts[2])
    return syms


def main(argv):
    parser = argparse.ArgumentParser(prog="check_size_optimized.py", description=__doc__.split("\n")[0])
    parser.add_argument("build_dir", nargs="?", default="build/stm32f405")
    parser.add_argument("--nm", default="arm-none-eabi-nm")
    parser.add_argument("--skip-missing", action="store_true")
    opts = parser.parse_args(argv)  # exit status 2 on a usage error
    build_dir, nm = opts.build_dir, opts.nm
    if opts.skip_missing and not os.path.exists(os.path.join(build_dir, "compile_commands.json")):
        print("check_size_optimized: %s not configured: skipped" % build_dir)
        return 77
    try:
        size_objs, speed_objs, lto = objects(build_dir)
        size_syms = weak_symbols(nm, size_objs)
        speed_owner = {}
        speed_syms = weak_symbols(nm, speed_objs)
        for o in speed_objs:
            for s in speed_syms[o]:
                speed_owner.setdefault(s, o)
        images, kept = image_functions(nm, build_dir) if lto else ([], set())
    except (OSError, ValueError, KeyError, subprocess.CalledProcessError) as e:
        print("check_size_optimized: cannot read the objects of %s: %s" % (build_dir, e), file=sys.stderr)
        return 2
    if lto and not images:
        if opts.skip_missing:
            print("check_size_optimized: %s has no linked image (bin/*.elf): skipped" % build_dir)
            return 77
        print("check_size_optimized: %s is built with -flto and has no linked image in bin/" % build_dir,
              file=sys.stderr)
        return 2
    shared = []
    both = set()
    for o in sorted(size_syms):
        for s in sorted(size_syms[o]):
            if s in speed_owner:
                both.add(s)
                if not lto or s in kept:
                    shared.append((o, s, speed_owner[s]))
    for o, s, other in shared:
        print("%s (-Os) and %s (-O2) both define %s" % (os.path.relpath(o, build_dir),
                                                         os.path.relpath(other, build_dir), s))
    if shared:
        print("check_size_optimized: %d weak symbol(s) shared by -Os and -O2 objects: compile those -Os files with "
              "-O2 (tn_size_optimized)" % len(shared), file=sys.stderr)
        return 1
    if lto:
        print("check_size_optimized: link-time optimisation: the %d -Os and %d -O2 objects both use %d weak "
              "symbol(s), none kept out of line in %s" % (len(size_objs), len(speed_objs), len(both),
                                                         ", ".join(os.path.relpath(i, build_dir) for i in images)))
        return 0
    print("check_size_optimized: %d -Os objects share no weak symbol with the %d -O2 objects" %
          (len(size_objs), len(speed_objs)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
