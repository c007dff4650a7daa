#!/usr/bin/env python3
"""How many messages of an MCAP file cut at byte CUT can be read back, by an
independent reading: the records are walked here by the spec
(https://mcap.dev/spec), and a chunk cut short is decompressed as a stream
by the official decompressors the mcap package uses (zstandard, lz4.frame),
keeping every record complete in what they give. For tests/run.rs and
tests/record.rs, which compare modelsight's reader with it.

    python3 tests/data/mcap/cut_expectation.py FILE.mcap CUT...

Prints one JSON object per cut: {"cut", "messages", "log_times"} (the log
times of the messages kept, in file order).
"""
import json
import struct
import sys

import lz4.frame
import zstandard

MAGIC = b"\x89MCAP0\r\n"


def records(buf):
    """(opcode, body) of each complete record in buf, and the bytes left."""
    at = 0
    out = []
    while at + 9 <= len(buf):
        op, n = buf[at], struct.unpack_from("<Q", buf, at + 1)[0]
        if at + 9 + n > len(buf):
            break
        out.append((op, buf[at + 9: at + 9 + n]))
        at += 9 + n
    return out, len(buf) - at


def stream_decompress(compression, data):
    """As much of a chunk's records as the available bytes give."""
    if compression == "":
        return data
    out = bytearray()
    try:
        if compression == "zstd":
            d = zstandard.ZstdDecompressor().decompressobj()
            out += d.decompress(data)
        elif compression == "lz4":
            d = lz4.frame.LZ4FrameDecompressor()
            # Feed in pieces: the decompressor gives each complete block.
            for k in range(0, len(data), 4096):
                out += d.decompress(data[k: k + 4096])
        else:
            raise ValueError(compression)
    except Exception:
        pass
    return bytes(out)


def message_times(body_records):
    return [struct.unpack_from("<Q", b, 6)[0] for op, b in body_records if op == 0x05]


def expected(data):
    if not data.startswith(MAGIC):
        return []
    top, _ = records(data[8:])
    times = []
    for op, body in top:
        if op == 0x05:
            times += message_times([(op, body)])
        elif op == 0x06:
            times += chunk_times(body, whole=True)
    # The record the cut falls in, if it is a chunk.
    at = 8 + sum(9 + len(b) for _, b in top)
    rest = data[at:]
    if len(rest) >= 9 and rest[0] == 0x06:
        times += chunk_times(rest[9:], whole=False)
    return times


def chunk_times(body, whole):
    if len(body) < 32:
        return []
    (clen,) = struct.unpack_from("<I", body, 28)
    if len(body) < 32 + clen + 8:
        return []
    compression = body[32: 32 + clen].decode()
    (records_len,) = struct.unpack_from("<Q", body, 32 + clen)
    stored = body[40 + clen: 40 + clen + records_len]
    (size,) = struct.unpack_from("<Q", body, 16)
    inner = stream_decompress(compression, stored)[:size]
    recs, _ = records(inner)
    return message_times(recs)


def main():
    data = open(sys.argv[1], "rb").read()
    for cut in map(int, sys.argv[2:]):
        t = expected(data[:cut])
        print(json.dumps({"cut": cut, "messages": len(t), "log_times": t}))


if __name__ == "__main__":
    main()
