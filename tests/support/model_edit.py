# SPDX-License-Identifier: BSD-3-Clause
"""Models as a hostile or careless writer makes them: a valid file's JSON header edited and its
checksum recomputed (docs/model-format.md), so that only the validator stands in the way."""
import json
import struct
import zlib


def rewrite_model(src, dst, edit):
    """Writes to `dst` the model `src` with `edit(header)` applied to its JSON header."""
    with open(src, "rb") as f:
        data = f.read()
    h, p = struct.unpack_from("<II", data, 12)
    header = json.loads(data[24:24 + h])
    edit(header)
    text = json.dumps(header).encode()
    body = text + data[24 + h:24 + h + p]
    with open(dst, "wb") as f:
        f.write(data[:12] + struct.pack("<III", len(text), p, zlib.crc32(body)) + body)
    return dst
