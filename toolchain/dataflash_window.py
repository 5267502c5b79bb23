#!/usr/bin/env python3
# Cuts a time window out of an ArduPilot DataFlash binary log: the messages whose time (TimeUS, or TimeMS;
# the boot time T of older GPS messages) lies in [T0, T1] s, with every FMT, FMTU, UNIT, MULT, PARM, MSG and
# VER message and every message without a time kept in place. Used for tests/data/flight/log171_gps.bin:
#   python3 toolchain/dataflash_window.py ../shared/data/flight/log171/log171.bin tests/data/flight/log171_gps.bin 43 60
#   usage: dataflash_window.py IN.bin OUT.bin T0_S T1_S
import struct, sys
src, dst, t0, t1 = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
size = dict(b=1, B=1, h=2, H=2, i=4, I=4, f=4, d=8, n=4, N=16, Z=64, c=2, C=2, e=4, E=4, L=4, M=1, q=8, Q=8, a=64)
data = open(src, 'rb').read()
fmts = {128: (89, 'BBnNZ', ['Type', 'Length', 'Name', 'Format', 'Columns'])}
out, p, keep_names = bytearray(), 0, {'FMT', 'FMTU', 'UNIT', 'MULT', 'PARM', 'MSG', 'VER'}
names = {128: 'FMT'}
while p + 3 <= len(data):
    assert data[p] == 0xA3 and data[p + 1] == 0x95, p
    typ = data[p + 2]
    length, form, cols = fmts[typ]
    msg = data[p:p + length]
    if typ == 128:
        t, ln = msg[3], msg[4]
        name = msg[5:9].rstrip(b'\0').decode()
        form_ = msg[9:25].rstrip(b'\0').decode()
        cols_ = msg[25:89].rstrip(b'\0').decode().split(',')
        fmts[t] = (ln, form_, cols_)
        names[t] = name
    keep = True
    name = names.get(typ, '')
    if name not in keep_names:
        off, tm = 3, None
        # Older GPS messages: TimeMS is the GPS time of week, T the boot time (ms).
        tcols = ('TimeUS', 'T') if name.startswith('GPS') and 'TimeUS' not in cols else ('TimeUS', 'TimeMS')
        for ch, col in zip(form, cols):
            if col in tcols:
                v = struct.unpack_from({'Q': '<Q', 'q': '<q', 'I': '<I', 'i': '<i'}[ch], msg, off)[0]
                tm = v * (1e-6 if col == 'TimeUS' else 1e-3)
                break
            off += size[ch]
        if tm is not None and not (t0 <= tm <= t1):
            keep = False
    if keep:
        out += msg
    p += length
open(dst, 'wb').write(out)
print(len(out), 'bytes')
