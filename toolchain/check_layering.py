#!/usr/bin/env python3
"""Check the include graph of the source tree against docs/architecture.md's dependency rules.

Usage: toolchain/check_layering.py [--root DIR] [--rules FILE]

The rules are the table between `<!-- layering-rules:begin -->` and `<!-- layering-rules:end -->` in
docs/architecture.md (section "Dependencies"): one line per folder, `folder/ -> allowed/ allowed/ ...`. A file
belongs to the longest folder of the table that holds it; it may include files of that folder and of the folders
its line names. Includes that resolve to no file of a ruled folder (Eigen, the standard library, generated
headers) are not checked. Each `#include "x"` is resolved relative to the including file first, then to the
root, as the compiler does with the include roots of the build.

Inside firmware/app the same file also orders the application's own layers (section "Inside firmware/app"):
the list between `<!-- app-layers:begin -->` and `<!-- app-layers:end -->`, lowest first, one layer a line,
`name: entry entry ...`. An entry is a folder of firmware/app (`nav/`) or a file name without its extension
(`front_end` holds front_end.hpp and front_end.cpp); a file belongs to the longest entry that holds it. A file
may include files of its own layer and of the layers below; an include of a higher layer fails with both
layers named, and a file of firmware/app in no layer fails too (a new file must be given its place).

Exit 0 when every include keeps the rules, 1 with one line per broken include otherwise, 2 on a usage or
rules error.
"""
import argparse
import os
import re
import sys

SOURCE_SUFFIXES = ('.cpp', '.hpp', '.h', '.c', '.inc')
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')
BEGIN, END = '<!-- layering-rules:begin -->', '<!-- layering-rules:end -->'
LAYERS_BEGIN, LAYERS_END = '<!-- app-layers:begin -->', '<!-- app-layers:end -->'
APP = 'firmware/app/'


def load_rules(path):
    """Returns {folder: set(allowed folders)} from the marked table of `path`."""
    text = open(path, encoding='utf-8').read()
    if BEGIN not in text or END not in text:
        raise ValueError(f'{path}: no {BEGIN} ... {END} table')
    rules = {}
    for n, line in enumerate(text.split(BEGIN, 1)[1].split(END, 1)[0].splitlines(), 1):
        line = line.strip()
        if not line or line.startswith('```'):
            continue
        if '->' not in line:
            raise ValueError(f'{path}: rules line {n} has no "->": {line}')
        folder, allowed = (part.strip() for part in line.split('->', 1))
        allowed = [] if allowed.startswith('(') else allowed.split()
        for f in [folder] + allowed:
            if not f.endswith('/'):
                raise ValueError(f'{path}: rules line {n}: folder "{f}" must end in /')
        rules[folder] = set(allowed)
    if not rules:
        raise ValueError(f'{path}: empty rules table')
    return rules


def load_layers(path):
    """Returns [(layer name, [entries])] of the marked firmware/app layer list of `path`, lowest first."""
    text = open(path, encoding='utf-8').read()
    if LAYERS_BEGIN not in text or LAYERS_END not in text:
        raise ValueError(f'{path}: no {LAYERS_BEGIN} ... {LAYERS_END} list')
    layers, seen = [], set()
    for n, line in enumerate(text.split(LAYERS_BEGIN, 1)[1].split(LAYERS_END, 1)[0].splitlines(), 1):
        line = line.strip()
        if not line or line.startswith('```'):
            continue
        name, sep, entries = line.partition(':')
        entries = entries.split()
        if not sep or not name.strip() or not entries:
            raise ValueError(f'{path}: layers line {n} is not "name: entry ...": {line}')
        for e in entries:
            if e in seen or e.startswith('/') or '.' in e:
                raise ValueError(f'{path}: layers line {n}: entry "{e}" repeated or not a folder/ or a file stem')
            seen.add(e)
        layers.append((name.strip(), entries))
    if not layers:
        raise ValueError(f'{path}: empty layers list')
    return layers


