#!/usr/bin/env python3
"""The classifier of SUMO drivers from lanegame run records (issue 9), standard library only.

usage: classifier.py OUT_MD RUNS_DIR[,RUNS_DIR...][:LABEL] ...

For each folder of run records (or folders pooled, comma-separated): the AUC of the final P0 against the true type (positive:
`aggressive`, negative: `cautious`; scored: neighbours with at least one belief update, as
`lanegame report` scores them) with a 95 % interval (Hanley and McNeil 1982), accuracy at
P0 = 0.5, the interval again with whole runs resampled (bootstrap, 1000 rounds: the
neighbours of one run are not independent), updates per neighbour by type, the AUC of the number of updates alone, and the AUC
of P0 at 0, 2, 5, 10 and 20 s after the first change of P0 (neighbours still in range then),
and the AUC by how long a neighbour was in range (under 10 s, 10-30 s, longer).
Records with a per-comparison log (trace seeds) add the AUC over the neighbours most of whose
comparisons found them in a queue (a leader under 10 m ahead) and over the others, the residuals by those situations too, the share of comparisons won by level-0
per type and situation, and the AUC over the neighbours that were the follower in the ego's
new lane when it changed lane (0-80 m behind it within 3 s after the change: the situation
in which SUMO's types differ as the levels do, results/sumo-response) against the AUC over
the others, and the observation model fitted without the labels to the residuals where the
two levels agree (a half-normal of width sigma and a uniform share eps on [0, 1], by EM: the
model behind `core.belief.outlier`). Writes a Markdown file and prints it.
"""
import glob
import json
import math
import os
import random
import sys

DELAYS_S = [0, 2, 5, 10, 20]
# The follower in the ego's new lane: behind the ego by at most this much (m), within this
# long after the change (s).
FOLLOWER_WITHIN_M, FOLLOWER_AFTER_S = 80.0, 3.0
# The strata of the time a neighbour was in range (s, from / to; None: no upper end), and the
# leader gap under which a comparison found the neighbour in a queue (m).
IN_RANGE_S = [(0, 10), (10, 30), (30, None)]
QUEUE_GAP_M = 10.0
# Along the road, the ego this near a neighbour (m) counts as beside it (residuals by situation).
NEAR_EGO_M = 20.0
# Resamples of the run-clustered bootstrap interval.
BOOTSTRAP_ROUNDS = 1000


def auc(scored):
    """AUC with ties as one half, and its Hanley-McNeil standard error."""
    a = rank_auc(scored)
    if a is None:
        return None, None
    n_pos = sum(1 for _, y in scored if y)
    n_neg = len(scored) - n_pos
    q1, q2 = a / (2 - a), 2 * a * a / (1 + a)
    var = (a * (1 - a) + (n_pos - 1) * (q1 - a * a) + (n_neg - 1) * (q2 - a * a)) / (n_pos * n_neg)
    return a, math.sqrt(max(var, 0.0))


def rank_auc(scored):
    """AUC with ties as one half, from ranks (n log n)."""
    order = sorted(scored, key=lambda s: s[0])
    n_pos = sum(1 for _, y in order if y)
    n_neg = len(order) - n_pos
    if not n_pos or not n_neg:
        return None
    rank_sum, i = 0.0, 0
    while i < len(order):
        j = i
        while j < len(order) and order[j][0] == order[i][0]:
            j += 1
        mid = (i + j + 1) / 2  # the mean of ranks i+1 .. j
        rank_sum += mid * sum(1 for _, y in order[i:j] if y)
        i = j
    return (rank_sum - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg)


def run_bootstrap(scored_by_run, rounds=BOOTSTRAP_ROUNDS):
    """95 % percentile interval of the AUC with whole runs resampled (the neighbours of one
    run share its traffic, so they are not independent draws); a fixed seed."""
    runs = [r for r in scored_by_run.values() if r]
    rng = random.Random(0)
    values = []
    for _ in range(rounds):
        pick = [x for _ in runs for x in runs[rng.randrange(len(runs))]]
        a = rank_auc(pick)
        if a is not None:
            values.append(a)
    if not values:
        return None
    values.sort()
    return values[int(0.025 * len(values))], values[min(int(0.975 * len(values)), len(values) - 1)]


def p0_at(history, t):
    value = history["p0"][0][1]
    for time_s, p0 in history["p0"]:
        if time_s <= t:
            value = p0
    return value


def load(folder):
    out = []
    for path in sorted(glob.glob(os.path.join(folder, "*.json"))):
        rec = json.load(open(path))
        if rec.get("status") != "completed":
            continue
        change = (rec["outcome"].get("lane_change") or {}).get("time_s")
        half_lane = 0.5 * rec["outcome"]["road"]["lane_width"]
        for history in rec.get("beliefs", {}).values():
            if history["kind"] in ("aggressive", "cautious"):
                history["run"] = path
                if "log" in history:
                    history["merge_follower"] = change is not None and any(
                        change <= r["time_s"] <= change + FOLLOWER_AFTER_S and abs(r["ego_dy_m"]) < half_lane and 0 < r["ego_dx_m"] <= FOLLOWER_WITHIN_M
                        for r in history["log"])
                out.append(history)
    return out


