#!/usr/bin/python3
"""Summaries of raster_bench's Google Benchmark JSON (docs/benchmarking.md).

    report.py summary RUN.json            the summary tables, on stdout
    report.py readme RUN.json --out-dir results [--icount FILE] [--demo FILE]
                                          results/README.md and its charts

Times are medians over the repetitions of real (wall) time per frame. Ratios
(speedups) are taken between rows of the same run, so they are what a noisy
shared machine moves least.
"""
import argparse
import json
import os
import re
import sys
from collections import OrderedDict


DEFAULT_TILE = 128  # tiler/tiled_renderer.h TiledOptions::tile
NAME_RE = re.compile(
    r"^(?P<path>reference|tiled|peer)/(?P<scene>[^/]+)/(?P<w>\d+)x(?P<h>\d+)/(?P<mode>[a-z]+)"
    r"(?:/threads:(?P<threads>\d+)(?:/tile:(?P<tile>\d+))?)?(?:/real_time)?$")
# bench/raster_bench.cpp kPeerDisagreeFrac: images differing on more pixels are flagged.
PEER_DISAGREE_FRAC = 0.01


def median(v):
    v = sorted(v)
    n = len(v)
    if not n:
        return float("nan")
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def to_ms(value, unit):
    return value * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[unit]


class Run:
    """Per-benchmark medians of one raster_bench JSON file."""

    def __init__(self, path):
        with open(path) as f:
            self.data = json.load(f)
        self.context = self.data.get("context", {})
        times = OrderedDict()
        counters = {}
        for b in self.data.get("benchmarks", []):
            if b.get("run_type") == "aggregate":
                continue
            name = b.get("run_name", b["name"])
            m = NAME_RE.match(name)
            if not m or b.get("error_occurred"):
                continue
            key = (m["path"], m["scene"], int(m["w"]), int(m["h"]), m["mode"],
                   int(m["threads"]) if m["threads"] else 0, int(m["tile"]) if m["tile"] else 0)
            times.setdefault(key, []).append(to_ms(b["real_time"], b["time_unit"]))
            counters.setdefault(key, []).append(b)
        self.ms = OrderedDict((k, median(v)) for k, v in times.items())
        self.cv = {}
        for k, v in times.items():
            if len(v) > 1:
                mean = sum(v) / len(v)
                var = sum((x - mean) ** 2 for x in v) / (len(v) - 1)
                self.cv[k] = 100.0 * var ** 0.5 / mean if mean else 0.0
        self.reps = {k: len(v) for k, v in times.items()}
        self.rows = counters
        self.max_threads = int(self.context.get("max_threads", 0)) or max(
            [k[5] for k in self.ms] + [1])

    def triangles(self, key):
        """Triangles per frame, from the triangles/s and frames/s rates."""
        rows = self.rows.get(key, [])
        for b in rows:
            if b.get("frames"):
                return round(b["triangles"] / b["frames"])
        return 0

    def counter(self, key, name):
        vals = [b[name] for b in self.rows.get(key, []) if name in b]
        return median(vals) if vals else None

    def ref(self, scene, w, h, mode):
        return self.ms.get(("reference", scene, w, h, mode, 0, 0))

    def tiled(self, scene, w, h, mode, threads, tile=None):
        tile = DEFAULT_TILE if tile is None else tile
        return self.ms.get(("tiled", scene, w, h, mode, threads, tile))

    def configs(self):
        """(scene, w, h, mode) in the order they ran."""
        seen = OrderedDict()
        for k in self.ms:
            seen.setdefault(k[1:5], None)
        return list(seen)


def fmt(v, digits=2):
    if v is None or v != v:
        return "-"
    return "%.*f" % (digits, v)


def ratio(a, b):
    return a / b if a and b else None