def app_layer(rel, layers):
    """(index, name, entry) of the layer holding rel (a path under firmware/app/), or None."""
    inner = rel[len(APP):]
    stem = os.path.splitext(inner)[0]
    best = None
    for i, (name, entries) in enumerate(layers):
        for e in entries:
            if (inner.startswith(e) if e.endswith('/') else stem == e) and (best is None or len(e) > len(best[2])):
                best = (i, name, e)
    return best


def owner(rel, rules):
    """The longest ruled folder holding rel (a path relative to the root), or None."""
    best = None
    for folder in rules:
        if rel.startswith(folder) and (best is None or len(folder) > len(best)):
            best = folder
    return best


def resolve(root, src_rel, target):
    """Path of the included file relative to root, or None when it is not a file of the tree."""
    here = os.path.dirname(os.path.join(root, src_rel))
    for base in (here, root):
        cand = os.path.normpath(os.path.join(base, target))
        if os.path.isfile(cand):
            rel = os.path.relpath(cand, root)
            return None if rel.startswith('..') else rel.replace(os.sep, '/')
    # Not found on disk: judge the spelling itself, so a wrong include is caught before it compiles.
    return os.path.normpath(target).replace(os.sep, '/') if not target.startswith('.') else None


def check(root, rules, layers=None):
    errors = []
    for folder in sorted(rules):
        base = os.path.join(root, folder)
        if not os.path.isdir(base):
            continue
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames.sort()
            for name in sorted(filenames):
                if not name.endswith(SOURCE_SUFFIXES):
                    continue
                src = os.path.relpath(os.path.join(dirpath, name), root).replace(os.sep, '/')
                mine = owner(src, rules)
                if mine != folder:
                    continue  # a longer folder of the table owns it; checked there
                src_layer = app_layer(src, layers) if layers and src.startswith(APP) else None
                if layers and src.startswith(APP) and src_layer is None:
                    errors.append(f'{src}: in no layer of firmware/app: give it one (docs/architecture.md '
                                  f'"Inside firmware/app")')
                with open(os.path.join(root, src), encoding='utf-8', errors='replace') as f:
                    for n, line in enumerate(f, 1):
                        m = INCLUDE_RE.match(line)
                        if not m:
                            continue
                        rel = resolve(root, src, m.group(1))
                        if src_layer and rel and rel.startswith(APP):
                            to = app_layer(rel, layers)
                            if to and to[0] > src_layer[0]:
                                errors.append(f'{src}:{n}: includes {m.group(1)}: layer "{src_layer[1]}" '
                                              f'({src_layer[2]}) may not include layer "{to[1]}" ({to[2]}), which is '
                                              f'above it (docs/architecture.md "Inside firmware/app")')
                        theirs = owner(rel, rules) if rel else None
                        if theirs is None or theirs == mine or theirs in rules[mine]:
                            continue
                        allowed = ' '.join(sorted(rules[mine])) or 'nothing else'
                        errors.append(f'{src}:{n}: includes {m.group(1)} ({theirs}): {mine} may include only '
                                      f'{mine} {allowed} (docs/architecture.md "Dependencies")')
    return errors


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--root', default=os.path.dirname(here), help='source tree (default: this repository)')
    ap.add_argument('--rules', help='file with the rules table (default: ROOT/docs/architecture.md)')
    args = ap.parse_args()
    rules_path = args.rules or os.path.join(args.root, 'docs', 'architecture.md')
    try:
        rules = load_rules(rules_path)
        layers = load_layers(rules_path)
    except (OSError, ValueError) as e:
        print(f'check_layering: {e}', file=sys.stderr)
        return 2
    errors = check(args.root, rules, layers)
    for e in errors:
        print(f'LAYERING: {e}', file=sys.stderr)
    if errors:
        print(f'check_layering: {len(errors)} include(s) break the dependency rules', file=sys.stderr)
        return 1
    print(f'check_layering: {len(rules)} folders and {len(layers)} layers of firmware/app, every include keeps the '
          f'rules')
    return 0


if __name__ == '__main__':
    sys.exit(main())
