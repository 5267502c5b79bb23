#!/usr/bin/env python3
"""Feeds toolchain/check_layering.py temporary trees under the repository's own rules (docs/architecture.md):
a clean tree passes; a math/ header that includes firmware/ (by root spelling and by a relative path), a driver
that includes calib/ and firmware/ code that includes host_sim/ each fail with their file:line and the rule;
inside firmware/app, includes down the layer order pass, an include of a higher layer (by root spelling, by a
relative path, and from a file whose longer entry puts it below the rest of its folder) and a file in no layer
fail, among them a console command that includes the App and the services that include a command; a rules
file without either marked list is a usage error (2). Exit 0 when every case behaves so."""
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.dirname(os.path.dirname(here))
script = os.path.join(repo, 'toolchain', 'check_layering.py')
rules = os.path.join(repo, 'docs', 'architecture.md')
failures = []


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w') as f:
        f.write(text)


def run(root, rules_path=rules):
    p = subprocess.run([sys.executable, script, '--root', root, '--rules', rules_path], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def expect(name, cond, out):
    if not cond:
        failures.append(f'{name}:\n{out}')


def clean_tree(root):
    write(root, 'math/rotation.hpp', '#pragma once\n#include <cmath>\n#include <Eigen/Core>\n')
    write(root, 'math/ins/filter.hpp', '#pragma once\n#include "math/rotation.hpp"\n')
    write(root, 'calib/fit.hpp', '#pragma once\n#include "math/rotation.hpp"\n')
    write(root, 'drivers/bus/status.hpp', '#pragma once\n')
    write(root, 'drivers/gps/gps.hpp', '#pragma once\n#include "drivers/bus/status.hpp"\n#include "math/rotation.hpp"\n')
    write(root, 'firmware/app/app.hpp', '#pragma once\n#include "calib/fit.hpp"\n#include "drivers/gps/gps.hpp"\n'
          '#include "generated/mavlink_messages.hpp"\n')
    write(root, 'firmware/app/hooks.hpp', '#pragma once\n#include "drivers/bus/status.hpp"\n')
    write(root, 'firmware/app/nav/sensor_feed.hpp', '#pragma once\n#include "firmware/app/hooks.hpp"\n')
    write(root, 'firmware/app/front_end.hpp', '#pragma once\n#include "nav/sensor_feed.hpp"\n')
    write(root, 'firmware/app/nav/nav.hpp', '#pragma once\n#include "firmware/app/front_end.hpp"\n')
    write(root, 'firmware/app/tasks/task.cpp', '#include "firmware/app/app.hpp"\n#include "../nav/nav.hpp"\n')
    write(root, 'host_sim/sim.cpp', '#include "firmware/app/app.hpp"\n#include "math/ins/filter.hpp"\n')
    write(root, 'tests/math/test_rotation.cpp', '#include "math/rotation.hpp"\n#include "host_sim/sim.cpp"\n')


with tempfile.TemporaryDirectory() as root:
    clean_tree(root)
    rc, out = run(root)
    expect('clean tree passes', rc == 0 and 'every include keeps the rules' in out, out)

    # The deliberate mistakes, one at a time.
    cases = [
        ('math/ includes firmware/ by root spelling', 'math/wrong.hpp', '#pragma once\n\n#include "firmware/app/app.hpp"\n',
         'math/wrong.hpp:3: includes firmware/app/app.hpp (firmware/app/): math/ may include only math/ nothing else'),
        ('math/ includes firmware/ by a relative path', 'math/wrong_rel.cpp', '#include "../firmware/app/app.hpp"\n',
         'math/wrong_rel.cpp:1: includes ../firmware/app/app.hpp (firmware/app/): math/ may include only'),
        ('math/ includes math/ins/', 'math/wrong_ins.hpp', '#include "math/ins/filter.hpp"\n',
         'math/wrong_ins.hpp:1: includes math/ins/filter.hpp (math/ins/): math/ may include only'),
        ('drivers/ includes calib/', 'drivers/gps/wrong.cpp', '#include "drivers/gps/gps.hpp"\n#include "calib/fit.hpp"\n',
         'drivers/gps/wrong.cpp:2: includes calib/fit.hpp (calib/): drivers/ may include only drivers/ drivers/bus/ math/'),
        ('firmware/ includes host_sim/', 'firmware/app/nav/wrong.cpp', '#include "host_sim/sim.cpp"\n',
         'firmware/app/nav/wrong.cpp:1: includes host_sim/sim.cpp (host_sim/): firmware/app/ may include only'),
        ('firmware/app: the navigation includes the App', 'firmware/app/nav/wrong.hpp',
         '#pragma once\n#include "firmware/app/app.hpp"\n',
         'firmware/app/nav/wrong.hpp:2: includes firmware/app/app.hpp: layer "navigation" (nav/) may not include '
         'layer "app" (app), which is above it'),
        ('firmware/app: support includes the navigation by a relative path', 'firmware/app/format.cpp',
         '#include "nav/nav.hpp"\n',
         'firmware/app/format.cpp:1: includes nav/nav.hpp: layer "support" (format) may not include layer '
         '"navigation" (nav/)'),
        ('firmware/app: the longer entry nav/sensor_feed is below nav/', 'firmware/app/nav/sensor_feed.cpp',
         '#include "firmware/app/nav/nav.hpp"\n',
         'firmware/app/nav/sensor_feed.cpp:1: includes firmware/app/nav/nav.hpp: layer "support" (nav/sensor_feed) '
         'may not include layer "navigation" (nav/)'),
        ('firmware/app: the App includes a task body', 'firmware/app/app.cpp', '#include "tasks/task.cpp"\n',
         'firmware/app/app.cpp:1: includes tasks/task.cpp: layer "app" (app) may not include layer "wiring" '
         '(tasks/)'),
        ('firmware/app: a console command includes the App', 'firmware/app/commands/cmd_x.cpp',
         '#include "firmware/app/services.hpp"\n#include "firmware/app/app.hpp"\n',
         'firmware/app/commands/cmd_x.cpp:2: includes firmware/app/app.hpp: layer "commands" (commands/) may not '
         'include layer "app" (app), which is above it'),
        ('firmware/app: the services include a console command', 'firmware/app/services.hpp',
         '#pragma once\n#include "firmware/app/commands/cmd_x.hpp"\n',
         'firmware/app/services.hpp:2: includes firmware/app/commands/cmd_x.hpp: layer "services" (services) may '
         'not include layer "commands" (commands/)'),
        ('drivers/bus/ includes a driver', 'drivers/bus/wrong.hpp', '#include "drivers/gps/gps.hpp"\n',
         'drivers/bus/wrong.hpp:1: includes drivers/gps/gps.hpp (drivers/): drivers/bus/ may include only drivers/bus/'),
    ]
    for name, rel, text, message in cases:
        write(root, rel, text)
        rc, out = run(root)
        expect(name, rc == 1 and message in out and '1 include(s) break the dependency rules' in out, out)
        os.remove(os.path.join(root, rel))

    write(root, 'firmware/app/new_part.cpp', '#include "firmware/app/hooks.hpp"\n')
    rc, out = run(root)
    expect('a firmware/app file in no layer', rc == 1 and 'firmware/app/new_part.cpp: in no layer of firmware/app'
           in out, out)
    os.remove(os.path.join(root, 'firmware/app/new_part.cpp'))

    rc, out = run(root)
    expect('clean again after removing the mistakes', rc == 0, out)

    write(root, 'docs/no_rules.md', '# no table here\n')
    rc, out = run(root, os.path.join(root, 'docs/no_rules.md'))
    expect('rules file without markers is a usage error', rc == 2 and 'no <!-- layering-rules:begin -->' in out, out)

    rules_only = open(rules).read().replace('<!-- app-layers:begin -->', '')
    write(root, 'docs/no_layers.md', rules_only)
    rc, out = run(root, os.path.join(root, 'docs/no_layers.md'))
    expect('rules file without the firmware/app layers is a usage error',
           rc == 2 and 'no <!-- app-layers:begin -->' in out, out)

for f in failures:
    print('FAIL', f, file=sys.stderr)
print(f'check_layering_test: {len(failures)} failure(s)')
sys.exit(1 if failures else 0)