def fmt(a, se):
    if a is None:
        return "-"
    return f"{a:.3f} [{max(a - 1.96 * se, 0):.3f}, {min(a + 1.96 * se, 1):.3f}]"


def rows(label, hs):
    scored = [h for h in hs if h["updates"] > 0]
    a, se = auc([(h["final_p0"], h["kind"] == "aggressive") for h in scored])
    right = sum(1 for h in scored if (h["final_p0"] >= 0.5) == (h["kind"] == "aggressive"))
    upd = {k: [h["updates"] for h in scored if h["kind"] == k] for k in ("aggressive", "cautious")}
    ua, _ = auc([(h["updates"], h["kind"] == "aggressive") for h in scored])
    by_delay = []
    for d in DELAYS_S:
        s = []
        for h in scored:
            changes = [t for t, _ in h["p0"][1:]]
            if changes and changes[0] + d <= h["last_seen_s"]:
                s.append((p0_at(h, changes[0] + d), h["kind"] == "aggressive"))
        da, dse = auc(s)
        by_delay.append(f"{fmt(da, dse)} ({len(s)})" if da is not None else "-")
    by_run = {}
    for h in scored:
        by_run.setdefault(h["run"], []).append((h["final_p0"], h["kind"] == "aggressive"))
    boot = run_bootstrap(by_run)
    boot_cell = f"[{boot[0]:.3f}, {boot[1]:.3f}]" if boot else "-"
    mean = lambda xs: sum(xs) / len(xs) if xs else float("nan")
    main = f"| {label} | {len(upd['aggressive'])} / {len(upd['cautious'])} | {fmt(a, se)} | {boot_cell} | {right / max(len(scored), 1):.3f} | {mean(upd['aggressive']):.1f} / {mean(upd['cautious']):.1f} | {ua if ua is None else round(ua, 3)} |"
    return main, f"| {label} | " + " | ".join(by_delay) + " |"


def situations(label, hs):
    """Share of comparisons won by level-0, per type and situation (logged runs only)."""
    count = {}
    for h in hs:
        for r in h.get("log", []):
            if r["winner"] is None:
                continue
            p = r["predicted"]
            pred = "lateral" if p["level0"]["accel"] == p["level1"]["accel"] else ("level-0 faster" if p["level0"]["accel"] > p["level1"]["accel"] else "level-0 slower")
            where = "ego its leader" if r["ego_is_leader"] else ("ego ahead" if r["ego_dx_m"] > 0 else "ego behind")
            for key in (("all", h["kind"]), (pred, h["kind"]), (where, h["kind"])):
                n, w0 = count.get(key, (0, 0))
                count[key] = (n + 1, w0 + (r["winner"] == "level0"))
    if not count:
        return []
    out = []
    for what in ("all", "lateral", "level-0 faster", "level-0 slower", "ego its leader", "ego ahead", "ego behind"):
        cells = []
        for kind in ("aggressive", "cautious"):
            n, w0 = count.get((what, kind), (0, 0))
            cells.append(f"{w0 / n:.2f} of {n}" if n else "-")
        out.append(f"| {label} | {what} | {cells[0]} | {cells[1]} |")
    return out


def followers(label, hs):
    """AUC over the scored neighbours that were the follower in the ego's new lane, and over the others."""
    logged = [h for h in hs if "merge_follower" in h and h["updates"] > 0]
    if not logged:
        return []
    cells = []
    for met in (True, False):
        group = [h for h in logged if h["merge_follower"] == met]
        a, se = auc([(h["final_p0"], h["kind"] == "aggressive") for h in group])
        n = (sum(h["kind"] == "aggressive" for h in group), sum(h["kind"] == "cautious" for h in group))
        cells.append(f"{fmt(a, se)} ({n[0]} / {n[1]})")
    return [f"| {label} | {cells[0]} | {cells[1]} |"]


def strata(label, hs):
    """AUC by how long the ego had the neighbour in range (from its first to its last sighting)
    and, in runs with a per-comparison log, by whether most of its comparisons found it in a
    queue (a leader less than QUEUE_GAP_M ahead of it)."""
    scored = [h for h in hs if h["updates"] > 0]
    groups = [(f"in range {lo:g}-{hi:g} s" if hi else f"in range {lo:g} s or more",
               [h for h in scored if lo <= h["last_seen_s"] - h["first_seen_s"] < (hi or math.inf)]) for lo, hi in IN_RANGE_S]
    logged = [h for h in scored if h.get("log")]
    if logged:
        queued = lambda h: 2 * sum(1 for r in h["log"] if r["leader_gap_m"] is not None and r["leader_gap_m"] < QUEUE_GAP_M) > len(h["log"])
        groups.append(("mostly in a queue", [h for h in logged if queued(h)]))
        groups.append(("mostly not", [h for h in logged if not queued(h)]))
    cells = []
    for what, group in groups:
        a, se = auc([(h["final_p0"], h["kind"] == "aggressive") for h in group])
        n = (sum(h["kind"] == "aggressive" for h in group), sum(h["kind"] == "cautious" for h in group))
        cells.append(f"| {label} | {what} | {n[0]} / {n[1]} | {fmt(a, se)} |")
    return cells


