#!/usr/bin/env python3
"""Feeds toolchain/check_size_optimized.py small builds made here with the host compiler: an -O2 object and an
-Os object that both keep an out-of-line copy of the same template (a function template whose address each
takes, so neither can inline it away) must fail with that symbol named; the same pair where only the -O2
object uses the template passes; with -flto (symbol tables of intermediate code) a shared template fails only
when the linked image keeps it out of line; a directory without compile_commands.json is a read error (2), or a skip (77)
with --skip-missing. Exit 0 when every case behaves so; 77 when no host C++ compiler or nm is found."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(os.path.dirname(here))
script = os.path.join(repo, 'toolchain', 'check_size_optimized.py')
cxx = shutil.which('c++') or shutil.which('g++')
nm = shutil.which('nm')
failures = []

HEADER = 'template <typename T> T Twice(T v) { return v + v; }\n'
HOT = '#include "twice.hpp"\nusing F = float (*)(float);\nF HotUse() { return &Twice<float>; }\n'
COLD_SHARED = '#include "twice.hpp"\nusing F = float (*)(float);\nF ColdUse() { return &Twice<float>; }\n'
COLD_ALONE = 'int ColdAlone(int v) { return v * 3; }\n'


# With -flto: a template too large for the early inliner, called by both objects, and a main, linked into
# bin/image.elf. Called from main, the image keeps it out of line (fails: that copy's -O level is the chosen
# object's); with a main that calls neither, the image keeps no copy (passes).
POLY = ('template <typename T> T Poly(T v, int n) {\n  T s = 0;\n  for (int i = 0; i < n; ++i) {\n'
        '    s = s * v + static_cast<T>(i);\n    if (s > 100) s = s / v;\n    if (s < -100) s = s * v - 3;\n  }\n'
        '  return s;\n}\n')
HOT_CALL = '#include "twice.hpp"\nfloat HotUse(float v, int n) { return Poly(v, n) + Poly(v + 1.0f, n + 1); }\n'
COLD_CALL = '#include "twice.hpp"\nfloat ColdUse(float v, int n) { return Poly(v, n); }\n'
MAIN_CALL = ('float HotUse(float, int);\nfloat ColdUse(float, int);\n'
             'int main(int argc, char**) { return static_cast<int>(HotUse(1.0f * argc, argc) + ColdUse(2.0f, argc)); }\n')
MAIN_NONE = 'int main() { return 0; }\n'


def build(root, cold_source, hot_source=HOT, lto_main=None):
    files = {'twice.hpp': POLY if lto_main else HEADER, 'hot.cpp': hot_source, 'cold.cpp': cold_source}
    if lto_main:
        files['main.cpp'] = lto_main
    for name, text in files.items():
        with open(os.path.join(root, name), 'w') as f:
            f.write(text)
    entries = []
    lto = ['-flto'] if lto_main else []
    sources = (('hot.cpp', '-O2'), ('cold.cpp', '-Os')) + ((('main.cpp', '-O2'),) if lto_main else ())
    for src, level in sources:
        obj = src.replace('.cpp', '.o')
        args = [cxx, '-O2', '-DNDEBUG', level, *lto, '-c', src, '-o', obj]
        subprocess.run(args, cwd=root, check=True)
        entries.append({'directory': root, 'file': os.path.join(root, src), 'arguments': args})
    if lto_main:
        os.mkdir(os.path.join(root, 'bin'))
        subprocess.run([cxx, '-O2', '-flto', 'hot.o', 'cold.o', 'main.o', '-o', 'bin/image.elf'], cwd=root,
                       check=True)
    with open(os.path.join(root, 'compile_commands.json'), 'w') as f:
        json.dump(entries, f)


def run(*args):
    p = subprocess.run([sys.executable, script, *args, '--nm', nm], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def expect(name, cond, out):
    if not cond:
        failures.append(f'{name}:\n{out}')


if cxx is None or nm is None:
    print('check_size_optimized_test: no host c++ or nm: skipped')
    sys.exit(77)

with tempfile.TemporaryDirectory() as root:
    build(root, COLD_SHARED)
    rc, out = run(root)
    expect('a template copy in both an -Os and an -O2 object fails', rc == 1 and 'cold.o (-Os) and hot.o (-O2) both '
           'define _Z5TwiceIfET_S0_' in out and '1 weak symbol(s) shared' in out, out)

with tempfile.TemporaryDirectory() as root:
    build(root, COLD_ALONE)
    rc, out = run(root)
    expect('an -Os object with nothing shared passes', rc == 0 and '1 -Os objects share no weak symbol with the 1 '
           '-O2 objects' in out, out)

with tempfile.TemporaryDirectory() as root:
    build(root, COLD_CALL, hot_source=HOT_CALL, lto_main=MAIN_CALL)
    rc, out = run(root)
    expect('-flto: a template both kinds define, kept out of line in the image, fails',
           rc == 1 and 'cold.o (-Os) and hot.o (-O2) both define _Z4PolyIfET_S0_i' in out, out)

with tempfile.TemporaryDirectory() as root:
    build(root, COLD_CALL, hot_source=HOT_CALL, lto_main=MAIN_NONE)
    rc, out = run(root)
    expect('-flto: a template both kinds define, not in the image, passes', rc == 0 and 'both use 1 weak '
           'symbol(s), none kept out of line in bin/image.elf' in out, out)

with tempfile.TemporaryDirectory() as root:
    rc, out = run(root)
    expect('no compile_commands.json is a read error', rc == 2 and 'cannot read' in out, out)
    rc, out = run(root, '--skip-missing')
    expect('no compile_commands.json with --skip-missing is a skip', rc == 77 and 'skipped' in out, out)

rc, out = run('--bogus')
expect('an unknown option is a usage error', rc == 2, out)

for f in failures:
    print('FAIL ' + f)
print('check_size_optimized_test: %d of 7 cases failed' % len(failures) if failures else
      'check_size_optimized_test: all 7 cases behave')
sys.exit(1 if failures else 0)
