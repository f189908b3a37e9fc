#!/usr/bin/python3
"""Benchmark history over revisions (issue 12 §3, docs/benchmarking.md).

    history.py record RUN.json [--icount MEASURED.json] [--history FILE]
    history.py show [--history FILE] [--chart PNG] [--metric min_ms|median_ms]
    history.py selftest

A history file (default results/history/history.jsonl) holds one JSON record
per line, one per (revision, machine, suite): recording a revision again
replaces its record. A record:

    {"revision": "<40 hex>", "date": "<UTC of the run>", "machine": "<lscpu model name>",
     "build": "<compiler, flags>", "suite": "quick", "dirty": false,
     "rows": {"<benchmark>": {"median_ms": 1.23, "min_ms": 1.20, "reps": 3}, ...},
     "icount": {"<check-icount case>": <instructions per frame>, ...}}

Change points, per series (one benchmark's min_ms over the records of one
machine and suite, in the order recorded): at each record k, the step is the
median of the (up to) WINDOW values from k on over the median of the WINDOW
values before k, minus 1. The series' own noise is the robust spread of its
successive differences, sigma = 1.4826 * median(|x[i] - x[i-1]|) / sqrt(2),
relative to the series' median. A change point is a step larger than
max(MIN_STEP, K_SIGMA * sigma); of adjacent candidates only one is
kept (the one whose window means differ most, which places the step
exactly). Medians of windows make one outlier harmless; the noise term makes a
jittery series need a larger step (as asv's and LNT's detectors do in their
own ways).
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DEFAULT_HISTORY = os.path.join(ROOT, "results", "history", "history.jsonl")
WINDOW = 3        # values on each side of a candidate step
MIN_STEP = 0.05   # a step under 5 % is never flagged, however quiet the series
K_SIGMA = 4.0     # the step must exceed 4 sigma of the series' own noise


def median(v):
    v = sorted(v)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def machine_name():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def make_record(run, icount=None, machine=None):
    """The compact record of one raster_bench JSON run (and a check-icount measurement)."""
    ctx = run.get("context", {})
    times = {}
    for b in run.get("benchmarks", []):
        if b.get("run_type") == "aggregate" or b.get("error_occurred"):
            continue
        unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
        times.setdefault(b.get("run_name", b["name"]).replace("/real_time", ""), []).append(b["real_time"] * unit)
    rows = {k: {"median_ms": round(median(v), 4), "min_ms": round(min(v), 4), "reps": len(v)}
            for k, v in times.items()}
    rec = {"revision": ctx.get("git_revision", "unknown"), "date": ctx.get("date_utc", ""),
           "machine": machine or ctx.get("cpu_model") or machine_name(), "build": ctx.get("build", ""),
           "suite": ctx.get("suite", ""), "dirty": ctx.get("git_dirty") == "yes", "rows": rows}
    if icount:
        rec["icount"] = {k: round(c["ir_per_frame"]) for k, c in icount.get("cases", {}).items()}
    return rec


def read_history(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def append_record(path, rec):
    """Adds rec, replacing an earlier record of the same revision, machine and suite."""
    same = lambda r: (r["revision"], r["machine"], r["suite"]) == (rec["revision"], rec["machine"], rec["suite"])
    records = [r for r in read_history(path) if not same(r)] + [rec]
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        for r in records:
            f.write(json.dumps(r, sort_keys=True, separators=(",", ":")) + "\n")
    return len(records)


def relative_noise(xs):
    if len(xs) < 3:
        return 0.0
    diffs = [abs(b - a) for a, b in zip(xs, xs[1:])]
    level = median(xs)
    return 1.4826 * median(diffs) / math.sqrt(2) / level if level else 0.0


def change_points(xs, window=WINDOW, min_step=MIN_STEP, k_sigma=K_SIGMA):
    """[(index, step)] where the series steps by more than its own noise allows."""
    limit = max(min_step, k_sigma * relative_noise(xs))
    mean = lambda v: sum(v) / len(v)
    cands = []
    for k in range(2, len(xs) - 1):  # at least 2 values on each side
        before, after = xs[max(0, k - window):k], xs[k:k + window]
        step = median(after) / median(before) - 1 if median(before) else 0.0
        if abs(step) > limit:
            # Adjacent candidates describe one step; the means (which one
            # misplaced value moves) say where it is.
            cands.append((k, step, abs(mean(after) - mean(before))))
    kept = []
    for k, step, where in cands:
        if kept and k - kept[-1][0] < window:
            if where <= kept[-1][2]:
                continue
            kept.pop()
        kept.append((k, step, where))
    return [(k, step) for k, step, _ in kept]


def series(records, metric="min_ms"):
    """{(machine, suite, benchmark): [(record index, value)]} in recorded order."""
    out = {}
    for i, r in enumerate(records):
        for name, row in r["rows"].items():
            out.setdefault((r["machine"], r["suite"], name), []).append((i, row[metric]))
        for case, ir in r.get("icount", {}).items():
            out.setdefault((r["machine"], r["suite"], "icount:" + case), []).append((i, float(ir)))
    return out


def show(records, metric, chart=None, out=sys.stdout):
    flagged = 0
    for (machine, suite, name), pts in series(records, metric).items():
        xs = [v for _, v in pts]
        cps = change_points(xs)
        flagged += len(cps)
        for k, step in cps:
            r = records[pts[k][0]]
            print("CHANGE %+.1f%%  %s  at %s (%s)  [%s, %s suite; noise %.1f%%]" % (
                100 * step, name, r["revision"][:12], r["date"], machine, suite, 100 * relative_noise(xs)), file=out)
    print("bench-history: %d record(s), %d change point(s) (%s)" % (len(records), flagged, metric), file=out)
    if chart:
        draw(records, metric, chart)
    return flagged


def scene_of(name):
    parts = name.split("/")
    return parts[1] + " " + parts[2] if len(parts) > 2 and not name.startswith("icount:") else None


def draw(records, metric, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    by_scene = {}
    for (machine, suite, name), pts in series(records, metric).items():
        if scene_of(name):
            by_scene.setdefault(scene_of(name), []).append((name, pts))
    if not by_scene:
        return
    fig, axes = plt.subplots(len(by_scene), 1, figsize=(8, 2.6 * len(by_scene)), squeeze=False)
    labels = [r["revision"][:7] for r in records]
    for ax, (scene, lines) in zip(axes[:, 0], sorted(by_scene.items())):
        for name, pts in lines:
            xs = [i for i, _ in pts]
            ys = [v for _, v in pts]
            short = "/".join(p for p in name.split("/") if p.startswith(("reference", "tiled", "peer", "threads")))
            ax.plot(xs, ys, marker="o", ms=3, label=short)
            for k, _ in change_points(ys):
                ax.plot([xs[k]], [ys[k]], "rv", ms=9)
        ax.set_title(scene, fontsize=9)
        ax.set_ylabel(metric.replace("_", " "))
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, rotation=60, fontsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("History by revision (red: change point)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


# ------------------------------------------------------------------ selftest

def selftest():
    import random
    import tempfile
    fails = 0

    def check(label, ok):
        nonlocal fails
        fails += not ok
        print("%-60s %s" % (label, "ok" if ok else "WRONG"))

    rng = random.Random(7)
    # Noise alone: 2 % gaussian jitter, 30 points, 50 seeds: never a change point.
    false = sum(len(change_points([1.0 + rng.gauss(0, 0.02) for _ in range(30)])) for _ in range(50))
    check("noise alone (2%% jitter, 50 series of 30): %d change points" % false, false == 0)
    # A 20 % step at 15 in the same noise: found, at 15 (or one off), once.
    hits = 0
    for _ in range(50):
        xs = [1.0 + rng.gauss(0, 0.02) for _ in range(15)] + [1.2 + rng.gauss(0, 0.02) for _ in range(15)]
        cps = change_points(xs)
        hits += len(cps) == 1 and abs(cps[0][0] - 15) <= 1 and 0.1 < cps[0][1] < 0.3
    check("20%% step at 15 (50 series): found once at 15 in %d" % hits, hits >= 48)
    # A single outlier (3x) is not a step.
    xs = [1.0] * 10 + [3.0] + [1.0] * 10
    check("one 3x outlier: no change point", change_points(xs) == [])
    # A noisy series (10 %) hides a 15 % step; a quiet one (1 %) shows it.
    noisy = [1.0 + rng.gauss(0, 0.10) for _ in range(10)] + [1.15 + rng.gauss(0, 0.10) for _ in range(10)]
    quiet = [1.0 + rng.gauss(0, 0.01) for _ in range(10)] + [1.15 + rng.gauss(0, 0.01) for _ in range(10)]
    check("15% step in 10% noise: not flagged (limit 4 sigma)", change_points(noisy) == [])
    check("15% step in 1% noise: flagged at 10", [k for k, _ in change_points(quiet)] == [10])
    check("a 3% step is under MIN_STEP", change_points([1.0] * 8 + [1.03] * 8) == [])

    # Record format: two revisions, then the first again (replaced, not added).
    def run(rev, ms):
        return {"context": {"git_revision": rev, "date_utc": "2026-01-01T00:00:00Z", "suite": "quick",
                            "build": "GNU 12", "cpu_model": "Test CPU", "git_dirty": "no"},
                "benchmarks": [{"name": "tiled/cornell/640x360/pixel/threads:1/tile:128/real_time",
                                "run_name": "tiled/cornell/640x360/pixel/threads:1/tile:128/real_time",
                                "run_type": "iteration", "real_time": v, "time_unit": "ms"} for v in ms] +
                              [{"name": "x_mean", "run_type": "aggregate", "real_time": 99, "time_unit": "ms"}]}
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "h.jsonl")
        append_record(path, make_record(run("a" * 40, [2.0, 1.0, 4.0]), {"cases": {"c": {"ir_per_frame": 1e6}}}))
        append_record(path, make_record(run("b" * 40, [3.0])))
        n = append_record(path, make_record(run("a" * 40, [5.0, 6.0])))
        recs = read_history(path)
        with open(path) as f:
            lines = f.read().splitlines()
        check("same revision recorded again replaces its record", n == 2 and len(lines) == 2)
        row = recs[1]["rows"].get("tiled/cornell/640x360/pixel/threads:1/tile:128", {})
        check("median and min per row, aggregates left out", row == {"median_ms": 5.5, "min_ms": 5.0, "reps": 2})
        r0 = make_record(run("a" * 40, [2.0, 1.0, 4.0]), {"cases": {"c": {"ir_per_frame": 1e6}}})
        check("median 2, min 1 of (2, 1, 4)",
              r0["rows"]["tiled/cornell/640x360/pixel/threads:1/tile:128"] == {"median_ms": 2.0, "min_ms": 1.0,
                                                                               "reps": 3})
        check("revision, date, machine, build, suite, icount kept",
              (r0["revision"], r0["date"], r0["machine"], r0["build"], r0["suite"], r0["icount"]) ==
              ("a" * 40, "2026-01-01T00:00:00Z", "Test CPU", "GNU 12", "quick", {"c": 1000000}))
        check("one compact line per record", all("\n" not in l and l.startswith("{") for l in lines))
    print("selftest: %s" % ("FAILED (%d)" % fails if fails else "passed"))
    return 1 if fails else 0


def main():
    if len(sys.argv) == 2 and sys.argv[1] == "selftest":
        return selftest()
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("run")
    r.add_argument("--icount")
    r.add_argument("--history", default=DEFAULT_HISTORY)
    s = sub.add_parser("show")
    s.add_argument("--history", default=DEFAULT_HISTORY)
    s.add_argument("--chart")
    s.add_argument("--metric", choices=["min_ms", "median_ms"], default="min_ms")
    a = ap.parse_args()
    if a.cmd == "record":
        with open(a.run) as f:
            run = json.load(f)
        icount = None
        if a.icount:
            with open(a.icount) as f:
                icount = json.load(f)
        rec = make_record(run, icount, machine_name())
        n = append_record(a.history, rec)
        print("history: recorded %s (%s, %s suite, %d rows%s) in %s (%d records)" % (
            rec["revision"][:12], rec["machine"], rec["suite"], len(rec["rows"]),
            ", icount" if icount else "", os.path.relpath(a.history), n))
        return 0
    records = read_history(a.history)
    if not records:
        print("bench-history: no records in %s (scripts/bench --record adds one)" % a.history, file=sys.stderr)
        return 2
    show(records, a.metric, a.chart)
    return 0


if __name__ == "__main__":
    sys.exit(main())
