#!/usr/bin/env python3
"""Cuts the units of `pongsearch reproduce --list-units` into waves for Slurm.

A unit's wave is one more than the latest wave of its needs, so every unit of a wave can run
at once once the waves before it are done. Each wave is written as up to two files in OUTDIR:
`NN-untimed.jsonl` and `NN-timed.jsonl` (units that play against the real clock, to run with a
machine to themselves). Prints the files written, in order.

    python3 waves.py units.jsonl waves/
"""

import json
import os
import sys


def waves(units):
    """The wave of each unit, by id; refuses needs that are not listed or that loop."""
    by_id = {u["unit"]: u for u in units}
    wave = {}

    def of(uid, seen=()):
        if uid in wave:
            return wave[uid]
        if uid in seen:
            raise SystemExit(f"waves.py: the needs of {uid} loop")
        if uid not in by_id:
            raise SystemExit(f"waves.py: {seen[-1]} needs {uid}, which is not listed")
        w = 1 + max((of(n, seen + (uid,)) for n in by_id[uid]["needs"]), default=-1)
        wave[uid] = w
        return w

    for u in units:
        of(u["unit"])
    return wave


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: waves.py UNITS.jsonl OUTDIR")
    with open(sys.argv[1], encoding="utf-8") as f:
        units = [json.loads(line) for line in f if line.strip()]
    wave = waves(units)
    os.makedirs(sys.argv[2], exist_ok=True)
    files = {}
    for u in units:
        kind = "timed" if u.get("timed") else "untimed"
        name = os.path.join(sys.argv[2], f"{wave[u['unit']]:02d}-{kind}.jsonl")
        files.setdefault(name, []).append(json.dumps(u))
    for name in sorted(files):
        with open(name, "w", encoding="utf-8") as f:
            f.write("\n".join(files[name]) + "\n")
        print(name)


if __name__ == "__main__":
    main()
