#!/usr/bin/env python3
"""A second, independent ULog reader for the tests of host_sim/flightlog/ulog_reader (standard library only).

Written from PX4's "ULog File Format" (docs.px4.io dev_log/ulog_file_format): 16-byte header, then messages of
uint16 size, uint8 type. It reads the whole file into memory (test files are small) and prints, one per line:

  header VERSION START_US
  appended OFFSET...                          data appended at these offsets (flag bits), if any
  count TOPIC MULTI_ID N FIRST_US LAST_US     data messages per subscription (timestamp field, microseconds)
  value TOPIC MULTI_ID INDEX FIELD VALUE      every scalar field of the topics named below, at three indices
  valid TOPIC MULTI_ID FIELD N                rows whose relative timestamp FIELD marks a sample (not 2^31-1)
  negative TOPIC MULTI_ID FIELD N             rows whose float FIELD is below 0 (of the topics named below)
  param NAME VALUE                            the last value of each parameter (P)
  info KEY VALUE                              I messages with a char[] value (newlines as \\n)
  infomulti KEY LENGTH                        M messages, the value joined over its continuations
  dropouts N TOTAL_MS
  data N                                      data messages decoded

Usage: ulog_reference.py FILE.ulg
"""
import struct
import sys

BASIC = {  # type: (struct code, size)
    'int8_t': ('b', 1), 'uint8_t': ('B', 1), 'int16_t': ('h', 2), 'uint16_t': ('H', 2),
    'int32_t': ('i', 4), 'uint32_t': ('I', 4), 'int64_t': ('q', 8), 'uint64_t': ('Q', 8),
    'float': ('f', 4), 'double': ('d', 8), 'bool': ('?', 1), 'char': ('c', 1),
}
VALUE_TOPICS = {'sensor_combined', 'sensor_accel', 'sensor_gyro', 'vehicle_gps_position', 'sensor_gps',
                'vehicle_magnetometer', 'sensor_mag', 'vehicle_air_data', 'airspeed', 'differential_pressure',
                'vehicle_attitude', 'vehicle_global_position', 'vehicle_local_position', 'wind_estimate', 'wind'}


def fields_of(formats, name, prefix=''):
    """Flat list of (name, code, size) of a definition, nested types expanded."""
    out = []
    for ftype, fname in formats[name]:
        count = 1
        array = '[' in ftype
        if array:
            ftype, n = ftype[:-1].split('[')
            count = int(n)
        for i in range(count):
            leaf = prefix + fname + ('[%d]' % i if array else '')
            if ftype in BASIC:
                out.append((leaf, BASIC[ftype][0], BASIC[ftype][1]))
            else:
                out.extend(fields_of(formats, ftype, leaf + '.'))
    return out


def text(b):
    return b.split(b'\0')[0].decode('utf-8', 'replace')


def main(path):
    f = open(path, 'rb').read()
    assert f[:7] == b'ULog\x01\x12\x35', 'not a ULog file'
    print('header', f[7], struct.unpack_from('<Q', f, 8)[0])
    formats, subs, data, params, multi = {}, {}, {}, {}, []
    dropouts = [0, 0]
    total = 0
    appended = []
    pos = 16
    while pos + 3 <= len(f):
        size, mtype = struct.unpack_from('<HB', f, pos)
        end = pos + 3 + size
        if appended and end > appended[0] and pos < appended[0]:
            pos = appended.pop(0)  # the main data ends before the appended offset: continue there
            continue
        if appended and pos >= appended[0]:
            appended.pop(0)
        if end > len(f):
            break
        body = f[pos + 3:end]
        c = chr(mtype)
        if c == 'B':
            offs = [o for o in struct.unpack_from('<3Q', body, 16) if o]
            if body[8] & 1 and offs:
                appended = offs[:]
                print('appended', *offs)
        elif c == 'F':
            name, rest = body.decode().split(':', 1)
            formats[name] = [tuple(x.split(' ')) for x in rest.split(';') if x]
        elif c == 'A':
            multi_id, msg_id = struct.unpack_from('<BH', body)
            topic = body[3:].decode()
            flds = fields_of(formats, topic)
            while flds and flds[-1][0].startswith('_padding'):
                flds.pop()
            subs[msg_id] = (topic, multi_id, flds)
            data.setdefault((topic, multi_id), [])
        elif c == 'D':
            topic, multi_id, flds = subs[struct.unpack_from('<H', body)[0]]
            values, off = {}, 2
            for leaf, code, sz in flds:
                values[leaf] = struct.unpack_from('<' + code, body, off)[0]
                off += sz
            data[(topic, multi_id)].append(values)
            total += 1
        elif c in 'IPM':
            b = body[1:] if c == 'M' else body
            klen = b[0]
            ktype, key = b[1:1 + klen].decode().split(' ')
            raw = b[1 + klen:]
            if c == 'P':
                params[key] = struct.unpack('<' + BASIC[ktype][0], raw)[0]
            elif c == 'I' and ktype.startswith('char['):
                print('info', key, text(raw).replace('\n', '\\n'))
            elif c == 'M':
                if body[0] and multi and multi[-1][0] == key:
                    multi[-1][1] += len(text(raw))
                else:
                    multi.append([key, len(text(raw))])
        elif c == 'O':
            dropouts[0] += 1
            dropouts[1] += struct.unpack_from('<H', body)[0]
        pos = end
    for (topic, multi_id), rows in sorted(data.items()):
        if not rows:
            continue
        print('count', topic, multi_id, len(rows), rows[0]['timestamp'], rows[-1]['timestamp'])
        if topic in VALUE_TOPICS:
            for i in sorted({0, len(rows) // 2, len(rows) - 1}):
                for k, v in rows[i].items():
                    if not k.startswith('_padding') and not isinstance(v, bytes):
                        print('value', topic, multi_id, i, k, repr(float(v)))
            for k, v in rows[0].items():
                if isinstance(v, float):
                    n = sum(1 for r in rows if r[k] < 0)
                    if n:
                        print('negative', topic, multi_id, k, n)
            for k in rows[0]:
                if k.endswith('_timestamp_relative'):  # 2147483647: no sample of that sensor in this row
                    print('valid', topic, multi_id, k, sum(1 for r in rows if r[k] != 2147483647))
    for k, v in sorted(params.items()):
        print('param', k, repr(float(v)))
    for key, length in multi:
        print('infomulti', key, length)
    print('dropouts', dropouts[0], dropouts[1])
    print('data', total)


if __name__ == '__main__':
    main(sys.argv[1])
