#!/usr/bin/python3
"""scripts/compare-revs: is HEAD slower than BASE? (issue 12 §4, docs/benchmarking.md)

    compare-revs BASE HEAD [--rounds N] [--repetitions R] [--min-time S] [--filter REGEX]
                 [--suite quick] [--base-preset P] [--head-preset P] [--no-icount] [--out-dir DIR]
    compare_revs.py selftest

Builds both revisions in git worktrees (build/compare-revs/<commit>/, reused
when present), then runs raster_bench's suite on each, interleaved in ABBA
order (base, head, head, base, ...) so that drift in the machine's load hits
both. Prints scripts/compare-bench's verdict on the merged runs (for
reference), then this script's own, paired verdict, then the instruction-count
difference (scripts/icount.py on both builds). Exit 1 on a regression
(paired verdict SLOWER, or an instruction count up by more than its
tolerance), 0 otherwise, 2 on errors.

The paired verdict compares, by default, the CPU time per frame of the
thread that times the benchmark (Google Benchmark's cpu_time), not wall
time: on a shared 2-core machine another process taking a core makes wall
times swing by 2-3x between repetitions of the same build, while the timing
thread's CPU time moves by a few percent (docs/benchmarking.md has the
figures). It misses a slowdown that is pure waiting (wall time only); the
wall-time table of compare-bench above it still shows those, and --metric
wall gates on wall time on a quiet machine.

Per benchmark: each round gives one ratio, the fastest head repetition over
the fastest base repetition of that round (measured seconds apart, so both
saw the same machine). SLOWER when
  * the median ratio exceeds 1 + threshold, where the threshold is the larger
    of --threshold (10 %) and twice the pair's own noise (the scaled median
    absolute deviation of the log ratios: a jittery pair needs a larger step);
  * the best-of-all ratio (fastest head repetition over fastest base
    repetition, all rounds) exceeds 1 + --threshold: a slower build slows its
    fastest frame too, load from other processes does not;
  * a one-sided sign test over the rounds gives p < --alpha (6 rounds: at
    least 6 of 6 slower gives p = 1/64, 5 of 6 gives 7/64, which does not pass).
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PY = "/usr/bin/python3"


def median(v):
    v = sorted(v)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def sign_test_p(slower, n):
    """One-sided P(X >= slower) for X ~ Binomial(n, 1/2)."""
    return sum(math.comb(n, k) for k in range(slower, n + 1)) / 2.0 ** n


def paired_verdict(base_rounds, head_rounds, threshold=10.0, alpha=0.05):
    """base_rounds[i], head_rounds[i]: {benchmark: [ms per repetition]} of round i.
    Returns [(name, row dict)] with row['slower'] set as the module doc says."""
    names = [n for n in base_rounds[0] if all(n in r for r in base_rounds + head_rounds)]
    out = []
    for name in names:
        ratios = [min(h[name]) / min(b[name]) for b, h in zip(base_rounds, head_rounds)]
        logs = [math.log(r) for r in ratios]
        mid = median(logs)
        noise = 1.4826 * median([abs(x - mid) for x in logs]) if len(logs) > 2 else 0.0
        limit = max(math.log1p(threshold / 100.0), 2.0 * noise)
        best = min(min(h[name]) for h in head_rounds) / min(min(b[name]) for b in base_rounds)
        p = sign_test_p(sum(r > 1.0 for r in ratios), len(ratios))
        slower = mid > limit and best > 1.0 + threshold / 100.0 and p < alpha
        out.append((name, {"median_ratio": math.exp(mid), "best_ratio": best, "noise_pct": 100 * noise,
                           "limit_pct": 100 * math.expm1(limit), "p": p, "rounds": len(ratios),
                           "slower": slower, "base_ms": median([min(b[name]) for b in base_rounds]),
                           "head_ms": median([min(h[name]) for h in head_rounds])}))
    return out


def print_verdict(rows, threshold, alpha, metric="cpu", out=sys.stdout):
    print("Paired verdict (per round: fastest head / fastest base repetition, %s time; SLOWER if the median ratio is over "
          "the limit = max(%g%%, 2 x the pair's noise), the best-of-all ratio over %g%%, and sign-test p < %g)"
          % (metric, threshold, threshold, alpha), file=out)
    print("%-58s %8s %8s %7s %7s %6s %6s %7s  %s" % ("benchmark", "base ms", "head ms", "median", "best",
                                                      "noise", "limit", "p", ""), file=out)
    for name, r in rows:
        print("%-58s %8.3f %8.3f %+6.1f%% %+6.1f%% %5.1f%% %5.1f%% %7.4f  %s" % (
            name.replace("/real_time", ""), r["base_ms"], r["head_ms"], 100 * (r["median_ratio"] - 1),
            100 * (r["best_ratio"] - 1), r["noise_pct"], r["limit_pct"], r["p"],
            "SLOWER" if r["slower"] else ""), file=out)


def markdown_verdict(rows):
    lines = ["| benchmark | base ms | head ms | median change | best change | pair noise | limit | sign p | verdict |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for name, r in rows:
        lines.append("| %s | %.3f | %.3f | %+.1f%% | %+.1f%% | %.1f%% | %.1f%% | %.4f | %s |" % (
            name.replace("/real_time", ""), r["base_ms"], r["head_ms"], 100 * (r["median_ratio"] - 1),
            100 * (r["best_ratio"] - 1), r["noise_pct"], r["limit_pct"], r["p"],
            "**SLOWER**" if r["slower"] else "ok"))
    return "\n".join(lines)


# ------------------------------------------------------------------ building

def git(*args, cwd=ROOT):
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True, text=True).stdout.strip()


def worktree_for(rev):
    commit = git("rev-parse", "--verify", rev + "^{commit}")
    path = os.path.join(ROOT, "build", "compare-revs", commit[:12])
    if not os.path.exists(os.path.join(path, ".git")):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        git("worktree", "add", "--detach", "--force", path, commit)
    return commit, path


def build(path, preset, log):
    """Configures and builds raster_bench and raster_icount; returns the build dir."""
    bdir = os.path.join(path, "build", preset)
    jobs = str(os.cpu_count() or 2)
    with open(log, "a") as f:
        if not os.path.exists(os.path.join(bdir, "CMakeCache.txt")):
            subprocess.run(["cmake", "--preset", preset], cwd=path, check=True, stdout=f, stderr=f)
        subprocess.run(["cmake", "--build", bdir, "--target", "raster_bench", "raster_icount", "-j", jobs],
                       cwd=path, check=True, stdout=f, stderr=f)
    return bdir


def run_suite(bdir, out, a, images=None):
    cmd = [os.path.join(bdir, "bench", "raster_bench"), "--suite", a.suite,
           "--benchmark_repetitions=%d" % a.repetitions, "--benchmark_min_time=%g" % a.min_time,
           "--benchmark_out=" + out, "--benchmark_out_format=json"]
    if a.filter:
        cmd.append("--benchmark_filter=" + a.filter)
    if images:
        cmd += ["--images", images]  # rendered after the timed runs
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(out) as f:
        data = json.load(f)
    times = {}
    field = {"wall": "real_time", "cpu": "cpu_time"}[a.metric]
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" or b.get("error_occurred"):
            continue
        unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
        times.setdefault(b.get("run_name", b["name"]), []).append(b[field] * unit)
    return data, times


def merge(runs, out):
    merged = dict(runs[0])
    merged["benchmarks"] = [b for r in runs for b in r["benchmarks"] if b.get("run_type") != "aggregate"]
    with open(out, "w") as f:
        json.dump(merged, f, indent=1)


def icount_diff(base_dir, head_dir, out_dir, tolerance):
    """Measures both builds under callgrind and compares head with base; the exit status of icount.py compare."""
    files = []
    for tag, bdir in (("base", base_dir), ("head", head_dir)):
        f = os.path.join(out_dir, "icount-%s.json" % tag)
        subprocess.run([PY, os.path.join(HERE, "icount.py"), "measure", "--build-dir", bdir, "--out", f],
                       check=True, stdout=subprocess.DEVNULL)
        files.append(f)
    p = subprocess.run([PY, os.path.join(HERE, "icount.py"), "compare", *files, "--tolerance", str(tolerance)],
                       capture_output=True, text=True)
    sys.stdout.write(p.stdout + p.stderr)
    with open(os.path.join(out_dir, "icount.txt"), "w") as f:
        f.write(p.stdout + p.stderr)
    return p.returncode


def compare(a):
    out_dir = os.path.abspath(a.out_dir)
    os.makedirs(out_dir, exist_ok=True)
    log = os.path.join(out_dir, "build.log")
    builds = {}
    for tag, rev, preset in (("base", a.base, a.base_preset), ("head", a.head, a.head_preset)):
        commit, path = worktree_for(rev)
        print("compare-revs: %s = %s (%s), building %s in %s" % (tag, rev, commit[:12], preset,
                                                                 os.path.relpath(path, ROOT)), flush=True)
        builds[tag] = build(path, preset, log)
    rounds = {"base": [], "head": []}
    data = {"base": [], "head": []}
    for i in range(a.rounds):
        order = ("base", "head") if i % 4 in (0, 3) else ("head", "base")  # ABBA: linear drift cancels
        for tag in order:
            last_head = tag == "head" and i == a.rounds - 1
            images = os.path.join(out_dir, "images") if a.images and last_head else None
            d, t = run_suite(builds[tag], os.path.join(out_dir, "%s-%d.json" % (tag, i)), a, images)
            data[tag].append(d)
            rounds[tag].append(t)
        print("compare-revs: round %d of %d done (%s first)" % (i + 1, a.rounds, order[0]), flush=True)
    merge(data["base"], os.path.join(out_dir, "base.json"))
    merge(data["head"], os.path.join(out_dir, "head.json"))
    print("\n== scripts/compare-bench on the merged runs (Mann-Whitney U; for reference, not the gate)", flush=True)
    subprocess.run([os.path.join(HERE, "compare-bench"), os.path.join(out_dir, "base.json"),
                    os.path.join(out_dir, "head.json"), "--threshold", str(a.threshold)])
    print("\n== paired verdict (the gate), on %s time per frame" % a.metric)
    rows = paired_verdict(rounds["base"], rounds["head"], a.threshold, a.alpha)
    print_verdict(rows, a.threshold, a.alpha, a.metric)
    with open(os.path.join(out_dir, "verdict.md"), "w") as f:
        f.write(markdown_verdict(rows) + "\n")
    slower = [n for n, r in rows if r["slower"]]
    icount_rc = 0
    if not a.no_icount:
        print("\n== instruction counts, head against base (scripts/icount.py, tolerance %g%%)" % a.icount_tolerance,
              flush=True)
        icount_rc = icount_diff(builds["base"], builds["head"], out_dir, a.icount_tolerance)
    print()
    if slower or icount_rc == 1:
        print("compare-revs: REGRESSION: %s%s" % (", ".join(n.replace("/real_time", "") for n in slower),
                                                  " instruction counts rose" if icount_rc == 1 else ""))
        return 1
    if icount_rc not in (0, 1):
        print("compare-revs: instruction counts not comparable (exit %d)" % icount_rc)
        return 2
    print("compare-revs: ok: no regression in %d benchmark(s)%s" % (len(rows), "" if a.no_icount else
                                                                    " or instruction counts"))
    return 0


# ------------------------------------------------------------------ selftest

def selftest():
    """The paired verdict on synthetic rounds (independent of any timing)."""
    import random
    rng = random.Random(12)
    fails = 0

    def rounds(n, scale, jitter, spikes=0.0):
        out = []
        for _ in range(n):
            # background load: some repetitions much slower, the fastest near the true time
            out.append({"x": [scale * (1 + abs(rng.gauss(0, jitter))) * (3 if rng.random() < spikes else 1)
                              for _ in range(3)]})
        return out

    def check(label, base, head, want):
        nonlocal fails
        got = paired_verdict(base, head)[0][1]["slower"]
        ok = got == want
        fails += not ok
        print("%-52s slower=%-5s %s" % (label, got, "ok" if ok else "WRONG"))

    for trial in range(20):
        check("same build, 3%% jitter, 30%% spikes (%d)" % trial, rounds(6, 1.0, 0.03, 0.3), rounds(6, 1.0, 0.03, 0.3),
              False)
    check("20% slower, 3% jitter", rounds(6, 1.0, 0.03), rounds(6, 1.2, 0.03), True)
    check("20% slower, 3% jitter, 30% spikes", rounds(6, 1.0, 0.03, 0.3), rounds(6, 1.2, 0.03, 0.3), True)
    check("5% slower (under the threshold)", rounds(6, 1.0, 0.01), rounds(6, 1.05, 0.01), False)
    # One round of the pair jittery beyond belief: the sign test still needs all rounds.
    b, h = rounds(6, 1.0, 0.01), rounds(6, 1.0, 0.01)
    h[0]["x"] = [v * 2 for v in h[0]["x"]]
    check("one round 2x slower, the rest equal", b, h, False)
    # Built by hand: per-round fastest times of base and head.
    def hand(base, head):
        return [{"x": [v]} for v in base], [{"x": [v]} for v in head]
    # 4 of 6 rounds 15 % slower, 2 rounds 5 % faster; best-of 14 % slower: the sign test (p = 0.34) says no.
    b, h = hand([1.0, 1.0, 1.0, 1.0, 1.2, 1.2], [1.15, 1.15, 1.15, 1.15, 1.14, 1.14])
    check("4 of 6 rounds slower (sign test p = 0.34)", b, h, False)
    # Every round slower but by wildly different amounts (11 % .. 80 %): the pair's
    # noise (~30 %) sets the limit at ~80 %, over the median 31 %.
    b, h = hand([1.0] * 6, [1.12, 1.13, 1.5, 1.6, 1.11, 1.8])
    check("jittery pair, median +31%, noise ~30%", b, h, False)
    # The same median with a quiet pair: flagged.
    b, h = hand([1.0] * 6, [1.30, 1.31, 1.32, 1.30, 1.31, 1.32])
    check("quiet pair, median +31%", b, h, True)
    # Every round slower, median +30 %, but the fastest frame of each build within 5 %
    # (the first round, on a quiet machine): load made the rest slow, not the change.
    b, h = hand([1.0, 1.2, 1.2, 1.2, 1.2, 1.2], [1.05, 1.56, 1.56, 1.56, 1.56, 1.56])
    check("best-of-all only 5% slower", b, h, False)
    # Sign test: 6 of 6 -> 1/64, 5 of 6 -> 7/64.
    for k, want in ((6, 1 / 64), (5, 7 / 64)):
        p = sign_test_p(k, 6)
        ok = abs(p - want) < 1e-12
        fails += not ok
        print("sign test %d of 6: p = %.4f %s" % (k, p, "ok" if ok else "WRONG"))
    print("selftest: %s" % ("FAILED (%d)" % fails if fails else "passed"))
    return 1 if fails else 0


def main():
    if len(sys.argv) == 2 and sys.argv[1] == "selftest":
        return selftest()
    ap = argparse.ArgumentParser(prog="compare-revs", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("base")
    ap.add_argument("head")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--min-time", type=float, default=0.05)
    ap.add_argument("--suite", default="quick")
    ap.add_argument("--filter", default="")
    ap.add_argument("--threshold", type=float, default=10.0, help="percent (default 10)")
    ap.add_argument("--alpha", type=float, default=0.05)
    ap.add_argument("--metric", choices=["cpu", "wall"], default="cpu",
                    help="what the gate compares: the timing thread's CPU time per frame (default) or wall time")
    ap.add_argument("--base-preset", default="release")
    ap.add_argument("--head-preset", default="release")
    ap.add_argument("--no-icount", action="store_true")
    ap.add_argument("--images", action="store_true", help="render the head's images to OUT_DIR/images")
    ap.add_argument("--icount-tolerance", type=float, default=2.0)
    ap.add_argument("--out-dir", default=os.path.join(ROOT, "build", "compare-revs", "out"))
    a = ap.parse_args()
    if a.rounds < 5:
        print("compare-revs: --rounds must be >= 5 (the sign test cannot reach p < 0.05 with fewer)", file=sys.stderr)
        return 2
    try:
        return compare(a)
    except subprocess.CalledProcessError as e:
        print("compare-revs: failed: %s (exit %d); see the build log in %s" % (
            " ".join(e.cmd) if isinstance(e.cmd, list) else e.cmd, e.returncode, a.out_dir), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
