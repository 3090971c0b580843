#!/usr/bin/env python3
"""One build for both README commands (issue 34): fails when the test command compiled again a
crate that the lab's build had compiled, with the same features or more.

Reads cargo's `--message-format=json` output of `cargo build --release` (first argument) and of
`cargo test --release --no-run` (second). A crate only the tests use, or one the tests need with
other features for another purpose (not a superset of the build's), is new work, not a rebuild.
The lab crate itself is expected to compile for its test targets.
"""
import json
import sys


def artifacts(path):
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line.startswith("{"):
                continue
            msg = json.loads(line)
            if msg.get("reason") == "compiler-artifact":
                yield msg


def key(msg):
    return (msg["package_id"], msg["target"]["name"], tuple(msg["target"]["kind"]))


def main():
    build, test = sys.argv[1], sys.argv[2]
    built = {}
    for msg in artifacts(build):
        built.setdefault(key(msg), []).append(set(msg.get("features", [])))
    rebuilt = []
    compiled = 0
    for msg in artifacts(test):
        if msg.get("fresh", True):
            continue
        compiled += 1
        if msg["package_id"].startswith("path+"):
            continue  # the lab crate (and nothing else lives in this workspace)
        features = set(msg.get("features", []))
        if any(features >= had for had in built.get(key(msg), [])):
            name = msg["target"]["name"]
            rebuilt.append(f"{name} ({', '.join(sorted(features)) or 'no features'})")
    print(f"one build: the test command compiled {compiled} units; "
          f"{len(rebuilt)} of them had been built by `cargo build --release`")
    if rebuilt:
        print("rebuilt by the test command: " + "; ".join(sorted(rebuilt)))
        print("fix: ask in [dependencies] for the features the dev-dependencies turn on "
              "(README \"Two commands, one build\")")
        sys.exit(1)


if __name__ == "__main__":
    main()