def summary_rows(run):
    n = run.max_threads
    rows = []
    for scene, w, h, mode in run.configs():
        ref = run.ref(scene, w, h, mode)
        t1 = run.tiled(scene, w, h, mode, 1)
        tn = run.tiled(scene, w, h, mode, n) if n > 1 else None
        if ref is None and t1 is None and tn is None:
            continue  # only sweep rows
        best = tn or t1 or ref
        key = next(k for k in run.ms if k[1:5] == (scene, w, h, mode))
        tris = run.triangles(key)
        cvs = [run.cv.get(k) for k in run.ms if k[1:5] == (scene, w, h, mode) and k[0] != "peer"
               and k[6] in (0, DEFAULT_TILE)
               and k[5] in (0, 1, n)]
        cvs = [c for c in cvs if c is not None]
        rows.append({
            "scene": scene, "res": "%dx%d" % (w, h), "mode": mode, "tris": tris,
            "ref": ref, "t1": t1, "tn": tn,
            "s1": ratio(ref, t1), "sn": ratio(ref, tn), "scale": ratio(t1, tn),
            "mtri": tris / best / 1e3 if best else None,
            "mpix": w * h / best / 1e3 if best else None,
            "cv": max(cvs) if cvs else None,
            "cores": run.counter(("tiled", scene, w, h, mode, n, DEFAULT_TILE), "cpu_per_wall") if n > 1 else None,
        })
    return rows


def markdown_summary(run):
    n = run.max_threads
    out = ["| scene | resolution | mode | triangles | reference ms | tiled 1T ms | tiled %dT ms | "
           "1T vs ref | %dT vs ref | %dT vs 1T | Mtri/s (%dT) | Mpix/s (%dT) | %dT cores busy | worst cv |" % (
               n, n, n, n, n, n),
           "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in summary_rows(run):
        out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["scene"], r["res"], r["mode"], "{:,}".format(r["tris"]), fmt(r["ref"]), fmt(r["t1"]),
            fmt(r["tn"]), fmt(r["s1"]) + "x" if r["s1"] else "-", fmt(r["sn"]) + "x" if r["sn"] else "-",
            fmt(r["scale"]) + "x" if r["scale"] else "-", ("%.3g" % r["mtri"]) if r["mtri"] else "-", fmt(r["mpix"], 0), fmt(r["cores"], 2),
            fmt(r["cv"], 1) + "%" if r["cv"] is not None else "-"))
    out.append("")
    out.append("*cores busy*: the process's CPU time over wall time on the %d-thread row (counter "
               "`cpu_per_wall`): near %d when the threads ran in parallel, near 1 when they did not get the "
               "cores (another process had one). *worst cv*: the largest coefficient of variation over the "
               "repetitions among the row's three measurements — how noisy the machine was." % (n, n))
    return "\n".join(out)


def text_summary(run):
    n = run.max_threads
    head = ["scene", "resolution", "mode", "tris", "ref ms", "tiled 1T", "tiled %dT" % n,
            "1T/ref", "%dT/ref" % n, "%dT/1T" % n, "Mtri/s", "Mpix/s", "cores", "cv"]
    body = []
    for r in summary_rows(run):
        body.append([r["scene"], r["res"], r["mode"], str(r["tris"]), fmt(r["ref"]), fmt(r["t1"]),
                     fmt(r["tn"]), fmt(r["s1"]) + "x" if r["s1"] else "-",
                     fmt(r["sn"]) + "x" if r["sn"] else "-",
                     fmt(r["scale"]) + "x" if r["scale"] else "-", ("%.3g" % r["mtri"]) if r["mtri"] else "-", fmt(r["mpix"], 0), fmt(r["cores"], 1),
                     fmt(r["cv"], 0) + "%" if r["cv"] is not None else "-"])
    widths = [max(len(x) for x in col) for col in zip(head, *body)] if body else [len(h) for h in head]
    lines = []
    def line(cells):
        return "  ".join(c.ljust(wd) if i < 3 else c.rjust(wd) for i, (c, wd) in enumerate(zip(cells, widths)))
    lines.append(line(head))
    lines.append("  ".join("-" * wd for wd in widths))
    lines += [line(b) for b in body]
    return "\n".join(lines)


