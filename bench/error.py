#!/usr/bin/env python3
"""Run time against image error (issue 6): `make bench-error`.

For spheres-S, S in {4, 8, 16, 32, 64, 128, 256}, each shading mode (flat,
Gouraud, Phong) and each precision class (exact, half, fast) with the best
ISA, and for Gouraud and Phong (whose kernel runs per vertex or per pixel)
each ISA (scalar, sse2, avx2, avx512 as the CPU has them) at the default
class half:

  * time per frame: `illum bench` (2 threads, 1920x1080), the median of the
    timed frames after the warm-up frames;
  * image error of the frame (float32 EXR, so that no half rounding hides
    the exact class) against
      (a) the reference path of the same triangles: Phong mode in double,
          the model per pixel (`illum render --reference`), which is what
          SHADING.md section 8 calls the image error; and the reference path
          in the same mode (the precision error alone);
      (b) the analytic spheres (`illum render --analytic`);
    with `illum compare --json`: max and RMS over pixels covered in either
    image (silhouettes included), and over pixels covered in both.

Timings are taken first, all of them, with nothing else of this script
running; the renders and comparisons follow. Output in OUT (default
build/bench): error.csv (one row per configuration), error.png (error
against time, log scales, the Pareto front marked), error.md (the budget
table for the README) and error.jsonl (the raw bench lines).

Options: --sizes 4,8 (subset), --quick (S <= 64, fewer frames), --frames N,
--illum PATH, --out DIR, --replot CSV (redraw the plot and the tables from
an error.csv without measuring). Needs matplotlib (the Makefile installs it with pip).
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import time

MODES = ["flat", "gouraud", "phong"]
PRECISIONS = ["exact", "half", "fast"]
ALL_ISAS = ["scalar", "sse2", "avx2", "avx512"]
WIDTH, HEIGHT, THREADS = 1920, 1080, 2


def log(msg):
    print("bench-error: " + msg, file=sys.stderr, flush=True)


def run(cmd, capture=True):
    p = subprocess.run(cmd, stdout=subprocess.PIPE if capture else None, stderr=subprocess.PIPE,
                       text=True)
    if p.returncode not in (0, 1):  # compare: 1 = above a tolerance (none given here)
        raise RuntimeError("%s failed (%d): %s" % (" ".join(cmd), p.returncode, p.stderr.strip()))
    return p.stdout


def isas_of_cpu(illum):
    """The ISAs the CPU runs: a forced ISA falls back to the best one, which
    the bench line reports, so ask for each and keep those that stick."""
    found = []
    for isa in ALL_ISAS:
        out = run([illum, "bench", "spheres-2", "--isa", isa, "--frames", "1", "--warmup", "0",
                   "--size", "64x36", "--threads", "1"])
        if json.loads(out)["isa"] == isa:
            found.append(isa)
    return found


def frames_for(S, args):
    if args.frames:
        return args.frames, 1
    return (5, 1) if S >= 128 else (9, 2)


def bench(illum, S, mode, prec, isa, args):
    frames, warmup = frames_for(S, args)
    out = run([illum, "bench", "spheres-%d" % S, "--mode", mode, "--precision", prec, "--isa", isa,
               "--threads", str(THREADS), "--size", "%dx%d" % (WIDTH, HEIGHT),
               "--frames", str(frames), "--warmup", str(warmup)])
    return json.loads(out)


def render(illum, S, path, extra):
    run([illum, "render", "spheres-%d" % S, "--float", "--threads", str(THREADS),
         "--size", "%dx%d" % (WIDTH, HEIGHT), "--out", path] + extra)


def compare(illum, ref, img):
    return json.loads(run([illum, "compare", ref, img, "--json"]))


def pareto(points):
    """Indices of the points no other point beats in both time and error."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def plot(rows, path, best_isa):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"flat": "#1f77b4", "gouraud": "#2ca02c", "phong": "#d62728"}
    markers = {"exact": "o", "half": "s", "fast": "^"}
    fig, axes = plt.subplots(1, 2, figsize=(15, 6.5))
    panels = [("rms_analytic", "RMS error against the analytic spheres\n(pixels covered in either image)"),
              ("rms_refpath", "RMS error against the reference path of the same triangles\n"
                              "(Phong in double, identical coverage)")]
    for ax, (key, title) in zip(axes, panels):
        sel = [r for r in rows if r["isa"] == best_isa]
        for r in sel:
            ax.scatter(r["median_ms"], max(r[key], 1e-9), c=colours[r["mode"]], marker=markers[r["precision"]],
                       s=36, alpha=0.85, edgecolors="none")
            if r["precision"] == "half":
                ax.annotate(str(r["S"]), (r["median_ms"], max(r[key], 1e-9)), fontsize=7,
                            xytext=(3, 3), textcoords="offset points", color=colours[r["mode"]])
        pts = [(r["median_ms"], max(r[key], 1e-9)) for r in sel]
        front = pareto(pts)
        fx = [pts[i][0] for i in front]
        fy = [pts[i][1] for i in front]
        ax.step(fx, fy, where="post", color="black", lw=1.2, zorder=0, label="Pareto front")
        ax.scatter(fx, fy, s=110, facecolors="none", edgecolors="black", lw=1.2, zorder=3)
        ax.set_xscale("log")
        ax.set_yscale("log", base=2)
        ax.set_xlabel("time per frame, ms (median; %d threads, %dx%d; log scale)" % (THREADS, WIDTH, HEIGHT))
        ax.set_ylabel("RMS absolute error, linear RGB (log2 scale)")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
    handles = [plt.Line2D([], [], color=c, marker="o", ls="", label=m) for m, c in colours.items()]
    handles += [plt.Line2D([], [], color="grey", marker=mk, ls="", label=p) for p, mk in markers.items()]
    handles += [plt.Line2D([], [], color="black", lw=1.2, marker="o", mfc="none", label="Pareto front")]
    axes[0].legend(handles=handles, fontsize=8, loc="upper right", title="mode / precision (number: S)",
                   title_fontsize=8)
    fig.suptitle("illum: spheres-S, S = 4 ... 256, three shading modes x three precision classes (ISA %s)"
                 % best_isa, fontsize=11)
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def budget_table(rows, best_isa, key, what):
    """For each budget on rows[key] (an error against the analytic spheres),
    the fastest configuration that meets it."""
    lines = ["| %s budget | fastest configuration | ms | RMS | max (both covered) |" % what,
             "|---|---|---|---|---|"]
    sel = [r for r in rows if r["isa"] == best_isa]
    for k in range(0, 13):
        b = 2.0 ** -k
        ok = [r for r in sel if r[key] <= b]
        if not ok:
            lines.append("| 2^-%d = %.3g | none | | | |" % (k, b))
            continue
        r = min(ok, key=lambda r: r["median_ms"])
        lines.append("| 2^-%d = %.3g | %s, spheres-%d, %s | %.1f | %.3g | %.3g |"
                     % (k, b, r["mode"], r["S"], r["precision"], r["median_ms"], r["rms_analytic"],
                        r["max_both_analytic"]))
    return "\n".join(lines)


