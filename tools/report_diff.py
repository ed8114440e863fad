#!/usr/bin/env python3
"""Diff the report.json files of two sets of job folders, ignoring what is
expected to change between runs (timings: every key `ms` or `*_ms`, the
version, the compute pool, peak memory; floats within 1e-12 relatively, as
sums taken in parallel differ in the last bit). Used to show that a refactor changes no result.

usage: tools/report_diff.py BEFORE_DIR AFTER_DIR
  each DIR holds job folders (DIR/JOB/report.json), e.g. two
  `flatcut segment --out DIR MESH...` runs of two builds.
Prints one line per differing value (path: before -> after) and a summary;
exits 1 when any job differs or is missing on one side.
"""
import json
import math
import os
import sys

IGNORED = {"timings_ms", "flatcut_version", "compute", "peak_rss_mb"}

# Floats equal to this share: sums taken in parallel differ in the last bit.
REL = 1e-12


def ignored(key):
    return key in IGNORED or key == "ms" or key.endswith("_ms")


def walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if ignored(k):
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: {'missing' if k not in a else a[k]!r} -> "
                           f"{'missing' if k not in b else b[k]!r}")
            else:
                walk(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} items -> {len(b)} items")
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", out)
    elif isinstance(a, float) and isinstance(b, float):
        if not (abs(a - b) <= REL * max(abs(a), abs(b)) or (math.isnan(a) and math.isnan(b))):
            out.append(f"{path}: {a!r} -> {b!r}")
    elif a != b:
        out.append(f"{path}: {a!r} -> {b!r}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    before, after = sys.argv[1], sys.argv[2]
    jobs = sorted(set(os.listdir(before)) | set(os.listdir(after)))
    differing = 0
    for job in jobs:
        fa, fb = (os.path.join(d, job, "report.json") for d in (before, after))
        if not (os.path.isfile(fa) and os.path.isfile(fb)):
            if os.path.isfile(fa) or os.path.isfile(fb):
                print(f"{job}: report on one side only")
                differing += 1
            continue
        out = []
        walk(json.load(open(fa)), json.load(open(fb)), "", out)
        if out:
            differing += 1
            print(f"{job}: {len(out)} differences")
            for line in out[:20]:
                print(f"  {line}")
        else:
            print(f"{job}: same")
    print(f"{differing} of {len(jobs)} jobs differ")
    sys.exit(1 if differing else 0)


if __name__ == "__main__":
    main()
