#!/usr/bin/env python3
"""compare_results.py A B: two devreach-experiment output folders, field by field.

results.json: every field, recursively, equal as written (the wall-clock fields "wall_s" and the
run's "mode", inproc or can, aside); csv/reaches.csv: every reach, row by row, as written (3
decimals); csv/map_*.csv (the firmware's maps before and after training and the oracle's, read
back from devreach-fw's core in the two-process run): cell by cell. Prints each difference with
its path and a count of the fields compared; exit 0 when all are equal, 1 otherwise, 2 when a
file is missing."""
import csv
import json
import os
import sys

IGNORED = {"wall_s", "mode"}


def walk(a, b, path, diffs, counts):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in IGNORED:
                continue
            if k not in a or k not in b:
                diffs.append(f"{path}/{k}: only in {'B' if k not in a else 'A'}")
                continue
            walk(a[k], b[k], f"{path}/{k}", diffs, counts)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            diffs.append(f"{path}: {len(a)} items vs {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", diffs, counts)
    else:
        counts[0] += 1
        if a != b or type(a) is not type(b):
            diffs.append(f"{path}: {a!r} vs {b!r}")


def rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    a, b = sys.argv[1], sys.argv[2]
    diffs, counts = [], [0]
    try:
        with open(os.path.join(a, "results.json")) as f:
            ja = json.load(f)
        with open(os.path.join(b, "results.json")) as f:
            jb = json.load(f)
    except (OSError, ValueError) as e:
        print(f"compare_results: {e}")
        return 2
    walk(ja, jb, "results.json", diffs, counts)
    n_json = counts[0]
    csvs = ["reaches.csv"] + sorted(
        n for n in os.listdir(os.path.join(a, "csv")) if n.startswith("map_") and n.endswith(".csv"))
    n_rows = 0
    for name in csvs:
        pa, pb = os.path.join(a, "csv", name), os.path.join(b, "csv", name)
        if not os.path.exists(pb):
            diffs.append(f"csv/{name}: missing in B")
            continue
        ra, rb = rows(pa), rows(pb)
        if len(ra) != len(rb):
            diffs.append(f"csv/{name}: {len(ra)} rows vs {len(rb)}")
        for i, (x, y) in enumerate(zip(ra, rb)):
            n_rows += 1
            if x != y:
                diffs.append(f"csv/{name} row {i}: {','.join(x)} vs {','.join(y)}")
    for d in diffs[:40]:
        print("DIFFERENT " + d)
    if len(diffs) > 40:
        print(f"... and {len(diffs) - 40} more differences")
    print(f"compare_results: {n_json} results.json fields, {n_rows} rows of {len(csvs)} CSVs "
          f"({', '.join(csvs)}): {'all equal' if not diffs else f'{len(diffs)} differences'}")
    return 0 if not diffs else 1


if __name__ == "__main__":
    sys.exit(main())