def sweeps(run):
    """{(scene, w, h, mode): {"threads": [(t, ms)], "tiles": [(tile, ms)]}} for the default-tile thread
    sweep and the N-thread tile sweep."""
    n = run.max_threads
    out = OrderedDict()
    for (path, scene, w, h, mode, t, tile), ms in run.ms.items():
        if path != "tiled":
            continue
        s = out.setdefault((scene, w, h, mode), {"threads": {}, "tiles": {}})
        if tile == DEFAULT_TILE:
            s["threads"][t] = ms
        if t == n:
            s["tiles"][tile] = ms
    return OrderedDict((k, {"threads": sorted(v["threads"].items()), "tiles": sorted(v["tiles"].items())})
                       for k, v in out.items() if len(v["threads"]) > 2 or len(v["tiles"]) > 2)


def text_sweeps(run):
    lines = []
    for (scene, w, h, mode), s in sweeps(run).items():
        ref = run.ref(scene, w, h, mode)
        if len(s["threads"]) > 2:
            lines.append("%s %dx%d %s, tile %d, by threads: " % (scene, w, h, mode, DEFAULT_TILE) + ", ".join(
                "%d: %.2f ms%s" % (t, ms, " (%.2fx ref)" % (ref / ms) if ref else "") for t, ms in s["threads"]))
        if len(s["tiles"]) > 2:
            lines.append("%s %dx%d %s, %d threads, by tile: " % (scene, w, h, mode, run.max_threads) + ", ".join(
                "%d: %.2f ms" % (t, ms) for t, ms in s["tiles"]))
    return "\n".join(lines)


def peer_rows(run):
    """Per configuration with llvmpipe rows (raster_bench --peer llvmpipe): the peer's
    and our tiled times at 1 and N threads from this run, and the images' agreement."""
    n = run.max_threads
    rows = []
    for scene, w, h, mode in run.configs():
        p1 = run.ms.get(("peer", scene, w, h, mode, 1, 0))
        pn = run.ms.get(("peer", scene, w, h, mode, n, 0)) if n > 1 else None
        if p1 is None and pn is None:
            continue
        key = ("peer", scene, w, h, mode, 1 if p1 is not None else n, 0)
        frac = run.counter(key, "peer_frac_gt16")
        t1, tn = run.tiled(scene, w, h, mode, 1), run.tiled(scene, w, h, mode, n) if n > 1 else None
        rows.append({"scene": scene, "res": "%dx%d" % (w, h), "mode": mode, "p1": p1, "t1": t1,
                     "v1": ratio(p1, t1), "pn": pn, "tn": tn, "vn": ratio(pn, tn), "frac": frac,
                     "psnr": run.counter(key, "peer_psnr_db"),
                     "flag": frac is not None and frac > PEER_DISAGREE_FRAC})
    return rows


def markdown_llvmpipe(run):
    n = run.max_threads
    rows = peer_rows(run)
    if not rows:
        return ""
    out = ["| scene | resolution | mode | llvmpipe 1T ms | tiled 1T ms | 1T: llvmpipe / ours | llvmpipe %dT ms | "
           "tiled %dT ms | %dT: llvmpipe / ours | pixels > 16/255 | PSNR dB | |" % (n, n, n),
           "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["scene"], r["res"], r["mode"], fmt(r["p1"]), fmt(r["t1"]), fmt(r["v1"]) + "x" if r["v1"] else "-",
            fmt(r["pn"]), fmt(r["tn"]), fmt(r["vn"]) + "x" if r["vn"] else "-",
            fmt(100 * r["frac"], 3) + "%" if r["frac"] is not None else "-", fmt(r["psnr"], 1),
            "**IMAGES DISAGREE**" if r["flag"] else ""))
    return "\n".join(out)


