#!/usr/bin/env python3
"""Feeds toolchain/check_format.py temporary trees with the repository's own .clang-format: a tree of formatted
files passes (exit 0); a deliberately unformatted file (a brace on its own line, two statements on a line, a
wrong indent) fails (exit 1) with a line naming that file and no line naming the formatted one; the vendored
folder tests/clients/node_modules is not checked; --fix formats the file so that the check then passes; a tree
without .clang-format is a usage error (2). Skips (77) when clang-format is not installed."""
import os
import shutil
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(os.path.dirname(here))
script = os.path.join(repo, 'toolchain', 'check_format.py')
failures = []

FORMATTED = '#pragma once\n\nnamespace tn::math {\n\ninline int Twice(int x) { return 2 * x; }\n\n}  // namespace tn::math\n'
UNFORMATTED = '#pragma once\nnamespace tn::math\n{\ninline int Twice(int x)\n{\n      int y = 2*x; return y;\n}\n}\n'


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w') as f:
        f.write(text)


def run(root, *extra):
    p = subprocess.run([sys.executable, script, '--root', root] + list(extra), capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def expect(name, cond, out):
    if not cond:
        failures.append(f'{name}:\n{out}')


if shutil.which('clang-format') is None:
    print('check_format_test: clang-format not installed (toolchain/setup.sh installs it): skipped')
    sys.exit(77)

with tempfile.TemporaryDirectory() as root:
    shutil.copy(os.path.join(repo, '.clang-format'), os.path.join(root, '.clang-format'))
    write(root, 'math/twice.hpp', FORMATTED)
    write(root, 'tests/clients/node_modules/pkg/vendored.h', UNFORMATTED)  # not ours: never checked
    rc, out = run(root)
    expect('formatted tree passes', rc == 0 and '1 C++ files, all formatted' in out, out)

    write(root, 'firmware/app/bad.cpp', UNFORMATTED)
    rc, out = run(root)
    expect('unformatted file fails', rc == 1, out)
    expect('the unformatted file is named', 'firmware/app/bad.cpp: not formatted' in out, out)
    expect('the formatted file is not named', 'math/twice.hpp' not in out, out)
    expect('vendored files are not checked', 'node_modules' not in out, out)

    rc, out = run(root, '--fix')
    expect('--fix formats', rc == 0 and 'formatted 1 of 2 files' in out, out)
    rc, out = run(root)
    expect('after --fix the tree passes', rc == 0, out)
    with open(os.path.join(root, 'firmware/app/bad.cpp')) as f:
        fixed = f.read()
    expect('--fix rewrote the file', fixed != UNFORMATTED and 'int y = 2 * x;' in fixed, fixed)

with tempfile.TemporaryDirectory() as root:
    write(root, 'math/twice.hpp', FORMATTED)
    rc, out = run(root)
    expect('no .clang-format is a usage error', rc == 2 and 'no .clang-format' in out, out)

if failures:
    print('check_format_test: FAILED\n' + '\n'.join(failures))
    sys.exit(1)
print('check_format_test: all cases behave')