def read_csv(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for k, v in r.items():
                if k in ("mode", "precision", "isa", "kernel"):
                    continue
                r[k] = int(v) if k in ("S", "triangles", "frames") or k.startswith("mismatch") else (
                    float(v) if v != "" else math.inf)
            rows.append(r)
    return rows


def write_outputs(rows, out, best_isa, header):
    png_path = os.path.join(out, "error.png")
    plot(rows, png_path, best_isa)
    md = [header, "",
          budget_table(rows, best_isa, "rms_analytic", "RMS (vs analytic, pixels covered in either)"), "",
          budget_table(rows, best_isa, "max_both_analytic", "max (vs analytic, pixels covered in both)"), "",
          "| S | mode | precision | isa | ms | RMS vs analytic | max (both) vs analytic | RMS vs ref. path | max vs same-mode ref. path |",
          "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append("| %d | %s | %s | %s | %.1f | %.3g | %.3g | %.3g | %.3g |"
                  % (r["S"], r["mode"], r["precision"], r["isa"], r["median_ms"], r["rms_analytic"],
                     r["max_both_analytic"], r["rms_refpath"], r["max_samemode"]))
    with open(os.path.join(out, "error.md.tmp"), "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(os.path.join(out, "error.md.tmp"), os.path.join(out, "error.md"))
    return png_path


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--illum", default="build/illum")
    ap.add_argument("--out", default="build/bench")
    ap.add_argument("--sizes", default="4,8,16,32,64,128,256")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--frames", type=int, default=0)
    ap.add_argument("--replot", metavar="CSV", help="only redraw error.png and error.md from an error.csv")
    args = ap.parse_args()
    if args.replot:
        rows = read_csv(args.replot)
        os.makedirs(args.out, exist_ok=True)
        best_isa = max((r["isa"] for r in rows), key=lambda i: ALL_ISAS.index(i) if i in ALL_ISAS else -1)
        write_outputs(rows, args.out, best_isa, "Redrawn from %s." % args.replot)
        log("wrote %s and error.md from %s" % (os.path.join(args.out, "error.png"), args.replot))
        return
    sizes = [int(s) for s in args.sizes.split(",")]
    if args.quick:
        sizes = [s for s in sizes if s <= 64]
        args.frames = args.frames or 3
    illum = os.path.abspath(args.illum)
    os.makedirs(args.out, exist_ok=True)
    work = os.path.join(args.out, "error-images")
    os.makedirs(work, exist_ok=True)
    t_start = time.time()

    isas = isas_of_cpu(illum)
    best_isa = isas[-1]
    configs = []
    for S in sizes:
        for mode in MODES:
            for prec in PRECISIONS:
                configs.append((S, mode, prec, best_isa))
            if mode != "flat":  # flat lights once per triangle: the ISA hardly shows
                for isa in isas[:-1]:
                    configs.append((S, mode, "half", isa))
    log("%d configurations, ISAs %s; timing first" % (len(configs), ",".join(isas)))

    benches = {}
    with open(os.path.join(args.out, "error.jsonl.tmp"), "w") as jf:
        for n, c in enumerate(configs):
            b = bench(illum, *c, args)
            benches[c] = b
            jf.write(json.dumps({"S": c[0], "mode": c[1], "precision": c[2], "isa": c[3], "bench": b}) + "\n")
            log("[%d/%d] spheres-%d %s %s %s: %.1f ms" % (n + 1, len(configs), c[0], c[1], c[2], c[3],
                                                          b["median_ms"]))
    os.replace(os.path.join(args.out, "error.jsonl.tmp"), os.path.join(args.out, "error.jsonl"))
    t_bench = time.time() - t_start

    log("images and comparisons")
    analytic = os.path.join(work, "analytic.exr")
    run([illum, "render", "spheres-4", "--analytic", "--float", "--size", "%dx%d" % (WIDTH, HEIGHT),
         "--out", analytic])
    rows = []
    for S in sizes:
        refs = {}
        for mode in MODES:
            refs[mode] = os.path.join(work, "ref-%d-%s.exr" % (S, mode))
            render(illum, S, refs[mode], ["--mode", mode, "--reference"])
        ref_vs_analytic = compare(illum, analytic, refs["phong"])

        def job(item):
            n, (_, mode, prec, isa) = item
            img = os.path.join(work, "img-%d.exr" % n)
            render(illum, S, img, ["--mode", mode, "--precision", prec, "--isa", isa])
            ea = compare(illum, analytic, img)
            er = compare(illum, refs["phong"], img)
            em = compare(illum, refs[mode], img)
            os.remove(img)
            b = benches[(S, mode, prec, isa)]
            return {
                "S": S, "triangles": b["triangles"], "mode": mode, "precision": prec, "isa": isa,
                "median_ms": b["median_ms"], "min_ms": b["min_ms"], "max_ms": b["max_ms"],
                "frames": b["frames"], "kernel": b["kernel"],
                "max_analytic": ea["max"], "rms_analytic": ea["rms"], "psnr_analytic": ea["psnr"],
                "max_both_analytic": ea["max_both"], "rms_both_analytic": ea["rms_both"],
                "mismatch_analytic": ea["coverage_mismatch"],
                "max_refpath": er["max"], "rms_refpath": er["rms"], "psnr_refpath": er["psnr"],
                "mismatch_refpath": er["coverage_mismatch"],
                "max_samemode": em["max"], "rms_samemode": em["rms"],
                "refpath_vs_analytic_rms": ref_vs_analytic["rms"],
            }

        # the timings are done: images and comparisons two at a time (2 cores)
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            rows += list(pool.map(job, enumerate(c for c in configs if c[0] == S)))
        for p in refs.values():
            os.remove(p)
        log("spheres-%d done" % S)
    os.remove(analytic)
    shutil.rmtree(work, ignore_errors=True)

    csv_path = os.path.join(args.out, "error.csv")
    with open(csv_path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    os.replace(csv_path + ".tmp", csv_path)
    header = ("Measured by `make bench-error` (%s) on %s, %s, %d threads, %dx%d; bench %.0f s, total %.0f s."
              % (" ".join(sys.argv[1:]) or "defaults", platform.node() or "this machine",
                 platform.processor() or platform.machine(), THREADS, WIDTH, HEIGHT, t_bench,
                 time.time() - t_start))
    png_path = write_outputs(rows, args.out, best_isa, header)
    log("wrote %s, %s, error.md, error.jsonl in %.0f s" % (csv_path, png_path, time.time() - t_start))


if __name__ == "__main__":
    main()
