"""Sets the format version of a polydem state or checkpoint file and recomputes its
checksum, as another polydem version would have written it (tests only).

  set_format_version.py FILE VERSION

The version is the u32 at byte 8 (after the 8-byte magic); the checksum is the
trailing u64 FNV-1a of every byte before it.
"""
import struct
import sys


def fnv1a(data):
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


path, version = sys.argv[1], int(sys.argv[2])
data = bytearray(open(path, "rb").read())
data[8:12] = struct.pack("<I", version)
data[-8:] = struct.pack("<Q", fnv1a(bytes(data[:-8])))
open(path, "wb").write(bytes(data))