def text_llvmpipe(run):
    rows = peer_rows(run)
    if not rows:
        return ""
    n = run.max_threads
    lines = ["llvmpipe (same run; ratio > 1: llvmpipe slower):"]
    for r in rows:
        lines.append("  %s %s %s: 1T %s vs %s ms (%sx), %dT %s vs %s ms (%sx), %s of pixels > 16/255, PSNR %s dB%s" % (
            r["scene"], r["res"], r["mode"], fmt(r["p1"]), fmt(r["t1"]), fmt(r["v1"]), n, fmt(r["pn"]),
            fmt(r["tn"]), fmt(r["vn"]), fmt(100 * r["frac"], 3) + "%" if r["frac"] is not None else "-",
            fmt(r["psnr"], 1), "  IMAGES DISAGREE" if r["flag"] else ""))
    return "\n".join(lines)


UNTEXTURED = "-untextured"  # bench/raster_bench.cpp get_scene: a scene's twin without textures


def texturing_rows(run):
    """Per textured scene whose untextured twin ran (raster_bench's default suite): what
    texturing costs, as textured / untextured time, for our tiled path at 1 and N threads
    and for llvmpipe, all from this run."""
    n = run.max_threads
    rows = []
    for twin, w, h, mode in run.configs():
        if not twin.endswith(UNTEXTURED):
            continue
        scene = twin[:-len(UNTEXTURED)]
        cells = {"scene": scene, "res": "%dx%d" % (w, h), "mode": mode}
        for tag, threads in (("1", 1), ("n", n)):
            if tag == "n" and n <= 1:
                continue
            for path, key in (("tiled", "t"), ("peer", "p")):
                tex = run.ms.get((path, scene, w, h, mode, threads, DEFAULT_TILE if path == "tiled" else 0))
                untex = run.ms.get((path, twin, w, h, mode, threads, DEFAULT_TILE if path == "tiled" else 0))
                cells[key + tag] = tex
                cells[key + tag + "u"] = untex
                cells[key + tag + "r"] = ratio(tex, untex)
        rows.append(cells)
    return rows


def markdown_texturing(run):
    rows = texturing_rows(run)
    if not rows:
        return ""
    n = run.max_threads
    out = ["| scene | resolution | mode | tiled 1T ms | untextured | textured / untextured | tiled %dT ms | "
           "untextured | textured / untextured | llvmpipe %dT: textured / untextured |" % (n, n),
           "|---|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["scene"], r["res"], r["mode"], fmt(r.get("t1")), fmt(r.get("t1u")), fmt(r.get("t1r")) + "x",
            fmt(r.get("tn")), fmt(r.get("tnu")), fmt(r.get("tnr")) + "x", fmt(r.get("pnr")) + "x"))
    return "\n".join(out)


def text_texturing(run):
    rows = texturing_rows(run)
    if not rows:
        return ""
    n = run.max_threads
    lines = ["texturing (textured / untextured twin, same run; 1.5x is issue 9's bound):"]
    for r in rows:
        lines.append("  %s %s %s: tiled 1T %s / %s ms (%sx), %dT %s / %s ms (%sx); llvmpipe %dT %sx" % (
            r["scene"], r["res"], r["mode"], fmt(r.get("t1")), fmt(r.get("t1u")), fmt(r.get("t1r")), n,
            fmt(r.get("tn")), fmt(r.get("tnu")), fmt(r.get("tnr")), n, fmt(r.get("pnr"))))
    return "\n".join(lines)


