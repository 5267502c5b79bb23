#!/usr/bin/env python3
"""Independent ArduPilot DataFlash reader for the tests (struct module only).

Written from the DataFlash format description (ArduPilot's libraries/AP_Logger/LogStructure.h and the
"Downloading and Analyzing Data Logs" wiki): a binary log is a sequence of messages, each 0xA3 0x95 <type>
followed by the payload laid out by that type's FMT message; FMT itself is type 128 with the layout
Type B, Length B (whole message, header included), Name char[4], Format char[16], Columns char[64].

  dataflash_reference.py LOG.bin            counts and per-field sums, one line each:
      COUNT <name> <n>
      SUM <name> <field> <sum of the decoded values>      (numeric fields; c C e E /100, L /1e7)
      FIRST <name> <field> <value of the first message>
  dataflash_reference.py LOG.bin --text OUT.log   the same log as a text log (FMT lines, then one line a message)
"""
import struct
import sys

# format character -> (struct code, scale applied to the stored integer)
CHARS = {
    'b': ('b', None), 'B': ('B', None), 'h': ('h', None), 'H': ('H', None), 'i': ('i', None), 'I': ('I', None),
    'f': ('f', None), 'd': ('d', None), 'n': ('4s', None), 'N': ('16s', None), 'Z': ('64s', None),
    'c': ('h', 0.01), 'C': ('H', 0.01), 'e': ('i', 0.01), 'E': ('I', 0.01), 'L': ('i', 1e-7), 'M': ('B', None),
    'q': ('q', None), 'Q': ('Q', None), 'a': ('32h', None),
}


def text_of(b):
    return b.split(b'\0', 1)[0].decode('latin-1')


def main():
    path = sys.argv[1]
    text_out = sys.argv[3] if len(sys.argv) > 3 and sys.argv[2] == '--text' else None
    data = open(path, 'rb').read()
    fmts = {128: ('FMT', 'BBnNZ', ['Type', 'Length', 'Name', 'Format', 'Columns'], 89)}
    counts, sums, first = {}, {}, {}
    lines = []
    i = 0
    while i + 3 <= len(data):
        if data[i] != 0xA3 or data[i + 1] != 0x95 or data[i + 2] not in fmts:
            i += 1
            continue
        name, fmt, cols, length = fmts[data[i + 2]]
        if i + length > len(data):
            break
        code = '<' + ''.join(CHARS[c][0] for c in fmt)
        raw = struct.unpack(code, data[i + 3:i + length])
        vals = []
        k = 0
        for c in fmt:
            if c == 'a':
                vals.append(list(raw[k:k + 32]))
                k += 32
                continue
            v = raw[k]
            k += 1
            if isinstance(v, bytes):
                v = text_of(v)
            elif CHARS[c][1] is not None:
                v = v * CHARS[c][1]
            vals.append(v)
        if data[i + 2] == 128:
            fmts[vals[0]] = (vals[2], vals[3], vals[4].split(',') if vals[4] else [], vals[1])
        counts[name] = counts.get(name, 0) + 1
        for col, c, v in zip(cols, fmt, vals):
            if c in 'nNZa':
                continue
            sums[(name, col)] = sums.get((name, col), 0.0) + float(v)
            first.setdefault((name, col), float(v))
        if text_out is not None:
            cells = []
            for c, v in zip(fmt, vals):
                if c == 'a':
                    cells.append(' '.join(str(x) for x in v))
                elif c in 'nNZ':
                    cells.append(v)
                elif c in 'fd':
                    cells.append(repr(float(struct.unpack('<f', struct.pack('<f', v))[0]) if c == 'f' else v))
                elif CHARS[c][1] is not None:
                    cells.append(('%.2f' if CHARS[c][1] == 0.01 else '%.7f') % v)
                else:
                    cells.append(str(v))
            if name == 'FMT':
                lines.append('FMT, %d, %d, %s, %s, %s' % (vals[0], vals[1], vals[2], vals[3], vals[4]))
            else:
                lines.append(', '.join([name] + cells))
        i += length
    if text_out is not None:
        with open(text_out, 'w') as f:
            f.write('\n'.join(lines) + '\n')
        return
    for name in sorted(counts):
        print('COUNT %s %d' % (name, counts[name]))
    for (name, col) in sorted(sums):
        print('SUM %s %s %.17g' % (name, col, sums[(name, col)]))
        print('FIRST %s %s %.17g' % (name, col, first[(name, col)]))


if __name__ == '__main__':
    main()
