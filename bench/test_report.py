#!/usr/bin/python3
"""ctest report_texturing: report.py's "what texturing costs" table on a
synthetic run (no timing of anything real): each textured scene is set
against its "-untextured" twin of the same run, path and thread count, and
the ratios are the quotients of the medians worked out here."""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPORT = os.path.join(HERE, "report.py")


def rows(name, times):
    return [{"name": name, "run_name": name, "run_type": "iteration", "repetitions": len(times),
             "repetition_index": i, "threads": 1, "iterations": 5, "real_time": t, "cpu_time": t,
             "time_unit": "ms"} for i, t in enumerate(times)]


def main():
    # Medians: textured 1T 30, 2T 16; untextured 1T 12, 2T 8; llvmpipe 2T 40 against 25.
    runs = {
        "tiled/helmet/1920x1080/pixel/threads:1/tile:128/real_time": [31, 30, 29],
        "tiled/helmet/1920x1080/pixel/threads:2/tile:128/real_time": [16, 17, 15],
        "peer/helmet/1920x1080/pixel/threads:2/real_time": [40, 41, 39],
        "tiled/helmet-untextured/1920x1080/pixel/threads:1/tile:128/real_time": [12, 12, 13],
        "tiled/helmet-untextured/1920x1080/pixel/threads:2/tile:128/real_time": [8, 7, 9],
        "peer/helmet-untextured/1920x1080/pixel/threads:2/real_time": [25, 25, 26],
        "tiled/cornell/1920x1080/pixel/threads:1/tile:128/real_time": [3, 3, 3],  # no twin: no row
    }
    bench = [r for name, t in runs.items() for r in rows(name, t)]
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "run.json")
        with open(path, "w") as f:
            json.dump({"context": {"num_cpus": 2, "max_threads": 2}, "benchmarks": bench}, f)
        out = subprocess.run([sys.executable, REPORT, "summary", path], capture_output=True, text=True, check=True).stdout
        lines = [l.strip() for l in out.splitlines()]
        want = "helmet 1920x1080 pixel: tiled 1T 30.00 / 12.00 ms (2.50x), 2T 16.00 / 8.00 ms (2.00x); llvmpipe 2T 1.60x"
        failed = 0
        if want not in lines:
            print("FAIL: missing line %r in:\n%s" % (want, out))
            failed += 1
        if any(l.startswith("cornell") and "ms (" in l and "tiled 1T" in l for l in lines):
            print("FAIL: a scene without a twin got a texturing row:\n" + out)
            failed += 1
        os.makedirs(os.path.join(tmp, "out"))
        subprocess.run([sys.executable, REPORT, "readme", path, "--out-dir", os.path.join(tmp, "out")], capture_output=True,
                       text=True, check=True)
        readme = open(os.path.join(tmp, "out", "README.md")).read()
        row = "| helmet | 1920x1080 | pixel | 30.00 | 12.00 | 2.50x | 16.00 | 8.00 | 2.00x | 1.60x |"
        if row not in readme:
            print("FAIL: missing README row %r" % row)
            failed += 1
    print("report_texturing: %s" % ("FAILED" if failed else "ok"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