def markdown_stages(run):
    """Where the time goes: the per-stage counters of each configuration's N-thread
    tiled row (1 thread when there is no N-thread row), medians over the repetitions."""
    n = run.max_threads
    out = []
    for scene, w, h, mode in run.configs():
        key = next((k for k in (("tiled", scene, w, h, mode, n, DEFAULT_TILE),
                                ("tiled", scene, w, h, mode, 1, DEFAULT_TILE)) if k in run.ms), None)
        if key is None or run.counter(key, "pairs") is None:
            continue
        c = lambda name: run.counter(key, name)
        ms = lambda name: fmt(c(name) / 1e6, 2) if c(name) is not None else "-"
        count = lambda name: "{:,}".format(round(c(name))) if c(name) is not None else "-"
        out.append("| %s | %s | %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            scene, "%dx%d" % (w, h), mode, key[5], fmt(run.ms[key]), ms("setup_ns"), ms("binning_ns"),
            ms("raster_ns"), fmt(100 * c("wait_fraction"), 0) + "%" if c("wait_fraction") is not None else "-",
            count("tri_in"), count("tri_culled"), count("tri_clipped"), count("pairs"),
            count("pixels_shaded") + " / " + count("pixels_written"), fmt(c("overdraw"), 2)))
    if not out:
        return ""
    return "\n".join([
        "| scene | resolution | mode | threads | ms/frame | setup ms | binning ms | raster ms | waiting | "
        "triangles in | culled | clipped | (triangle, tile) pairs | pixels shaded / written | overdraw |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"] + out + [
        "", "Stage times are per frame, summed over the threads that ran the stage (so with N threads they "
        "can add up to N x the frame time); *waiting* is the fraction of the threads' wall time spent in "
        "none of them. *Overdraw*: fragments shaded per pixel covered at the end. A dash: the tiler did "
        "not measure it in this build."])


def context_lines(run):
    c = run.context
    keys = ["date_utc", "git_revision", "git_dirty", "suite", "host_name", "cpu_model", "num_cpus",
            "mhz_per_cpu", "kernel", "build", "max_threads", "library_build_type", "load_avg"]
    out = []
    for k in keys:
        if k in c:
            v = c[k]
            if isinstance(v, list):
                v = ", ".join("%.2f" % x if isinstance(x, float) else str(x) for x in v)
            out.append((k, str(v)))
    caches = c.get("caches")
    if caches:
        out.append(("caches", ", ".join("L%d %s %dK" % (x["level"], x["type"], x["size"] // 1024) for x in caches)))
    return out


# ------------------------------------------------------------------ charts

def charts(run, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    made = []
    sw = sweeps(run)
    n = run.max_threads

    fig, ax = plt.subplots(figsize=(7, 4.2))
    any_line = False
    for (scene, w, h, mode), s in sw.items():
        if len(s["threads"]) > 2:
            ts = [t for t, _ in s["threads"]]
            fps = [1000.0 / ms for _, ms in s["threads"]]
            base = fps[0]
            ax.plot(ts, [f / base for f in fps], marker="o", label="%s %dx%d %s (1T: %.1f ms)" % (
                scene, w, h, mode, s["threads"][0][1]))
            ax.set_xticks(ts)
            any_line = True
    if any_line:
        ax.axvline(int(run.context.get("num_cpus", n)), color="grey", ls=":", lw=1)
        ax.set_xlabel("threads (dotted: cores)")
        ax.set_ylabel("throughput relative to 1 thread")
        ax.set_title("Tiled path: throughput against thread count (tile %d)" % DEFAULT_TILE)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "chart-threads.png"), dpi=90)
        made.append(("Throughput against thread count", "chart-threads.png"))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.2))
    any_line = False
    for (scene, w, h, mode), s in sw.items():
        if len(s["tiles"]) > 2:
            tiles = [t for t, _ in s["tiles"]]
            ref64 = dict(s["tiles"]).get(DEFAULT_TILE, s["tiles"][0][1])
            ax.plot(tiles, [ref64 / ms for _, ms in s["tiles"]], marker="o",
                    label="%s %dx%d %s (tile %d: %.1f ms)" % (scene, w, h, mode, DEFAULT_TILE, ref64))
            any_line = True
    if any_line:
        ax.set_xscale("log", base=2)
        ax.set_xticks(sorted({t for s in sw.values() for t, _ in s["tiles"]}))
        ax.get_xaxis().set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.set_xlabel("tile side (pixels)")
        ax.set_ylabel("throughput relative to tile %d" % DEFAULT_TILE)
        ax.set_title("Tiled path at %d threads: throughput against tile size" % n)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "chart-tiles.png"), dpi=90)
        made.append(("Throughput against tile size", "chart-tiles.png"))
    plt.close(fig)

    rows = [r for r in summary_rows(run) if r["s1"] or r["sn"]]
    if rows:
        fig, ax = plt.subplots(figsize=(8, 0.32 * len(rows) + 1.5))
        labels = ["%s %s %s" % (r["scene"], r["res"], r["mode"]) for r in rows]
        y = range(len(rows))
        ax.barh([i - 0.2 for i in y], [r["s1"] or 0 for r in rows], height=0.4, label="tiled 1 thread")
        ax.barh([i + 0.2 for i in y], [r["sn"] or 0 for r in rows], height=0.4, label="tiled %d threads" % n)
        ax.axvline(1.0, color="black", lw=1)
        ax.set_yticks(list(y))
        ax.set_yticklabels(labels, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel("speedup against the reference path (same run)")
        ax.set_title("Speedup per scene")
        ax.grid(axis="x", alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "chart-speedup.png"), dpi=90)
        made.append(("Speedup per scene", "chart-speedup.png"))
        plt.close(fig)
    return made


