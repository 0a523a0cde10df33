#!/usr/bin/env python3
"""The summaries a study file asks for in its `[summary]` table, from its sweeps' records.

usage: summaries.py STUDY.toml OUT_DIR

OUT_DIR is the folder `lanegame sweep STUDY.toml --out OUT_DIR` ran into (a folder per named
sweep). `[summary.classifier]` (`out`, and `rows`: each `sweeps` and a `label`) becomes the
AUC table of scripts/lib/classifier.py; `[summary.payoff]` (`out`, and `pairs`: each `first`,
`second`, an optional `second_strategy` and a `label`) the pairs by seed of
scripts/lib/payoff.py. Paths in the file are relative to it. A row or pair whose sweeps have
no records yet is left out, as the summary covers what has been run. Needs Python 3.11+
(tomllib).
"""
import os
import subprocess
import sys

try:
    import tomllib
except ImportError:  # Python < 3.11
    sys.exit("summaries.py: needs Python 3.11 or newer (tomllib); run it with .venv/bin/python")

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip().splitlines()[2])
    study, out = sys.argv[1], sys.argv[2]
    with open(study, "rb") as f:
        data = tomllib.load(f)
    names = {s["name"] for s in data.get("sweep", [])}
    base = os.path.dirname(os.path.abspath(study))

    def label(entry, where):
        text = entry["label"]
        if ":" in text:  # the scripts take "FOLDERS:LABEL" and split at the last colon
            sys.exit(f"{study}: {where}: label {text!r} has a colon, expected a label without one")
        return text

    def runs(name, where):
        if name not in names:
            sys.exit(f"{study}: {where}: `{name}` is not the name of a [[sweep]] of this file")
        d = os.path.join(out, name, "runs")
        return d if os.path.isdir(d) else None

    summary = data.get("summary", {})
    if not summary:
        sys.exit(f"{study}: no [summary] table: nothing to summarise")
    if "classifier" in summary:
        c = summary["classifier"]
        specs = []
        for i, row in enumerate(c.get("rows", [])):
            dirs = [runs(n, f"summary.classifier.rows[{i}]") for n in row["sweeps"]]
            if all(dirs):
                specs.append(",".join(dirs) + ":" + label(row, f"summary.classifier.rows[{i}]"))
        subprocess.run([sys.executable, os.path.join(HERE, "classifier.py"), os.path.join(base, c["out"]), *specs], check=True)
    if "payoff" in summary:
        p = summary["payoff"]
        specs = []
        for i, pair in enumerate(p.get("pairs", [])):
            a, b = (runs(pair[k], f"summary.payoff.pairs[{i}]") for k in ("first", "second"))
            if a and b:
                strategy = pair.get("second_strategy")
                specs.append(f"{a}|{b}" + (f"@{strategy}" if strategy else "") + ":" + label(pair, f"summary.payoff.pairs[{i}]"))
        subprocess.run([sys.executable, os.path.join(HERE, "payoff.py"), os.path.join(base, p["out"]), *specs], check=True)


if __name__ == "__main__":
    main()
