#!/usr/bin/env python3
"""The declared MSRV (workspace `rust-version`) is true of the dependencies.

Only one toolchain is installed where CI runs, so the MSRV is checked in two halves:
clippy's `incompatible_msrv` lint (in `cargo clippy ... -D warnings`) reads `rust-version` and
rejects any use of std newer than it in our own code, and this script rejects any locked
dependency, normal or dev, built for this host, that declares a `rust-version` above ours
(cargo would refuse to build it with the declared toolchain). Exit 1 naming them.
"""
import json
import subprocess
import sys


def version(v: str) -> tuple:
    """`1.89` and `1.89.0` alike, as (1, 89, 0)."""
    parts = [int(x) for x in v.split(".")]
    return tuple(parts + [0] * (3 - len(parts)))


def main() -> int:
    host = next(
        line.split()[1]
        for line in subprocess.run(
            ["rustc", "-vV"], check=True, capture_output=True, text=True
        ).stdout.splitlines()
        if line.startswith("host:")
    )
    meta = json.loads(
        subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--locked", "--filter-platform", host],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
    packages = {p["id"]: p for p in meta["packages"]}
    members = set(meta["workspace_members"])
    declared = {packages[m]["rust_version"] for m in members}
    if None in declared or len(declared) != 1:
        print(f"every workspace member must inherit one rust-version, got {declared}")
        return 1
    msrv = declared.pop()
    too_new = sorted(
        (p["name"], p["version"], p["rust_version"])
        for i, p in packages.items()
        if i not in members
        and p.get("rust_version")
        and version(p["rust_version"]) > version(msrv)
    )
    if too_new:
        for name, ver, rv in too_new:
            print(f"{name} {ver} needs rust {rv} > the declared rust-version {msrv}")
        return 1
    floor = max(
        (version(p["rust_version"]), p["name"])
        for i, p in packages.items()
        if i not in members and p.get("rust_version")
    )
    print(f"rust-version {msrv}: no dependency needs more (highest: {floor[1]}, "
          f"{'.'.join(map(str, floor[0]))})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
