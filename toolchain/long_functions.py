#!/usr/bin/env python3
"""List C++ functions longer than a limit (default 80 lines) under the given folders.

A function's length runs from the first line of its declaration (template line included) to its closing brace.
Lambdas and local classes count in the function that contains them. Comments, string literals (raw strings too),
character literals and preprocessor lines are blanked before parsing, so braces inside them do not count.
Usage: toolchain/long_functions.py [--limit N] [--all] DIR_OR_FILE...
"""
import os
import re
import sys

SUFFIXES = ('.cpp', '.hpp', '.h', '.cc')


def blank(text):
    """Replace comments, strings, chars and preprocessor lines by spaces, keeping newlines."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == '#':
            # preprocessor line (with continuations)
            while i < n and text[i] != '\n':
                if text[i] == '\\' and i + 1 < n and text[i + 1] == '\n':
                    out.append(' \n')
                    i += 2
                    continue
                out.append(' ')
                i += 1
            continue
        if c == '\n':
            out.append(c)
            line_start = True
            i += 1
            continue
        if c in ' \t':
            out.append(c)
            i += 1
            continue
        line_start = False
        if text.startswith('//', i):
            while i < n and text[i] != '\n':
                out.append(' ')
                i += 1
            continue
        if text.startswith('/*', i):
            j = text.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(''.join(ch if ch == '\n' else ' ' for ch in text[i:j]))
            i = j
            continue
        m = re.match(r'(?:u8|u|U|L)?R"([^()\\ ]{0,16})\(', text[i:i + 40])
        if m and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == '_')):
            end = ')' + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append('""' + ''.join(ch if ch == '\n' else ' ' for ch in text[i + 2:j]))
            i = j
            continue
        if c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):
            # digit separators (1'000) are excluded by the alnum test above
            q = c
            j = i + 1
            while j < n and text[j] != q and text[j] != '\n':
                j += 2 if text[j] == '\\' else 1
            j = min(j + 1, n)
            out.append(q + ' ' * (j - i - 2) + q if j - i >= 2 else ' ' * (j - i))
            i = j
            continue
        out.append(c)
        i += 1
    return ''.join(out)


FUNC_TAIL = re.compile(
    r'\)\s*(?:const\b|noexcept\b(?:\s*\([^)]*\))?|override\b|final\b|mutable\b|&&|&|'
    r'->\s*[\w:<>,\s\*&]+?|\s)*$')
CTOR_INIT = re.compile(r'\)\s*(?:noexcept\s*)?:\s*[\w:]+\s*[({]')


def classify(header):
    h = ' '.join(header.split())
    if not h:
        return 'block'
    if re.match(r'^(inline\s+)?namespace\b', h) or re.match(r'^extern\s*"', h):
        return 'namespace'
    if re.search(r'(^|[\s>])(class|struct|union|enum)\b[^()=]*$', h) or \
       re.search(r'\b(class|struct|union)\s+\w+\s*(final\s*)?:\s*(public|private|protected)?', h) and '(' not in h:
        return 'class'
    if '=' in h and not re.search(r'\boperator\s*[=!<>+\-*/%&|^]*=', h) and not FUNC_TAIL.search(h):
        return 'data'
    if FUNC_TAIL.search(h) or CTOR_INIT.search(h):
        return 'function'
    return 'data'


def func_name(header):
    h = ' '.join(header.split())
    m = re.search(r'(operator\s*(?:\(\)|[^\s(]+)|[~\w:]+)\s*\(', h)
    return m.group(1) if m else h[:40]


def functions(path):
    text = open(path, encoding='utf-8', errors='replace').read()
    b = blank(text)
    line_of = []
    ln = 1
    for ch in b:
        line_of.append(ln)
        if ch == '\n':
            ln += 1
    stack = []  # entries: (kind, start_index, name)
    header_start = 0
    paren = 0
    results = []
    for i, ch in enumerate(b):
        in_func = any(k == 'function' for k, _, _ in stack)
        if ch == '(':
            paren += 1
        elif ch == ')':
            paren -= 1
        elif ch == '{':
            if in_func:
                stack.append(('inner', i, ''))
            else:
                header = b[header_start:i]
                kind = classify(header)
                # skip leading whitespace to find the declaration's first line
                s = header_start
                while s < i and b[s].isspace():
                    s += 1
                name = func_name(header) if kind == 'function' else ''
                stack.append((kind, s, name))
            header_start = i + 1
        elif ch == '}':
            if stack:
                kind, s, name = stack.pop()
                if kind == 'function' and not any(k == 'function' for k, _, _ in stack):
                    results.append((name, line_of[s], line_of[i], line_of[i] - line_of[s] + 1))
                if kind in ('data',) and not in_func:
                    pass
            header_start = i + 1
        elif ch == ';' and paren == 0:
            header_start = i + 1
        elif ch == ':' and not in_func and paren == 0:
            # access specifiers (public:) end a header; '::' does not
            prev = b[header_start:i].strip()
            if prev in ('public', 'private', 'protected') and b[i + 1:i + 2] != ':':
                header_start = i + 1
    # qualify with enclosing class names is not attempted: the file and line identify the function
    return results


def main(argv):
    limit = 80
    show_all = False
    paths = []
    args = iter(argv)
    for a in args:
        if a == '--limit':
            limit = int(next(args))
        elif a == '--all':
            show_all = True
        else:
            paths.append(a)
    files = []
    for p in paths or ['host_sim']:
        if os.path.isfile(p):
            files.append(p)
        for root, _, names in os.walk(p):
            files += [os.path.join(root, x) for x in names if x.endswith(SUFFIXES)]
    rows = []
    for f in sorted(files):
        for name, a, z, length in functions(f):
            if show_all or length > limit:
                rows.append((length, f, a, name))
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    for length, f, a, name in rows:
        print(f'{length:5d}  {f}:{a}  {name}')
    print(f'{len(rows)} function(s) over {limit} lines' if not show_all else f'{len(rows)} function(s)')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