def fit_residuals(ds, sigma=0.2, eps=0.1, rounds=100):
    """EM fit of (1 - eps) half-normal(sigma) + eps uniform[0, 1] to distances ds in [0, 1]."""
    for _ in range(rounds):
        peak = (1 - eps) * 2 / (sigma * math.sqrt(2 * math.pi))
        resp = [peak * math.exp(-d * d / (2 * sigma * sigma)) for d in ds]
        resp = [r / (r + eps) for r in resp]
        kept = sum(resp)
        eps = 1 - kept / len(ds)
        sigma = math.sqrt(sum(r * d * d for r, d in zip(resp, ds)) / kept)
    return sigma, eps


def residuals(label, hs):
    """RMS and the fitted model of the residuals where the two levels' predictions agree, in all
    such comparisons and by situation: the neighbour in a queue (a leader under QUEUE_GAP_M
    ahead) or not, the ego within NEAR_EGO_M of it along the road or farther (logged runs only)."""
    agreed = [r for h in hs for r in h.get("log", []) if r["predicted"]["level0"] == r["predicted"]["level1"] and r["d0"] <= 1]
    queued = lambda r: r["leader_gap_m"] is not None and r["leader_gap_m"] < QUEUE_GAP_M
    near = lambda r: abs(r["ego_dx_m"]) < NEAR_EGO_M
    out = []
    for what, keep in (("all", lambda r: True), ("in a queue", queued), ("not in a queue", lambda r: not queued(r)),
                       (f"ego within {NEAR_EGO_M:g} m", near), ("ego farther", lambda r: not near(r))):
        ds = [r["d0"] for r in agreed if keep(r)]
        if ds:
            sigma, eps = fit_residuals(ds)
            rms = math.sqrt(sum(d * d for d in ds) / len(ds))
            out.append(f"| {label} | {what} | {len(ds)} | {rms:.3f} | {sigma:.3f} | {eps:.3f} |")
    return out


def main():
    out_md, folders = sys.argv[1], sys.argv[2:]
    lines = ["| runs | scored aggressive / cautious | AUC final P0 [95 % CI] | 95 % CI, runs resampled | accuracy at 0.5 | updates per neighbour, aggressive / cautious | AUC of the update count alone |", "| --- | --- | --- | --- | --- | --- | --- |"]
    delay = ["| runs | " + " | ".join(f"{d} s" for d in DELAYS_S) + " |", "| --- |" + " --- |" * len(DELAYS_S)]
    sit = ["| runs | comparisons where | aggressive: level-0 wins | cautious: level-0 wins |", "| --- | --- | --- | --- |"]
    res = ["| runs | comparisons where | comparisons | RMS | half-normal sigma | outlier share eps |", "| --- | --- | --- | --- | --- | --- |"]
    fol = ["| runs | the follower in the ego's new lane: AUC (aggressive / cautious) | the other scored neighbours |", "| --- | --- | --- |"]
    strat = ["| runs | scored neighbours | aggressive / cautious | AUC final P0 [95 % CI] |", "| --- | --- | --- | --- |"]
    for spec in folders:
        folders, _, label = spec.partition(":")
        hs = [h for folder in folders.split(",") for h in load(folder)]
        main_row, delay_row = rows(label or folder, hs)
        lines.append(main_row)
        delay.append(delay_row)
        sit += situations(label or folder, hs)
        fol += followers(label or folder, hs)
        strat += strata(label or folder, hs)
        res += residuals(label or folder, hs)
    text = "\n".join(["# The classifier of SUMO drivers", "", *lines, "", "AUC of P0 at a time after its first change (neighbours still in range then):", "", *delay, ""])
    text += "\n".join(["", "AUC by how long the neighbour was in range, and (runs with a per-comparison log) by whether most of its comparisons found it "
                       f"in a queue (its leader less than {QUEUE_GAP_M:g} m ahead):", "", *strat, ""])
    if len(sit) > 2:
        text += "\n".join(["", "Share of comparisons won by level-0 (runs with a per-comparison log, i.e. trace seeds):", "", *sit, ""])
    if len(fol) > 2:
        text += "\n".join(["", "AUC over the neighbours that were the follower in the ego's new lane when it changed lane, and over the others (runs with a per-comparison log):", "", *fol, ""])
    if len(res) > 2:
        text += "\n".join(["", "Observation residuals where the two levels agree (distance from the observed action to the common prediction; fitted without the labels, runs with a per-comparison log):", "", *res, ""])
    open(out_md, "w").write(text)
    print(text)


if __name__ == "__main__":
    main()
