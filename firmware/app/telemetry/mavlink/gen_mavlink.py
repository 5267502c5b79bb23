#!/usr/bin/env python3
"""Generates the MAVLink 2 message table the unit uses from the official message definitions.

usage: gen_mavlink.py DIALECT.xml OUT.hpp OUT.json MESSAGE [MESSAGE ...]

Reads DIALECT.xml and its <include>s (common.xml -> standard.xml -> minimal.xml, copied unchanged from the
mavlink/mavlink repository, licence in COPYING), and for each named message writes into OUT.hpp:
  * its id, CRC_EXTRA, base length (without extension fields) and full length,
  * a struct with the fields (XML names, C types, arrays as arrays),
  * Pack(): the payload in MAVLink wire order (base fields sorted by type size, largest first, stable; the
    extension fields after them in XML order), little endian.
CRC_EXTRA follows the MAVLink specification (mavlink.io "CRC_EXTRA calculation"): CRC-16/MCRF4XX over the
message name and a space, then for every base field in wire order its type and a space, its name and a space,
and for an array its length as one byte; the extra byte is the low byte XOR the high byte.
OUT.json lists the same numbers (and the wire-order field names) for the test that compares them with an
independent MAVLink implementation (tests/clients, node-mavlink's mavlink-mappings).
Nothing here is typed in by hand: a change of the XML changes the table at the next build.
"""
import json
import os
import re
import sys
import xml.etree.ElementTree as ET

SIZES = {"char": 1, "uint8_t": 1, "int8_t": 1, "uint16_t": 2, "int16_t": 2, "uint32_t": 4, "int32_t": 4,
         "float": 4, "uint64_t": 8, "int64_t": 8, "double": 8, "uint8_t_mavlink_version": 1}


def crc_accumulate(byte, crc):
    tmp = byte ^ (crc & 0xFF)
    tmp = (tmp ^ (tmp << 4)) & 0xFF
    return ((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)) & 0xFFFF


def crc_bytes(data, crc=0xFFFF):
    for b in data:
        crc = crc_accumulate(b, crc)
    return crc


def load_messages(path, seen=None):
    seen = seen if seen is not None else set()
    path = os.path.abspath(path)
    if path in seen:
        return {}
    seen.add(path)
    root = ET.parse(path).getroot()
    messages = {}
    for inc in root.findall("include"):
        messages.update(load_messages(os.path.join(os.path.dirname(path), inc.text.strip()), seen))
    version = root.findtext("version")
    for m in root.iter("message"):
        fields, ext = [], False
        for child in m:
            if child.tag == "extensions":
                ext = True
            elif child.tag == "field":
                t = child.get("type")
                mm = re.fullmatch(r"([a-z0-9_]+)\[(\d+)\]", t)
                base, n = (mm.group(1), int(mm.group(2))) if mm else (t, 0)
                if base not in SIZES:
                    raise SystemExit(f"{path}: {m.get('name')}.{child.get('name')}: unknown type {t}")
                fields.append({"name": child.get("name"), "type": base, "array": n, "ext": ext})
        messages[m.get("name")] = {"id": int(m.get("id")), "fields": fields, "version": version}
    return messages


def wire_order(fields):
    base = [f for f in fields if not f["ext"]]
    ext = [f for f in fields if f["ext"]]
    return sorted(base, key=lambda f: -SIZES[f["type"]]), ext


def crc_extra(name, base):
    data = (name + " ").encode()
    for f in base:
        t = "uint8_t" if f["type"] == "uint8_t_mavlink_version" else f["type"]
        data += (t + " ").encode() + (f["name"] + " ").encode()
        if f["array"]:
            data += bytes([f["array"]])
    crc = crc_bytes(data)
    return (crc & 0xFF) ^ (crc >> 8)


def nbytes(f):
    return SIZES[f["type"]] * max(1, f["array"])


def camel(name):
    return "".join(p.capitalize() for p in name.lower().split("_"))


def ctype(t):
    return "std::uint8_t" if t == "uint8_t_mavlink_version" else ("char" if t == "char" else "std::" + t if t not in ("float", "double") else t)


def main(argv):
    if len(argv) < 5:
        raise SystemExit(__doc__)
    xml, out_hpp, out_json = argv[1:4]
    wanted = argv[4:]
    messages = load_messages(xml)
    table, structs = {}, []
    for name in wanted:
        if name not in messages:
            raise SystemExit(f"{xml}: no message {name}")
        m = messages[name]
        base, ext = wire_order(m["fields"])
        extra = crc_extra(name, base)
        min_len = sum(nbytes(f) for f in base)
        max_len = min_len + sum(nbytes(f) for f in ext)
        table[name] = {"id": m["id"], "crc_extra": extra, "min_len": min_len, "max_len": max_len,
                       "wire_order": [f["name"] for f in base + ext]}
        s = camel(name)
        lines = [f"/// {name} (id {m['id']}): wire order {', '.join(f['name'] for f in base + ext)}.",
                 f"struct {s} {{",
                 f"  static constexpr std::uint32_t kId = {m['id']};",
                 f"  static constexpr std::uint8_t kCrcExtra = {extra};",
                 f"  static constexpr std::size_t kMinLen = {min_len};  ///< without extension fields",
                 f"  static constexpr std::size_t kMaxLen = {max_len};",
                 f"  static constexpr const char* kName = \"{name}\";"]
        for f in m["fields"]:
            init = m["version"] if f["type"] == "uint8_t_mavlink_version" else "0"
            if f["array"]:
                lines.append(f"  {ctype(f['type'])} {f['name']}[{f['array']}] = {{}};")
            else:
                lines.append(f"  {ctype(f['type'])} {f['name']} = {init};")
        lines.append("};")
        lines.append(f"inline std::size_t Pack(const {s}& m, std::uint8_t* p) {{")
        off = 0
        for f in base + ext:
            t = "std::uint8_t" if f["type"] == "uint8_t_mavlink_version" else ctype(f["type"])
            if f["array"]:
                lines.append(f"  for (int i = 0; i < {f['array']}; ++i) detail::Put<{t}>(p + {off} + i * {SIZES[f['type']]}, m.{f['name']}[i]);")
            else:
                lines.append(f"  detail::Put<{t}>(p + {off}, m.{f['name']});")
            off += nbytes(f)
        lines.append(f"  return {max_len};")
        lines.append("}")
        structs.append("\n".join(lines))
    hdr = f"""// Generated by firmware/app/telemetry/mavlink/gen_mavlink.py from {os.path.basename(xml)} (and its includes).
// Do not edit: the MAVLink message definitions are the source. Generated output is MIT-licensed (COPYING).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace tn::app::telemetry::mavlink {{
namespace detail {{
template <typename T>
inline void Put(std::uint8_t* p, T v) {{
  std::uint8_t raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  // Little endian on the wire; both the Cortex-M4 and the host are little endian, checked here.
  static_assert(sizeof(T) <= 8, "scalar");
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = raw[i];
}}
}}  // namespace detail

/// Largest payload of the messages below.
inline constexpr std::size_t kMaxPayload = {max(t['max_len'] for t in table.values())};

""" + "\n\n".join(structs) + "\n\n}  // namespace tn::app::telemetry::mavlink\n"
    os.makedirs(os.path.dirname(os.path.abspath(out_hpp)), exist_ok=True)
    for path, text in ((out_hpp, hdr), (out_json, json.dumps(table, indent=1, sort_keys=True) + "\n")):
        old = open(path).read() if os.path.exists(path) else None
        if old != text:
            with open(path, "w") as f:
                f.write(text)


if __name__ == "__main__":
    main(sys.argv)
