#!/usr/bin/env python3
"""Writes fuzz/png_seeds/: small PNGs of every colour type and bit depth (interlaced, palette
with tRNS, 16-bit), and headers that must be refused (oversized, truncated, bad CRC)."""
import os, struct, zlib

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "png_seeds")
os.makedirs(out, exist_ok=True)

def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)

def png(w, h, depth, ctype, rows, interlace=0, extra=b""):
    ihdr = struct.pack(">IIBBBBB", w, h, depth, ctype, 0, 0, interlace)
    raw = b"".join(b"\0" + r for r in rows)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")

def save(name, data):
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)

rgba = [bytes(sum(([x * 40, y * 60, 128, 200] for x in range(4)), [])) for y in range(3)]
save("rgba8_4x3.png", png(4, 3, 8, 6, rgba))
save("rgb8_4x3.png", png(4, 3, 8, 2, [bytes(sum(([x * 40, y * 60, 9] for x in range(4)), [])) for y in range(3)]))
save("gray1_8x2.png", png(8, 2, 1, 0, [b"\xa5", b"\x5a"]))
save("gray16_2x2.png", png(2, 2, 16, 0, [b"\x12\x34\xff\xff", b"\x00\x01\x80\x00"]))
save("graya8_2x2.png", png(2, 2, 8, 4, [b"\x10\x20\x30\x40", b"\x50\x60\x70\x80"]))
save("rgba16_1x1.png", png(1, 1, 16, 6, [b"\x01\x02\x03\x04\x05\x06\x07\x08"]))
pal = chunk(b"PLTE", b"\xff\x00\x00\x00\xff\x00\x00\x00\xff") + chunk(b"tRNS", b"\x80")
save("palette_trns_4x1.png", png(4, 1, 2, 3, [b"\x1b"], extra=pal))
# Adam7: 9 x 9 RGB in its seven passes (a zero filter byte per row of each pass; zero pixels).
passes = [(2, 2), (1, 2), (3, 1), (2, 3), (5, 2), (4, 5), (9, 4)]  # (width, rows) of each pass
raw = b"".join((b"\0" + bytes(3 * w)) * r for w, r in passes)
save("interlaced_rgb_9x9.png", b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 9, 9, 8, 2, 0, 0, 1)) +
     chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
# Refused: headers beyond the limits (no pixel data behind them), a truncated file, a bad CRC.
huge = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 6, 0, 0, 0))
save("huge_100000x100000.png", huge + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))
save("too_many_pixels_16384x16384.png", b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 16384, 16384, 8, 0, 0, 0, 0)) + chunk(b"IEND", b""))
good = png(4, 3, 8, 6, rgba)
save("truncated.png", good[: len(good) - 20])
bad = bytearray(good); bad[30] ^= 0xff
save("bad_crc.png", bytes(bad))
