#!/usr/bin/env python3
"""Feeds toolchain/check_board_size.py section tables through a stand-in for `arm-none-eabi-size -A` (--size):
the flash limit is 90 % of the board's 256 KB, 235,930 B (0.9 x 262,144 = 235,929.6), counting .data twice
(once in SRAM, once for its initial values in flash). A flash total of exactly 235,930 B passes, 235,931 B
fails, and so does the 250,252 B board image that had filled 95.5 % of the 256 KB; main SRAM over 64 KB and
less than 10 KB of CCM free fail. Exit 0 when every case behaves so."""
import os
import stat
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(os.path.dirname(here))
script = os.path.join(repo, 'toolchain', 'check_board_size.py')
failures = []


def table(text_b, data_b=144, bss_b=31708, ccm_b=55224):
    """`size -A` of an image: vectors + .text in flash, .data and .bss in the main SRAM, .ccmbss in the CCM."""
    vectors = 392
    return ('x.elf  :\nsection             size        addr\n'
            f'.isr_vector  {vectors}   134217728\n.text  {text_b - vectors}   134218176\n'
            f'.data  {data_b}   536870912\n.bss  {bss_b}   536871056\n.ccmbss  {ccm_b}   268435456\n'
            '.comment  38   0\n.debug_info  67510   0\nTotal  300000\n')


def run(root, name, sizes):
    elf = os.path.join(root, name)
    with open(elf, 'w') as f:
        f.write(sizes)
    tool = os.path.join(root, 'fake_size')
    with open(tool, 'w') as f:
        f.write(f'#!{sys.executable}\nimport sys\nsys.stdout.write(open(sys.argv[2]).read())\n')
    os.chmod(tool, os.stat(tool).st_mode | stat.S_IXUSR)
    p = subprocess.run([sys.executable, script, elf, '--size', tool], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def expect(name, cond, out):
    if not cond:
        failures.append(f'{name}:\n{out}')


with tempfile.TemporaryDirectory() as root:
    # flash = text (vectors included) + .data: 235,786 + 144 = 235,930 B.
    rc, out = run(root, 'at_limit.elf', table(235786))
    expect('flash at 235,930 B passes', rc == 0 and 'flash              235930 B of  235930 B (100.0 %) ok' in out,
           out)
    rc, out = run(root, 'over_limit.elf', table(235787))
    expect('flash at 235,931 B fails', rc == 1 and 'flash              235931 B of  235930 B (100.0 %) OVER' in out,
           out)
    # The image before the size reduction: 250,096 B text + 156 B data = 250,252 B (95.5 % of 256 KB).
    rc, out = run(root, 'before.elf', table(250096, data_b=156, bss_b=31696))
    expect('the 250,252 B image fails', rc == 1 and 'flash              250252 B' in out and 'OVER' in out, out)
    rc, out = run(root, 'sram.elf', table(200000, bss_b=65536 - 144 + 1))
    expect('main SRAM over 64 KB fails', rc == 1 and 'main SRAM static    65537 B of   65536 B' in out, out)
    rc, out = run(root, 'ccm.elf', table(200000, ccm_b=65536 - 10240 + 1))
    expect('less than 10 KB CCM free fails', rc == 1 and '10239 B free (want >= 10240) OVER' in out, out)
    rc, out = run(root, 'fine.elf', table(200000))
    expect('an image well inside every limit passes', rc == 0 and 'OVER' not in out, out)

for f in failures:
    print('FAIL ' + f)
print('check_board_size_test: %d of 6 cases failed' % len(failures) if failures else
      'check_board_size_test: all 6 cases behave')
sys.exit(1 if failures else 0)
