#!/usr/bin/python3
"""scripts/compare-bench: two raster_bench JSON runs through Google Benchmark's
compare.py, then a verdict: exit 1 when some benchmark got slower, i.e. its
median wall time AND its fastest repetition both rose by more than
--threshold percent AND compare.py's Mann-Whitney U test calls the difference
significant (p < --alpha); 0 otherwise; 2 on usage errors.

Why the fastest repetition too: on a shared machine other people's work makes
some repetitions slow, which can move a median; a slower build makes every
repetition slower, the fastest included.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

CANDIDATES = ["/usr/share/benchmark/compare.py", "/usr/lib/benchmark/compare.py"]


def find_compare_py():
    for c in CANDIDATES:
        if os.path.exists(c):
            return c
    try:
        out = subprocess.run(["dpkg", "-L", "libbenchmark-tools"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.endswith("/compare.py"):
                return line
    except OSError:
        pass
    return None


def median(v):
    v = sorted(v)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def filtered(path, regex, tmpdir, tag):
    with open(path) as f:
        data = json.load(f)
    if regex:
        r = re.compile(regex)
        data["benchmarks"] = [b for b in data.get("benchmarks", [])
                              if r.search(b.get("run_name", b["name"]))]
    out = os.path.join(tmpdir, tag + ".json")
    with open(out, "w") as f:
        json.dump(data, f)
    return out, data


def speedups(data):
    """Median of the in-run 'speedup' counter (tiled vs reference) per benchmark."""
    vals = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" or "speedup" not in b:
            continue
        vals.setdefault(b.get("run_name", b["name"]), []).append(b["speedup"])
    return {k: median(v) for k, v in vals.items()}


def main():
    ap = argparse.ArgumentParser(prog="compare-bench", description=__doc__)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--threshold", type=float, default=10.0, help="percent (default 10)")
    ap.add_argument("--alpha", type=float, default=0.05, help="U-test significance level (default 0.05)")
    ap.add_argument("--filter", default="", help="regex over benchmark names")
    a = ap.parse_args()

    compare_py = find_compare_py()
    if not compare_py:
        print("compare-bench: Google Benchmark's compare.py not found (install libbenchmark-tools)", file=sys.stderr)
        return 2
    for p in (a.old, a.new):
        if not os.path.exists(p):
            print("compare-bench: no such file: %s" % p, file=sys.stderr)
            return 2

    with tempfile.TemporaryDirectory() as tmp:
        old, old_data = filtered(a.old, a.filter, tmp, "old")
        new, new_data = filtered(a.new, a.filter, tmp, "new")
        diff_path = os.path.join(tmp, "diff.json")
        cmd = [sys.executable, compare_py, "-a", "--no-color", "--alpha", str(a.alpha), "-d", diff_path,
               "benchmarks", old, new]
        print("compare-bench: %s (old) vs %s (new)%s" % (a.old, a.new, ", filter " + a.filter if a.filter else ""))
        p = subprocess.run(cmd, capture_output=True, text=True)
        sys.stdout.write(p.stdout)
        if p.returncode != 0 or not os.path.exists(diff_path):
            sys.stderr.write(p.stderr)
            print("compare-bench: compare.py failed (is python3-scipy installed for %s?)" % sys.executable,
                  file=sys.stderr)
            return 2
        with open(diff_path) as f:
            diff = json.load(f)

    print()
    print("Verdict: wall time per frame; SLOWER if the median and the fastest repetition both rose by > %g%%"
          " and U-test p < %g" % (a.threshold, a.alpha))
    print("%-66s %9s %9s %8s %8s %8s" % ("benchmark", "old ms", "new ms", "median", "fastest", "p"))
    slower, compared, no_utest = [], 0, 0
    for d in diff:
        if d.get("run_type") == "aggregate" or d["name"] == "OVERALL_GEOMEAN":
            continue
        ms = d["measurements"]
        if not ms:
            continue
        compared += 1
        unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}.get(d.get("time_unit", "ms"), 1.0)
        o = median([m["real_time"] for m in ms]) * unit
        n = median([m["real_time_other"] for m in ms]) * unit
        change = 100.0 * (n - o) / o if o else 0.0
        omin = min(m["real_time"] for m in ms) * unit
        nmin = min(m["real_time_other"] for m in ms) * unit
        min_change = 100.0 * (nmin - omin) / omin if omin else 0.0
        u = d.get("utest") or {}
        pval = u.get("time_pvalue")
        if pval is None:
            no_utest += 1
        significant = pval is not None and pval < a.alpha
        verdict = ""
        if change > a.threshold:
            if significant and min_change > a.threshold:
                verdict = "SLOWER"
                slower.append(d["name"])
            elif significant:
                verdict = "median slower, fastest run not (load?)"
            elif pval is None:
                verdict = "slower? (too few repetitions for a U test)"
            else:
                verdict = "slower, not significant"
        elif change < -a.threshold and significant:
            verdict = "faster"
        print("%-66s %9.3f %9.3f %+7.1f%% %+7.1f%% %8s  %s" % (
            d["name"], o, n, change, min_change, "-" if pval is None else "%.4f" % pval, verdict))

    so, sn = speedups(old_data), speedups(new_data)
    common = [k for k in sn if k in so]
    if common:
        print()
        print("In-run ratios (tiled vs reference, measured within each run; informational):")
        for k in common:
            print("  %-70s speedup %.2fx -> %.2fx" % (k, so[k], sn[k]))

    print()
    if not compared:
        print("compare-bench: no benchmarks in common%s" % (" matching '%s'" % a.filter if a.filter else ""))
        return 2
    if no_utest:
        print("note: %d benchmark(s) had too few repetitions for the U test; run with --repetitions 9" % no_utest)
    if slower:
        print("compare-bench: REGRESSION: %d of %d benchmark(s) significantly slower by more than %g%%:" % (
            len(slower), compared, a.threshold))
        for s in slower:
            print("  " + s)
        return 1
    print("compare-bench: ok: no significant slowdown above %g%% in %d benchmark(s)" % (a.threshold, compared))
    return 0


if __name__ == "__main__":
    sys.exit(main())
