#!/usr/bin/env python3
"""Checks one headless-browser load of the lab (the JSON of web/browse.mjs): the status line
shows the simulation running on the expected backend with steps advancing between two readings,
no error reached the console or the error box, and the screenshot shows the swimmer (its red and
yellow arms) in the 3D view.

Usage: check_page.py page.json shot.png WebGL2|WebGPU"""
import json
import re
import struct
import sys
import zlib


def read_png(path):
    """RGB(A) 8-bit, non-interlaced PNG → (width, height, channels, rows of bytes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, "unsupported PNG"
            ch = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * ch
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - ch] if i >= ch else 0
            b = prev[i]
            c = prev[i - ch] if i >= ch else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
        rows.append(line)
        prev = line
    return w, h, ch, rows


def main():
    page_json, png, want = sys.argv[1:4]
    problems = []
    try:
        page = json.load(open(page_json))
    except (OSError, ValueError) as e:
        print(f"problem: no result from the browser ({e})")
        sys.exit(1)

    def steps(reading):
        m = re.search(r"step (\d+)", reading.get("status") or "")
        return int(m.group(1)) if m else -1

    first, second = page["first"], page["second"]
    print(f"status: {second.get('status')}")
    for r in (first, second):
        status = r.get("status") or ""
        if not status.startswith("running"):
            problems.append(f"the lab is not running: status `{status}`")
        if want not in status:
            problems.append(f"backend is not {want}: status `{status}`")
        if r.get("error"):
            problems.append(f"error box shown: {r['error']}")
    if not 0 < steps(first) < steps(second):
        problems.append(f"steps do not advance: {steps(first)} then {steps(second)}")
    if page["errors"]:
        problems.append("console errors: " + " | ".join(page["errors"][:5]))
    w, h, ch, rows = read_png(png)
    # The 3D view is right of the controls panel and above the plots.
    red = yellow = 0
    for y in range(int(0.03 * h), int(0.55 * h)):
        row = rows[y]
        for x in range(int(0.25 * w), int(0.98 * w)):
            r, g, b = row[x * ch], row[x * ch + 1], row[x * ch + 2]
            if r > 110 and r > 1.5 * g and r > 1.5 * b:
                red += 1
            if r > 110 and 0.75 * r < g <= r and b < 0.6 * g:
                yellow += 1
    print(f"screenshot {w}x{h}: red-arm pixels {red}, yellow-arm pixels {yellow}")
    if red < 30 or yellow < 30:
        problems.append(f"the swimmer is not drawn in the view (red {red}, yellow {yellow} pixels)")
    for p in problems:
        print("problem:", p)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
