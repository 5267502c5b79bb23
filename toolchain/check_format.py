#!/usr/bin/env python3
"""Check that every C++ file of the tree follows the tree's .clang-format.

Usage: toolchain/check_format.py [--root DIR] [--clang-format PROG] [--fix]

The files are the C++ sources and headers (.cpp .hpp .h .cc) under the project's own folders (calib drivers
firmware host_sim math tests; tests/clients/node_modules and the build trees are not ours). Each is run through
`clang-format --dry-run -Werror` (Debian's clang-format 14, installed by toolchain/setup.sh), which reads the
.clang-format at the root. Exit 0 when every file is formatted, 1 with one line per unformatted file (and the
command that formats it), 2 when clang-format is missing or the root has no .clang-format. With --fix the
unformatted files are formatted in place instead (exit 0).
"""
import argparse
import os
import shutil
import subprocess
import sys

SUFFIXES = ('.cpp', '.hpp', '.h', '.cc')
FOLDERS = ('calib', 'drivers', 'firmware', 'host_sim', 'math', 'tests')
SKIP_DIRS = {'node_modules', 'build', '.git'}


def cxx_files(root):
    """The project's C++ files under `root`, sorted, as paths relative to it."""
    out = []
    for top in FOLDERS:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, top)):
            dirnames[:] = sorted(d for d in dirnames if d not in SKIP_DIRS)
            for name in filenames:
                if name.endswith(SUFFIXES):
                    out.append(os.path.relpath(os.path.join(dirpath, name), root))
    return sorted(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n', 1)[0])
    ap.add_argument('--root', default=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
    ap.add_argument('--clang-format', default='clang-format')
    ap.add_argument('--fix', action='store_true', help='format the unformatted files in place')
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    prog = shutil.which(args.clang_format)
    if prog is None:
        print(f'check_format: {args.clang_format} not found (toolchain/setup.sh installs clang-format)',
              file=sys.stderr)
        return 2
    if not os.path.isfile(os.path.join(root, '.clang-format')):
        print(f'check_format: {root} has no .clang-format', file=sys.stderr)
        return 2
    files = cxx_files(root)
    bad = set()
    # Batches keep each command line short; clang-format names every unformatted file in its diagnostics
    # ("FILE:LINE:COL: error: code should be clang-formatted").
    for i in range(0, len(files), 64):
        batch = files[i:i + 64]
        r = subprocess.run([prog, '--dry-run', '-Werror', '--style=file'] + batch, cwd=root,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode == 0:
            continue
        named = {line.split(':', 1)[0] for line in r.stderr.splitlines() if ': error: ' in line}
        hits = [f for f in batch if f in named]
        if not hits:  # a failure that names no file of the batch (e.g. an unreadable file): report the batch
            print(f'check_format: clang-format failed on {batch[0]} .. {batch[-1]}: {r.stderr.strip()[:200]}',
                  file=sys.stderr)
            return 2
        bad.update(hits)
    bad = sorted(bad)
    if args.fix:
        for f in bad:
            subprocess.run([prog, '-i', '--style=file', f], cwd=root, check=True)
        print(f'check_format: formatted {len(bad)} of {len(files)} files')
        return 0
    for f in bad:
        print(f'check_format: {f}: not formatted (clang-format -i {f})')
    if bad:
        print(f'check_format: {len(bad)} of {len(files)} C++ files not formatted '
              f'(toolchain/check_format.py --fix formats them)', file=sys.stderr)
        return 1
    print(f'check_format: {len(files)} C++ files, all formatted')
    return 0


if __name__ == '__main__':
    sys.exit(main())