def history_chart(history_path, out_dir):
    """The history chart (scripts/history.py) as one more chart, when there are records."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
    import history
    records = history.read_history(history_path)
    if len(records) < 2:
        return []
    history.draw(records, "min_ms", os.path.join(out_dir, "chart-history.png"))
    return [("History by revision (fastest repetition; `scripts/bench-history` flags the change points)",
             "chart-history.png")]


def readme(run, run_path, out_dir, icount_path=None, demo_path=None, history_path=None):
    os.makedirs(out_dir, exist_ok=True)
    made = charts(run, out_dir)
    if history_path and os.path.exists(history_path):
        made += history_chart(history_path, out_dir)
    rel = os.path.relpath(run_path, out_dir)
    L = ["# Benchmark results",
         "",
         "Generated by `bench/report.py readme` from [`%s`](%s) (`scripts/bench --baseline` regenerates it; "
         "see [docs/benchmarking.md](../docs/benchmarking.md)). Times are medians of wall time per frame over "
         "the repetitions; every ratio compares rows of this same run." % (rel, rel),
         "",
         "## Machine and build", "",
         "| | |", "|---|---|"]
    L += ["| %s | %s |" % (k, v.replace("|", "\\|")) for k, v in context_lines(run)]
    L += ["", "## Summary", "", markdown_summary(run), ""]
    stages = markdown_stages(run)
    if stages:
        L += ["## Where the time goes", "", stages, ""]
    sw = text_sweeps(run)
    if sw:
        L += ["## Sweeps", "", "```", sw, "```", ""]
    lp = markdown_llvmpipe(run)
    if lp:
        L += ["## Against llvmpipe", "",
              "Mesa's llvmpipe rendering the same scenes through EGL (`raster_bench --peer llvmpipe`), "
              "measured in this run with the same repetitions and statistic (median ms per frame). "
              "Ratios above 1: llvmpipe is slower. Image agreement: the fraction of pixels whose colour "
              "differs from ours by more than 16/255 in a channel, and the PSNR; rows over %.0f %% are "
              "flagged." % (100 * PEER_DISAGREE_FRAC), "", lp, ""]
    tx = markdown_texturing(run)
    if tx:
        L += ["## What texturing costs", "",
              "Each textured scene against its untextured twin (`<scene>-untextured`: the same scene loaded "
              "with `SceneOptions::textures` off, i.e. `raster render --untextured`: every material drawn "
              "with its factors alone), medians of this run. Issue 9 aims at textured / untextured <= 1.5x.",
              "", tx, ""]
    if made:
        L += ["## Charts", ""]
        for title, f in made:
            L += ["### " + title, "", "![%s](%s)" % (title, f), ""]
    img_dir = os.path.join(out_dir, "images")
    if os.path.isdir(img_dir):
        files = set(f for f in os.listdir(img_dir) if f.endswith(".png"))
        renders = sorted(f for f in files if not f.endswith(("-tiles.png", "-llvmpipe.png")))
        if renders:
            L += ["## Renders", "", "Each benchmarked scene and mode: the reference path's render (the tiled "
                  "path's output was checked equal byte for byte when these were written), beside it the tile "
                  "heat map (each tile's raster time, median of 5 frames, black = none, pale yellow = the "
                  "slowest tile) and llvmpipe's render when the run had `--peer llvmpipe`.", ""]
            for f in renders:
                stem = f[:-4]
                extras = [stem + e for e in ("-tiles.png", "-llvmpipe.png") if stem + e in files]
                width = 320 if extras else 480
                cells = ["<img src=\"images/%s\" width=\"%d\">" % (g, width) for g in [f] + extras]
                L += ["**%s**" % stem, "", " ".join(cells), ""]
    if icount_path and os.path.exists(icount_path):
        with open(icount_path) as f:
            ic = json.load(f)
        L += ["## Instruction-count baseline", "",
              "`scripts/check-icount` compares against [`%s`](%s) (callgrind, instructions per frame, "
              "warm-up excluded; build: %s; revision %s)." % (
                  os.path.basename(icount_path), os.path.relpath(icount_path, out_dir), ic.get("build", "?"),
                  ic.get("git_revision", "?")[:12]), "",
              "| case | Ir per frame |", "|---|---:|"]
        for name, c in ic.get("cases", {}).items():
            L.append("| %s | {:,} |".format(round(c["ir_per_frame"])) % name)
        L.append("")
    if demo_path and os.path.exists(demo_path):
        L += ["## Regression checks demonstrated", "",
              "A build with `-DRASTER_SLOW_SPANS=ON` (a busy loop per span) against this baseline: see "
              "[%s](%s)." % (os.path.basename(demo_path), os.path.relpath(demo_path, out_dir)), ""]
    with open(os.path.join(out_dir, "README.md"), "w") as f:
        f.write("\n".join(L))
    print("wrote %s/README.md (%d charts)" % (out_dir, len(made)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("summary")
    s.add_argument("json")
    r = sub.add_parser("readme")
    r.add_argument("json")
    r.add_argument("--out-dir", required=True)
    r.add_argument("--icount")
    r.add_argument("--demo")
    r.add_argument("--history", help="results/history/history.jsonl: adds the history chart")
    a = ap.parse_args()
    run = Run(a.json)
    if not run.ms:
        print("no raster_bench rows in %s" % a.json, file=sys.stderr)
        return 1
    if a.cmd == "summary":
        c = run.context
        print("raster_bench %s suite, %s, revision %s%s, %s CPUs (%s)" % (
            c.get("suite", "?"), c.get("date_utc", "?"), c.get("git_revision", "?")[:12],
            " (dirty)" if c.get("git_dirty") == "yes" else "", c.get("num_cpus", "?"), c.get("cpu_model", "?")))
        print("median wall time per frame over %d repetition(s); speedups between rows of this run\n" %
              max(run.reps.values()))
        print(text_summary(run))
        print("(cores: CPU time / wall time of the %d-thread row; cv: worst coefficient of variation)" % run.max_threads)
        sw = text_sweeps(run)
        if sw:
            print("\n" + sw)
        lp = text_llvmpipe(run)
        if lp:
            print("\n" + lp)
        tx = text_texturing(run)
        if tx:
            print("\n" + tx)
        return 0
    readme(run, a.json, a.out_dir, a.icount, a.demo, a.history)
    return 0


if __name__ == "__main__":
    sys.exit(main())
