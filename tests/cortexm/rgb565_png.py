#!/usr/bin/env python3
"""A raw RGB565 frame (little-endian uint16, R in bits 15-11) as an 8-bit PNG.

    rgb565_png.py IN.rgb565 WIDTH HEIGHT OUT.png

Each 5- or 6-bit code c of top t becomes round(c * 255 / t), the sRGB code
the panel would show. Standard library only (zlib, struct).
"""
import struct
import sys
import zlib


def main():
    src, width, height, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    data = open(src, "rb").read()
    if len(data) != 2 * width * height:
        sys.exit(f"{src}: {len(data)} bytes, not {width} x {height} x 2")
    px = struct.unpack(f"<{width * height}H", data)
    rows = bytearray()
    for y in range(height):
        rows.append(0)  # filter: none
        for v in px[y * width:(y + 1) * width]:
            r, g, b = v >> 11, (v >> 5) & 63, v & 31
            rows += bytes(((r * 255 + 15) // 31, (g * 255 + 31) // 63, (b * 255 + 15) // 31))

    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body
                + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))

    png = (b"\x89PNG\r\n\x1a\n"
           + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(bytes(rows), 9)) + chunk(b"IEND", b""))
    open(out, "wb").write(png)


if __name__ == "__main__":
    main()
