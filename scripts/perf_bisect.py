#!/usr/bin/python3
"""scripts/perf-bisect GOOD BAD CASE: the first commit where an instruction-count
case (scripts/icount.py CASES) rose by more than the tolerance over GOOD's count
(issue 12 §3, docs/benchmarking.md).

    perf-bisect GOOD BAD CASE [--tolerance PCT] [--preset release] [--repo DIR]

It measures CASE at GOOD, then runs `git bisect run` in a worktree of its own
(build/perf-bisect/ of the repository; the caller's checkout is not touched),
building raster_icount at every revision it visits (incrementally, in the
worktree's build dir) and counting the case under callgrind: a revision is
"bad" when its count exceeds GOOD's by more than the tolerance (default 2 %,
as check-icount), "skip" (125) when it does not build. Prints the first bad
commit; exit 0 when one was found, 1 when BAD is not slower than GOOD, 2 on errors.
"""
import argparse
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import icount  # noqa: E402  (CASES, measure_case)


def git(repo, *args, check=True):
    return subprocess.run(["git", "-C", repo, *args], check=check, capture_output=True, text=True).stdout.strip()


def build_and_count(src, preset, case):
    """Builds raster_icount in src and returns CASE's instructions per frame, or None if it does not build."""
    bdir = os.path.join(src, "build", preset)
    log = os.path.join(src, "build", "perf-bisect-build.log")
    os.makedirs(os.path.dirname(log), exist_ok=True)
    with open(log, "a") as f:
        if not os.path.exists(os.path.join(bdir, "CMakeCache.txt")):
            if subprocess.run(["cmake", "--preset", preset], cwd=src, stdout=f, stderr=f).returncode:
                return None
        jobs = str(os.cpu_count() or 2)
        if subprocess.run(["cmake", "--build", bdir, "--target", "raster_icount", "-j", jobs],
                          cwd=src, stdout=f, stderr=f).returncode:
            return None
    with tempfile.TemporaryDirectory() as tmp:
        return icount.measure_case(os.path.join(bdir, "bench", "raster_icount"), icount.CASES[case], tmp)


def step(a):
    """One `git bisect run` step in the current directory: 0 good, 1 bad, 125 skip."""
    ir = build_and_count(os.getcwd(), a.preset, a.case)
    rev = git(os.getcwd(), "rev-parse", "--short=12", "HEAD")
    if ir is None:
        print("perf-bisect: %s does not build: skipped" % rev, flush=True)
        return 125
    change = 100.0 * (ir - a.good_ir) / a.good_ir
    bad = change > a.tolerance
    print("perf-bisect: %s %s %.0f Ir/frame (%+.2f%%): %s" % (rev, a.case, ir, change, "bad" if bad else "good"),
          flush=True)
    return 1 if bad else 0


def bisect(a):
    repo = git(a.repo, "rev-parse", "--show-toplevel")
    good, bad = git(repo, "rev-parse", a.good + "^{commit}"), git(repo, "rev-parse", a.bad + "^{commit}")
    wt = os.path.join(repo, "build", "perf-bisect", "wt")
    if not os.path.exists(os.path.join(wt, ".git")):
        os.makedirs(os.path.dirname(wt), exist_ok=True)
        git(repo, "worktree", "add", "--detach", "--force", wt, good)
    git(wt, "bisect", "reset", check=False)
    git(wt, "checkout", "--detach", "--force", good)
    good_ir = build_and_count(wt, a.preset, a.case)
    if good_ir is None:
        print("perf-bisect: GOOD (%s) does not build (log: %s/build/perf-bisect-build.log)" % (good[:12], wt),
              file=sys.stderr)
        return 2
    print("perf-bisect: GOOD %s: %s = %.0f Ir/frame; bad means > %+.1f%%" % (good[:12], a.case, good_ir, a.tolerance),
          flush=True)
    git(wt, "bisect", "start", bad, good)
    try:
        step_cmd = [sys.executable, os.path.abspath(__file__), "--step", "--case", a.case, "--preset", a.preset,
                    "--tolerance", str(a.tolerance), "--good-ir", repr(good_ir)]
        p = subprocess.run(["git", "-C", wt, "bisect", "run", *step_cmd], capture_output=True, text=True)
        for line in p.stdout.splitlines():
            if line.startswith("perf-bisect:"):
                print(line)
        first = None
        for line in p.stdout.splitlines():
            if line.endswith("is the first bad commit"):
                first = line.split()[0]
        if p.returncode != 0 or not first:
            sys.stdout.write(p.stdout[-2000:])
            sys.stderr.write(p.stderr[-2000:])
            print("perf-bisect: git bisect run failed (exit %d)" % p.returncode, file=sys.stderr)
            return 2
        if first == good:
            return 2
        if first == bad and step_result(wt, bad, a, good_ir) == 0:
            print("perf-bisect: BAD (%s) is not slower than GOOD by more than %g%%" % (bad[:12], a.tolerance))
            return 1
        print("perf-bisect: first commit where %s rose by > %g%%: %s" % (a.case, a.tolerance,
                                                                        git(repo, "log", "-1", "--oneline", first)))
        return 0
    finally:
        git(wt, "bisect", "reset", check=False)


def step_result(wt, rev, a, good_ir):
    """Re-checks one revision (git bisect names BAD when no commit is bad)."""
    git(wt, "checkout", "--detach", "--force", rev)
    ir = build_and_count(wt, a.preset, a.case)
    return 1 if ir is not None and 100.0 * (ir - good_ir) / good_ir > a.tolerance else 0


def main():
    ap = argparse.ArgumentParser(prog="perf-bisect", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("good", nargs="?")
    ap.add_argument("bad", nargs="?")
    ap.add_argument("case", nargs="?")
    ap.add_argument("--case", dest="case_opt")
    ap.add_argument("--tolerance", type=float, default=icount.DEFAULT_TOLERANCE)
    ap.add_argument("--preset", default="release")
    ap.add_argument("--repo", default=os.getcwd())
    ap.add_argument("--step", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--good-ir", type=float, help=argparse.SUPPRESS)
    a = ap.parse_args()
    a.case = a.case or a.case_opt
    if a.case not in icount.CASES:
        print("perf-bisect: unknown case '%s'; the cases:\n  %s" % (a.case, "\n  ".join(icount.CASES)),
              file=sys.stderr)
        return 2
    if a.step:
        return step(a)
    if not (a.good and a.bad):
        ap.print_usage(sys.stderr)
        return 2
    try:
        return bisect(a)
    except subprocess.CalledProcessError as e:
        print("perf-bisect: %s failed: %s" % (" ".join(e.cmd), e.stderr.strip()), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
