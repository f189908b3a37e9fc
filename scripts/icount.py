#!/usr/bin/python3
"""Instruction counts per frame of the single-threaded render paths, under
valgrind's callgrind, compared with a baseline (issue 5, docs/benchmarking.md).

    icount.py measure --build-dir DIR [--out FILE]
    icount.py compare BASELINE.json MEASURED.json [--tolerance PCT]
    icount.py check --build-dir DIR --baseline FILE [--tolerance PCT] [--update] [--out FILE]
    icount.py selftest

Only the frames themselves are counted: bench/icount_frame.cpp renders a
warm-up frame, then calls raster_icount_frames(), and callgrind runs with
--collect-atstart=no --toggle-collect=raster_icount_frames.

Exit status of compare/check: 0 no case rose by more than the tolerance,
1 at least one did, 2 usage error or the baseline was measured on another
build (compiler or flags), where counts are not comparable.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

DEFAULT_TOLERANCE = 2.0  # percent; a 3% rise trips it, callgrind's noise is < 0.01%

# name -> raster_icount arguments: SCENE WxH MODE PATH THREADS TILE FRAMES.
# Small fixed scenes, one measured frame each (after an uncounted warm-up):
# the whole set runs in well under a minute.
CASES = {
    "reference/cornell/640x360/pixel": ["cornell", "640x360", "pixel", "reference", "1", "64", "1"],
    "tiled/cornell/640x360/pixel/threads:1/tile:128": ["cornell", "640x360", "pixel", "tiled", "1", "128", "1"],
    "reference/cornell/640x360/flat": ["cornell", "640x360", "flat", "reference", "1", "64", "1"],
    "tiled/cornell/640x360/wireframe/threads:1/tile:128": ["cornell", "640x360", "wireframe", "tiled", "1", "128", "1"],
    "reference/sphere-grid-8/640x360/pixel": ["sphere-grid:8", "640x360", "pixel", "reference", "1", "64", "1"],
    "tiled/sphere-grid-8/640x360/pixel/threads:1/tile:128": ["sphere-grid:8", "640x360", "pixel", "tiled", "1", "128", "1"],
    # a million small triangles: setup, clipping and binning dominate
    "reference/sphere-grid-32/320x180/pixel": ["sphere-grid:32", "320x180", "pixel", "reference", "1", "64", "1"],
    "tiled/sphere-grid-32/320x180/pixel/threads:1/tile:128": ["sphere-grid:32", "320x180", "pixel", "tiled", "1", "128", "1"],
    "reference/sphere-grid-4/320x180/vertex": ["sphere-grid:4", "320x180", "vertex", "reference", "1", "64", "1"],
    "tiled/sphere-grid-4/320x180/points/threads:1/tile:32": ["sphere-grid:4", "320x180", "points", "tiled", "1", "32", "1"],
}


def build_info(build_dir):
    """The compiler and flags the build was configured with (bench/CMakeLists.txt)."""
    header = os.path.join(build_dir, "bench", "raster_bench_build_info.h")
    try:
        with open(header) as f:
            m = re.search(r'RASTER_BENCH_BUILD_INFO "(.*)"', f.read())
            return m.group(1) if m else "unknown"
    except OSError:
        return "unknown"


def comparable_build(info):
    """The part of the build description that must match: everything but the
    test-only RASTER_SLOW_SPANS switch (so the slowed build can be checked)."""
    return re.sub(r",?\s*RASTER_SLOW_SPANS=\w*", "", info).strip()


def valgrind_version():
    try:
        return subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "missing"


def measure_case(exe, args, tmpdir):
    out = os.path.join(tmpdir, "callgrind.out")
    cmd = ["valgrind", "--tool=callgrind", "--collect-atstart=no",
           "--toggle-collect=raster_icount_frames", "--callgrind-out-file=" + out, exe] + args
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr[-2000:])
        raise RuntimeError("failed: " + " ".join(cmd))
    total = None
    with open(out) as f:
        for line in f:
            if line.startswith("totals:") or line.startswith("summary:"):
                total = int(line.split()[1])
    os.unlink(out)
    if not total:
        raise RuntimeError("no instruction total from callgrind for: " + " ".join(cmd))
    return total / int(args[6])


def git_state():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    def git(*args):
        try:
            return subprocess.run(["git", "-C", root] + list(args), capture_output=True, text=True).stdout.strip()
        except OSError:
            return ""
    rev = git("rev-parse", "HEAD") or "unknown"
    dirty = git("status", "--porcelain", "--untracked-files=no", "--", "core", "tiler", "scenes", "bench")
    return rev, "yes" if dirty else "no"


def measure(build_dir, cases=CASES):
    exe = os.path.join(build_dir, "bench", "raster_icount")
    if not os.access(exe, os.X_OK):
        raise RuntimeError(exe + " is not built")
    result = {
        "build": build_info(build_dir),
        "valgrind": valgrind_version(),
        "git_revision": git_state()[0],
        "git_dirty": git_state()[1],
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "unit": "instructions per frame (callgrind Ir), warm-up frame excluded",
        "cases": {},
    }
    with tempfile.TemporaryDirectory() as tmp:
        for name, args in cases.items():
            t0 = time.time()
            ir = measure_case(exe, args, tmp)
            result["cases"][name] = {"args": args, "ir_per_frame": ir}
            print("  measured %-52s %14.0f Ir/frame  (%.1fs)" % (name, ir, time.time() - t0), flush=True)
    return result


def compare(baseline, measured, tolerance, out=sys.stdout):
    """Returns 0 (fine), 1 (a regression above the tolerance) or 2 (not comparable)."""
    bb, mb = comparable_build(baseline.get("build", "")), comparable_build(measured.get("build", ""))
    if bb != mb:
        print("error: the baseline was measured on another build; instruction counts are not comparable.\n"
              "  baseline: %s\n  this run: %s\n"
              "Measure with the baseline's flags, or re-baseline (scripts/check-icount --update)." % (bb, mb),
              file=out)
        return 2
    print("%-52s %14s %14s %9s" % ("case", "baseline", "now", "change"), file=out)
    status = 0
    for name, base in baseline.get("cases", {}).items():
        now = measured.get("cases", {}).get(name)
        if now is None:
            print("%-52s %14.0f %14s %9s  (not measured)" % (name, base["ir_per_frame"], "-", "-"), file=out)
            continue
        b, n = base["ir_per_frame"], now["ir_per_frame"]
        change = 100.0 * (n - b) / b
        verdict = ""
        if change > tolerance:
            verdict = "  REGRESSION (> +%g%%)" % tolerance
            status = 1
        elif change < -tolerance:
            verdict = "  improved: consider re-baselining"
        print("%-52s %14.0f %14.0f %+8.2f%%%s" % (name, b, n, change, verdict), file=out)
    for name in measured.get("cases", {}):
        if name not in baseline.get("cases", {}):
            print("%-52s %14s %14.0f  (new: not in the baseline)" % (name, "-", measured["cases"][name]["ir_per_frame"]), file=out)
    print("instruction-count check: %s (tolerance +%g%%)" % ("FAILED" if status else "ok", tolerance), file=out)
    return status


def selftest():
    """The comparison logic on synthetic data (ctest: icount_compare_logic)."""
    import io
    base = {"build": "GNU 12, Release, flags: -O3, -march=x86-64-v3, RASTER_SLOW_SPANS=OFF",
            "cases": {"a": {"ir_per_frame": 1_000_000}, "b": {"ir_per_frame": 5_000_000}}}

    def run(a, b, build=None, tol=DEFAULT_TOLERANCE):
        m = {"build": build or base["build"].replace("OFF", "ON"),
             "cases": {"a": {"ir_per_frame": a}, "b": {"ir_per_frame": b}}}
        return compare(base, m, tol, out=io.StringIO())

    checks = [
        (run(1_000_000, 5_000_000), 0, "identical"),
        (run(1_000_500, 4_999_000), 0, "noise (0.05%)"),
        (run(1_015_000, 5_000_000), 0, "1.5% under the 2% tolerance"),
        (run(1_030_000, 5_000_000), 1, "a 3% rise must trip"),
        (run(1_000_000, 5_500_000), 1, "10% on the second case"),
        (run(800_000, 5_000_000), 0, "an improvement passes"),
        (run(1_000_000, 5_000_000, build="GNU 13, Release, flags: -O2"), 2, "another build is refused"),
        (run(1_030_000, 5_000_000, tol=5.0), 0, "tolerance is honoured"),
    ]
    failed = [what for got, want, what in checks if got != want]
    for what in failed:
        print("selftest FAILED: " + what)
    print("icount selftest: %d/%d ok" % (len(checks) - len(failed), len(checks)))
    return 1 if failed else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("measure")
    m.add_argument("--build-dir", required=True)
    m.add_argument("--out")
    c = sub.add_parser("compare")
    c.add_argument("baseline")
    c.add_argument("measured")
    c.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE)
    k = sub.add_parser("check")
    k.add_argument("--build-dir", required=True)
    k.add_argument("--baseline", required=True)
    k.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE)
    k.add_argument("--update", action="store_true", help="write the measurement as the new baseline")
    k.add_argument("--out", help="also write the measurement here")
    sub.add_parser("selftest")
    a = ap.parse_args()

    if a.cmd == "selftest":
        return selftest()
    if a.cmd == "compare":
        with open(a.baseline) as f1, open(a.measured) as f2:
            return compare(json.load(f1), json.load(f2), a.tolerance)
    try:
        result = measure(a.build_dir)
    except RuntimeError as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    if a.out:
        with open(a.out, "w") as f:
            json.dump(result, f, indent=2)
            f.write("\n")
    if a.cmd == "measure":
        if not a.out:
            json.dump(result, sys.stdout, indent=2)
        return 0
    if a.update:
        with open(a.baseline, "w") as f:
            json.dump(result, f, indent=2)
            f.write("\n")
        print("wrote baseline %s" % a.baseline)
        return 0
    if not os.path.exists(a.baseline):
        print("error: no baseline %s (create it with --update)" % a.baseline, file=sys.stderr)
        return 2
    with open(a.baseline) as f:
        return compare(json.load(f), result, a.tolerance)


if __name__ == "__main__":
    sys.exit(main())
