#!/usr/bin/python3
"""ctest compare_bench_logic: scripts/compare-bench on synthetic Google
Benchmark JSON (no timing of anything real): a 20% slowdown over 9
repetitions must exit 1, the same numbers 0, a 20% rise drowned in noise 0,
too few repetitions for a U test do not count as significant, and a median
moved by a few slow repetitions while the fastest did not move is not a
slowdown."""
import json
import os
import random
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
COMPARE = os.path.join(HERE, "..", "scripts", "compare-bench")


def run_json(path, times_by_name):
    benchmarks = []
    for name, times in times_by_name.items():
        for i, t in enumerate(times):
            benchmarks.append({"name": name, "run_name": name, "run_type": "iteration", "repetitions": len(times),
                               "repetition_index": i, "threads": 1, "iterations": 10, "real_time": t,
                               "cpu_time": t, "time_unit": "ms"})
    with open(path, "w") as f:
        json.dump({"context": {"date": "x", "num_cpus": 2}, "benchmarks": benchmarks}, f)


def compare(tmp, old, new, *extra):
    a, b = os.path.join(tmp, "a.json"), os.path.join(tmp, "b.json")
    run_json(a, old)
    run_json(b, new)
    return subprocess.run([COMPARE, a, b] + list(extra), capture_output=True, text=True).returncode


def main():
    rnd = random.Random(5)
    base = [10.0 + rnd.uniform(-0.2, 0.2) for _ in range(9)]
    other = [10.0 + rnd.uniform(-0.2, 0.2) for _ in range(9)]
    name = "reference/cornell/1920x1080/pixel/real_time"
    cases = [
        ("same numbers", {name: base}, {name: base}, (), 0),
        ("two samples of the same noise", {name: base}, {name: other}, (), 0),
        ("20% slower, 9 repetitions", {name: base}, {name: [t * 1.2 for t in base]}, (), 1),
        ("20% slower but under a 25% threshold", {name: base}, {name: [t * 1.2 for t in base]}, ("--threshold", "25"), 0),
        ("20% faster", {name: base}, {name: [t / 1.2 for t in base]}, (), 0),
        ("20% median rise inside huge noise", {name: [5, 10, 15, 20, 8, 12, 18, 6, 9]},
         {name: [6, 12, 18, 24, 9.6, 14.4, 21.6, 7.2, 10.8][::-1]}, (), 0),
        ("median up 20% by load, fastest unchanged", {name: base},
         {name: sorted(base)[:3] + [t * 1.3 for t in sorted(base)[3:]]}, (), 0),
        ("filter selects nothing", {name: base}, {name: base}, ("--filter", "nomatch"), 2),
        ("one repetition: no U test", {name: base[:1]}, {name: [base[0] * 1.2]}, (), 0),
    ]
    failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for what, old, new, extra, want in cases:
            got = compare(tmp, old, new, *extra)
            ok = got == want
            failed += not ok
            print("%-45s exit %d (want %d) %s" % (what, got, want, "ok" if ok else "FAILED"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
