#!/usr/bin/env python3
"""Compares the page's headless digest (web/browse.mjs JSON, element #digest) with the native
run's summary.json digest. Usage: check_digest.py page.json summary.json"""
import json
import sys

try:
    page = json.load(open(sys.argv[1]))
except (OSError, ValueError) as e:
    print(f"no result from the browser ({e})")
    sys.exit(1)
reading = page["second"]
wasm = (reading.get("digest") or "").strip()
native = json.load(open(sys.argv[2]))["digest"]
print(f"wasm   {wasm or '(none)'} ({reading.get('status')}; error: {reading.get('error')})")
print(f"native {native}")
if page["errors"]:
    print("console errors: " + " | ".join(page["errors"][:5]))
sys.exit(0 if wasm == native and not page["errors"] else 1)
