#!/usr/bin/env python3
"""Whether sweeps run apart give what one machine gives: for each PREFIX, PREFIX-sweep/runs
(the records) and PREFIX-report/tables.md (the report); the first is the reference. Records
are compared apart from `timing`; tables apart from the latency column (wall time).

    same_reports.py out/cluster/single out/cluster/slurm out/cluster/parallel
"""
import glob
import json
import os
import sys


def records(prefix):
    out = {}
    for path in glob.glob(os.path.join(prefix + "-sweep", "runs", "*.json")):
        with open(path, encoding="utf-8") as f:
            r = json.load(f)
        r.pop("timing", None)
        out[os.path.basename(path)] = r
    return out


def tables(prefix):
    with open(os.path.join(prefix + "-report", "tables.md"), encoding="utf-8") as f:
        lines = f.read().splitlines()
    kept, latency = [], None
    for line in lines:
        cells = line.split("|")
        if line.startswith("| strategy") and any("latency" in c for c in cells):
            latency = next(i for i, c in enumerate(cells) if "latency" in c)
        if latency is not None and line.startswith("|") and len(cells) > latency:
            cells[latency] = ""
        kept.append("|".join(cells))
    return kept


def main(prefixes):
    ref = prefixes[0]
    ref_records, ref_tables = records(ref), tables(ref)
    ok = True
    for other in prefixes[1:]:
        recs = records(other)
        same_records = recs == ref_records
        same_tables = tables(other) == ref_tables
        ok &= same_records and same_tables
        print(f"{os.path.basename(other)} against {os.path.basename(ref)}: {len(recs)} records "
              f"({'identical' if same_records else 'DIFFERENT'} apart from timing), tables.md "
              f"{'identical' if same_tables else 'DIFFERENT'} apart from latency")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
