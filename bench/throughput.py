#!/usr/bin/env python3
"""Throughput benchmarks of illum (BENCH.md), alone or side by side with the
llvmpipe peer. Standard library only.

  bench/throughput.py report [--quick]   the throughput report: every scene x
                                         mode x specular model x 1 and 2 threads
  bench/throughput.py peer [--quick]     illum and glpeer in turn, A B A B, the
                                         median of the pairs' ratios per row

Both write JSON lines and a Markdown table under build/bench/ and print the
table. One-thread rows of every renderer run pinned with `taskset -c 0`.
Progress goes to stderr.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.path.join(ROOT, "build")
OUT = os.path.join(BUILD, "bench")
ILLUM = os.path.join(BUILD, "illum")
PEER_SRC = os.path.join(ROOT, "..", "shared", "peers", "gl")
PEER = os.path.join(BUILD, "peer", "glpeer")

SCENES = ["spheres-16", "spheres-64", "spheres-256", "overdraw-8", "overdraw-1"]
MODES = ["flat", "gouraud", "phong"]
SPECS = ["phong", "blinn"]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run(cmd, env=None, pin=False):
    """Runs cmd; returns (stdout, peak RSS in MiB of that process)."""
    if pin and shutil.which("taskset"):
        cmd = ["taskset", "-c", "0"] + cmd
    full_env = dict(os.environ)
    full_env.update(env or {})
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        p = subprocess.Popen(cmd, stdout=out, stderr=err, env=full_env)
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        text, errtext = out.read().decode(), err.read().decode()
    if p.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(cmd), p.returncode, errtext[-400:]))
    return text, ru.ru_maxrss / 1024.0


def illum_row(scene, mode, spec, threads, frames, warmup, size):
    cmd = [ILLUM, "bench", scene, "--mode", mode, "--spec", spec, "--threads", str(threads),
           "--frames", str(frames), "--warmup", str(warmup), "--size", size]
    out, _ = run(cmd, pin=threads == 1)
    row = json.loads(out.strip().splitlines()[-1])
    row["pinned"] = threads == 1
    return row


def peer_row(gltf, mode, spec, threads, frames, warmup, size):
    w, h = size.split("x")
    cmd = [PEER, gltf, "--mode", mode, "--spec", spec, "--width", w, "--height", h,
           "--frames", str(frames), "--warmup", str(warmup)]
    env = {"GALLIUM_DRIVER": "llvmpipe", "LP_NUM_THREADS": str(threads)}
    out, rss = run(cmd, env=env, pin=threads == 1)
    row = json.loads(out.strip().splitlines()[-1])
    row["threads"] = threads
    row["peak_rss_mb"] = rss
    return row


def machine():
    cpu = "?"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    flags = ""
    try:
        flags = subprocess.run(["make", "-s", "-C", ROOT, "print-cflags"], capture_output=True,
                               text=True).stdout.strip()
    except OSError:
        pass
    return {"cpu": cpu, "cpus": os.cpu_count(), "cflags": flags,
            "date": time.strftime("%Y-%m-%d %H:%M")}


def write(name, rows, table):
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, name + ".jsonl"), "w") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    with open(os.path.join(OUT, name + ".md"), "w") as f:
        f.write(table)
    print(table)
    log("wrote %s/%s.jsonl and .md" % (OUT, name))


def report(args):
    scenes = ["spheres-16", "spheres-64", "overdraw-8", "overdraw-1"] if args.quick else SCENES
    specs = ["phong"] if args.quick else SPECS
    frames, warmup = (5, 1) if args.quick else (10, 2)
    rows = []
    combos = [(s, m, p, t) for s in scenes for m in MODES for p in specs for t in (1, 2)]
    for k, (s, m, p, t) in enumerate(combos):
        log("[%d/%d] %s %s %s %d thread(s)" % (k + 1, len(combos), s, m, p, t))
        rows.append(illum_row(s, m, p, t, frames, warmup, args.size))
    info = machine()
    lines = ["# illum throughput (%s x %d, %d frames after %d warm-up, medians)" %
             (args.size, 1, frames, warmup), "",
             "Machine: %s, %s CPUs; %s; %s" % (info["cpu"], info["cpus"], info["cflags"], info["date"]),
             "", "| scene | mode | spec | threads | median ms | min-max ms | transform | setup | raster"
             " | resolve | shade | Mtri/s | Mfrag/s | triangles | front | fragments | shaded | peak MiB | isa |",
             "|---|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        st = r["stage_ms"]
        lines.append("| %s | %s | %s | %d | %.1f | %.1f-%.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f "
                     "| %d | %d | %d | %d | %.0f | %s |" %
                     (r["scene"], r["mode"], r["spec"], r["threads"], r["median_ms"], r["min_ms"], r["max_ms"],
                      st["transform"], st["setup"], st["raster"], st["resolve"], st["shade"], r["mtri_per_s"],
                      r["mfrag_per_s"], r["triangles"], r["triangles_front"], r["fragments"],
                      r["pixels_shaded"], r["peak_rss_mb"], r["isa"]))
    for r in rows:
        r["machine"] = info
    write("throughput", rows, "\n".join(lines) + "\n")


def build_peer():
    if os.path.exists(PEER):
        return True
    log("building the llvmpipe peer into build/peer")
    try:
        subprocess.run(["make", "-s", "-C", PEER_SRC, "O=" + os.path.join(BUILD, "peer")], check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        log("the peer cannot be built (%s): see ../shared/peers/README.md for its packages" % e)
        return False
    return os.path.exists(PEER)


def peer(args):
    if not os.path.isdir(PEER_SRC):
        log("no peer: %s is absent" % PEER_SRC)
        return 1
    if not build_peer():
        return 1
    scenes = ["spheres-16", "spheres-64", "overdraw-8"] if args.quick else ["spheres-16", "spheres-64", "spheres-256", "overdraw-8", "overdraw-1"]
    frames, warmup = (5, 2) if args.quick else (10, 2)
    gdir = os.path.join(OUT, "scenes")
    os.makedirs(gdir, exist_ok=True)
    for s in scenes:
        path = os.path.join(gdir, s + ".gltf")
        if not os.path.exists(path):
            run([ILLUM, "gen", s, path])
    rows = []
    combos = [(s, m, t) for s in scenes for m in MODES for t in (1, 2)]
    for k, (s, m, t) in enumerate(combos):
        gltf = os.path.join(gdir, s + ".gltf")
        pairs = []
        for rep in range(args.repeats):
            log("[%d/%d] %s %s %d thread(s), pair %d" % (k + 1, len(combos), s, m, t, rep + 1))
            a = illum_row(gltf, m, "phong", t, frames, warmup, args.size)
            b = peer_row(gltf, m, "phong", t, frames, warmup, args.size)
            pairs.append((a, b))
        ratios = [b["median_ms"] / a["median_ms"] for a, b in pairs]
        rows.append({"scene": s, "mode": m, "spec": "phong", "threads": t,
                     "illum_ms": statistics.median(a["median_ms"] for a, _ in pairs),
                     "peer_ms": statistics.median(b["median_ms"] for _, b in pairs),
                     "ratio": statistics.median(ratios), "ratios": ratios,
                     "illum_fragments": pairs[0][0]["fragments"], "peer_fragments": pairs[0][1].get("fragments"),
                     "illum_peak_mb": max(a["peak_rss_mb"] for a, _ in pairs),
                     "peer_peak_mb": max((b["peak_rss_mb"] or 0) for _, b in pairs),
                     "illum": [a for a, _ in pairs], "peer": [b for _, b in pairs]})
    info = machine()
    lines = ["# illum against llvmpipe (%s, phong specular, %d pairs A B per row, %d frames after %d warm-up)" %
             (args.size, args.repeats, frames, warmup), "",
             "Machine: %s, %s CPUs; %s; %s. Ratio = llvmpipe ms / illum ms, the median of the pairs' ratios; "
             "one-thread rows pinned with taskset -c 0; LP_NUM_THREADS = illum's threads." %
             (info["cpu"], info["cpus"], info["cflags"], info["date"]), "",
             "| scene | mode | threads | illum ms | llvmpipe ms | ratio | ratios | fragments illum / llvmpipe | peak MiB illum / llvmpipe |",
             "|---|---|---:|---:|---:|---:|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %d | %.1f | %.1f | **%.2f** | %s | %d / %s | %.0f / %.0f |" %
                     (r["scene"], r["mode"], r["threads"], r["illum_ms"], r["peer_ms"], r["ratio"],
                      " ".join("%.2f" % x for x in r["ratios"]), r["illum_fragments"], r["peer_fragments"],
                      r["illum_peak_mb"], r["peer_peak_mb"]))
    write("peer", rows, "\n".join(lines) + "\n")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["report", "peer"])
    ap.add_argument("--quick", action="store_true", help="fewer scenes and frames")
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--repeats", type=int, default=3, help="A B pairs per row (peer)")
    args = ap.parse_args()
    if not os.path.exists(ILLUM):
        log("build/illum is missing: run make first")
        return 1
    return report(args) or 0 if args.what == "report" else peer(args)


if __name__ == "__main__":
    sys.exit(main())
