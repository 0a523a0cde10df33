"""Table and SVG plot of criterion's `decision` group: median time of one ego decision
against the number of neighbours, one line per mode and horizon.

Usage: python3 plot_cost.py <criterion group folder> <output folder>
"""
import json
import math
import os
import sys


def medians(group):
    """{(mode, horizon): {neighbours: median ms}} from criterion's estimates."""
    out = {}
    for bench in sorted(os.listdir(group)):
        if "_adaptive_N" not in bench:
            continue
        mode, horizon = bench.split("_adaptive_N")
        for n in os.listdir(os.path.join(group, bench)):
            est = os.path.join(group, bench, n, "new", "estimates.json")
            if n.isdigit() and os.path.exists(est):
                with open(est) as f:
                    ns = json.load(f)["median"]["point_estimate"]
                out.setdefault((mode, int(horizon)), {})[int(n)] = ns / 1e6
    return out


def table(data):
    counts = sorted({n for line in data.values() for n in line})
    rows = ["| mode | N | " + " | ".join(f"{n} neighbours" for n in counts) + " |",
            "| --- | --- | " + " | ".join("---" for _ in counts) + " |"]
    for (mode, horizon), line in sorted(data.items()):
        cells = [f"{line[n]:.3g} ms" if n in line else "-" for n in counts]
        rows.append(f"| {mode} | {horizon} | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def svg(data, width=640, height=420):
    """A log-log line plot: x = neighbours, y = median ms; the 10 ms budget dashed."""
    left, right, top, bottom = 70, 170, 30, 50
    xs = sorted({n for line in data.values() for n in line})
    ys = [v for line in data.values() for v in line.values()] + [10.0]
    x0, x1 = math.log10(min(xs)), math.log10(max(xs))
    y0, y1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
    px = lambda n: left + (math.log10(n) - x0) / (x1 - x0) * (width - left - right)
    py = lambda v: height - bottom - (math.log10(v) - y0) / (y1 - y0) * (height - top - bottom)
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"]
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12">',
             f'<rect width="{width}" height="{height}" fill="white"/>']
    for e in range(y0, y1 + 1):
        y = py(10.0 ** e)
        parts.append(f'<line x1="{left}" x2="{width - right}" y1="{y:.1f}" y2="{y:.1f}" stroke="#ddd"/>')
        parts.append(f'<text x="{left - 6}" y="{y + 4:.1f}" text-anchor="end">{10.0 ** e:g} ms</text>')
    for n in xs:
        x = px(n)
        parts.append(f'<line x1="{x:.1f}" x2="{x:.1f}" y1="{top}" y2="{height - bottom}" stroke="#eee"/>')
        parts.append(f'<text x="{x:.1f}" y="{height - bottom + 16}" text-anchor="middle">{n}</text>')
    parts.append(f'<text x="{(left + width - right) / 2:.1f}" y="{height - 12}" text-anchor="middle">neighbours</text>')
    budget = py(10.0)
    parts.append(f'<line x1="{left}" x2="{width - right}" y1="{budget:.1f}" y2="{budget:.1f}" stroke="black" stroke-dasharray="6,4"/>')
    parts.append(f'<text x="{left + 6}" y="{budget - 5:.1f}">10 ms budget (issue 8: p99 at 1600 veh/h/lane)</text>')
    parts.append(f'<text x="{left}" y="{top - 6}">median time of one adaptive ego decision</text>')
    for i, ((mode, horizon), line) in enumerate(sorted(data.items())):
        c = colours[i % len(colours)]
        pts = " ".join(f"{px(n):.1f},{py(v):.1f}" for n, v in sorted(line.items()))
        parts.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="2"/>')
        ly = top + 20 + 18 * i
        parts.append(f'<line x1="{width - right + 6}" x2="{width - right + 26}" y1="{ly + 40}" y2="{ly + 40}" stroke="{c}" stroke-width="2"/>')
        parts.append(f'<text x="{width - right + 30}" y="{ly + 44}">{mode}, N = {horizon}</text>')
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def main():
    group, out = sys.argv[1], sys.argv[2]
    data = medians(group)
    if not data:
        sys.exit(f"plot_cost: no criterion estimates under {group}")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write("# Cost of one adaptive ego decision (criterion median)\n\n")
        f.write("From `scripts/bench_cost.sh` (benches/core.rs, group `decision`).\n\n")
        f.write(table(data))
    with open(os.path.join(out, "cost.svg"), "w") as f:
        f.write(svg(data))
    print(table(data), end="")


if __name__ == "__main__":
    main()
