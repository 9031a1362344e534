#!/usr/bin/env python3
"""Throughput benchmarks of illum (BENCH.md), alone or side by side with the
llvmpipe peer. Standard library only.

  bench/throughput.py report [--quick]   the throughput report: every scene x
                                         mode x specular model x 1 and 2 threads
  bench/throughput.py peer [--quick]     illum and glpeer in turn, A B A B, the
                                         median of the pairs' ratios per row
  bench/throughput.py scaling [--quick]  two threads against one: each BENCH
                                         scene x mode, 1 and 2 threads in turn,
                                         A B A B; the median of the pairs'
                                         ratios and the ratio of the minima
  bench/throughput.py fit [--source peer] a, b, c of ms = a·triangles + b·covered
                                         pixels + c, least squares over the
                                         rows of the report (or of bench-peer),
                                         per mode and threads

Besides the BENCH.md scenes, both take an empty scene (the fixed cost of a
frame) and the real models of ../shared/scenes/ext (ILLUM_EXT_SCENES to
look elsewhere) that render a frame in under a second; a missing model
folder is said on stderr and in the table, never silently.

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
EXT = os.environ.get("ILLUM_EXT_SCENES", os.path.join(ROOT, "..", "shared", "scenes", "ext"))
MODEL_LIMIT_MS = 1000.0  # a model is benchmarked when one frame takes less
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


def illum_row(scene, mode, spec, threads, frames, warmup, size, textures=True):
    cmd = [ILLUM, "bench", scene, "--mode", mode, "--spec", spec, "--threads", str(threads),
           "--frames", str(frames), "--warmup", str(warmup), "--size", size]
    if not textures:
        cmd.append("--no-textures")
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


def empty_scene():
    """A glTF with no meshes: the fixed cost of a frame."""
    path = os.path.join(OUT, "scenes", "empty.gltf")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump({"asset": {"version": "2.0"}, "scenes": [{"nodes": []}], "scene": 0}, f)
    return path


def models():
    """(name, path) of the real models that render in under MODEL_LIMIT_MS,
    and a note on what was left out."""
    index = os.path.join(EXT, "index.json")
    if not os.path.exists(index):
        note = "real models: none (%s is absent)" % EXT
        log(note)
        return [], note
    found, slow = [], []
    for m in json.load(open(index)):
        path = os.path.join(EXT, m["file"])
        row = illum_row(path, "phong", "phong", 2, 1, 0, "1920x1080")
        if row["median_ms"] < MODEL_LIMIT_MS:
            found.append((m["name"], path))
        else:
            slow.append(m["name"])
    note = "real models from %s%s" % (os.path.relpath(EXT, ROOT),
                                       "; left out (over %.0f ms a frame): %s" % (MODEL_LIMIT_MS, ", ".join(slow))
                                       if slow else "")
    log(note)
    return found, note


def all_scenes(generated):
    """(name, path or generated name) of every scene a report runs, and a note."""
    found, note = models()
    return [(s, s) for s in generated] + [("empty", empty_scene())] + found, note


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
    named, note = all_scenes(scenes)
    combos = [(n, s, m, p, t) for n, s in named for m in MODES for p in specs for t in (1, 2)]
    for k, (n, s, m, p, t) in enumerate(combos):
        log("[%d/%d] %s %s %s %d thread(s)" % (k + 1, len(combos), n, m, p, t))
        row = illum_row(s, m, p, t, frames, warmup, args.size)
        row["scene"] = n
        rows.append(row)
    info = machine()
    lines = ["# illum throughput (%s x %d, %d frames after %d warm-up, medians)" %
             (args.size, 1, frames, warmup), "",
             "Machine: %s, %s CPUs; %s; %s. Scenes: BENCH.md, an empty one, %s." %
             (info["cpu"], info["cpus"], info["cflags"], info["date"], note),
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
    named, note = all_scenes([])
    named = [(s, os.path.join(gdir, s + ".gltf")) for s in scenes] + named
    combos = [(s, g, m, t) for s, g in named for m in MODES for t in (1, 2)]
    for k, (s, gltf, m, t) in enumerate(combos):
        pairs = []
        for rep in range(args.repeats):
            log("[%d/%d] %s %s %d thread(s), pair %d" % (k + 1, len(combos), s, m, t, rep + 1))
            # the peer draws no texture (glpeer: no_images): illum neither, here
            a = illum_row(gltf, m, "phong", t, frames, warmup, args.size, textures=False)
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
             "one-thread rows pinned with taskset -c 0; LP_NUM_THREADS = illum's threads. Scenes: BENCH.md, "
             "an empty one, %s; both untextured (illum bench --no-textures: the peer draws no texture)." %
             (info["cpu"], info["cpus"], info["cflags"], info["date"], note), "",
             "| scene | mode | threads | illum ms | llvmpipe ms | ratio | ratios | fragments illum / llvmpipe | peak MiB illum / llvmpipe |",
             "|---|---|---:|---:|---:|---:|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %d | %.1f | %.1f | **%.2f** | %s | %d / %s | %.0f / %.0f |" %
                     (r["scene"], r["mode"], r["threads"], r["illum_ms"], r["peer_ms"], r["ratio"],
                      " ".join("%.2f" % x for x in r["ratios"]), r["illum_fragments"], r["peer_fragments"],
                      r["illum_peak_mb"], r["peer_peak_mb"]))
    write("peer", rows, "\n".join(lines) + "\n")
    return 0


def scaling(args):
    """1-thread ms / 2-thread ms of every BENCH scene and mode (Phong
    specular), the two runs of a pair one after the other, as make bench
    runs them (one thread pinned with taskset -c 0). Two figures a row: the
    median of the pairs' ratios of median frames, and the ratio of the
    fastest frames of all pairs. Another tenant of a shared host only ever
    adds time to a frame, and not to every frame alike: the minima are the
    frames it left alone, so the two figures apart say the host was busy."""
    scenes = ["spheres-16", "spheres-64", "overdraw-8"] if args.quick else SCENES
    frames, warmup = (5, 1) if args.quick else (10, 2)
    rows = []
    combos = [(s, m) for s in scenes for m in MODES]
    for k, (s, m) in enumerate(combos):
        pairs = []
        for rep in range(args.repeats):
            log("[%d/%d] %s %s, pair %d" % (k + 1, len(combos), s, m, rep + 1))
            pairs.append(tuple(illum_row(s, m, "phong", t, frames, warmup, args.size) for t in (1, 2)))
        ratios = [a["median_ms"] / b["median_ms"] for a, b in pairs]
        min1 = min(a["min_ms"] for a, _ in pairs)
        min2 = min(b["min_ms"] for _, b in pairs)
        rows.append({"scene": s, "mode": m, "spec": "phong",
                     "ms_1": statistics.median(a["median_ms"] for a, _ in pairs),
                     "ms_2": statistics.median(b["median_ms"] for _, b in pairs),
                     "ratio": statistics.median(ratios), "ratios": ratios,
                     "min_1": min1, "min_2": min2, "min_ratio": min1 / min2,
                     "one": [a for a, _ in pairs], "two": [b for _, b in pairs]})
    info = machine()
    lines = ["# illum on two threads against one (%s, phong specular, %d pairs a row, %d frames after %d "
             "warm-up)" % (args.size, args.repeats, frames, warmup), "",
             "Machine: %s, %s CPUs; %s; %s. Ratio = 1-thread ms / 2-thread ms: the median of the pairs' "
             "ratios of median frames, and the ratio of the fastest frames; one thread pinned with "
             "taskset -c 0." % (info["cpu"], info["cpus"], info["cflags"], info["date"]), "",
             "| scene | mode | 1 thread ms | 2 threads ms | ratio | ratios | fastest 1 / 2 ms | ratio of fastest |",
             "|---|---|---:|---:|---:|---|---|---:|"]
    for r in rows:
        lines.append("| %s | %s | %.1f | %.1f | **%.2f** | %s | %.1f / %.1f | **%.2f** |" %
                     (r["scene"], r["mode"], r["ms_1"], r["ms_2"], r["ratio"],
                      " ".join("%.2f" % x for x in r["ratios"]), r["min_1"], r["min_2"], r["min_ratio"]))
    goal = 1.85  # issue 14's
    lines += ["", "Rows at %.2fx or more: %d of %d by the median ratio, %d of %d by the fastest frames." %
              (goal, sum(r["ratio"] >= goal for r in rows), len(rows),
               sum(r["min_ratio"] >= goal for r in rows), len(rows))]
    write("scaling", rows, "\n".join(lines) + "\n")
    return 0


def solve3(m, v):
    """x with m x = v for a 3 x 3 m (Gaussian elimination, partial pivoting)."""
    a = [row[:] + [v[i]] for i, row in enumerate(m)]
    for c in range(3):
        p = max(range(c, 3), key=lambda r: abs(a[r][c]))
        a[c], a[p] = a[p], a[c]
        for r in range(3):
            if r != c and a[c][c] != 0:
                f = a[r][c] / a[c][c]
                a[r] = [x - f * y for x, y in zip(a[r], a[c])]
    return [a[i][3] / a[i][i] if a[i][i] else 0.0 for i in range(3)]


def fit(args):
    """ms ≈ a · triangles + b · covered pixels + c, per mode and thread count,
    over the rows of the last report (Phong specular). Least squares of the
    relative residuals (each row weighted by 1 / ms²): the rows span 0.01 to
    hundreds of ms and their noise is a fraction of their time, so that an
    unweighted fit would be the few slowest rows' alone and c their error."""
    name = "peer" if args.source == "peer" else "throughput"
    path = os.path.join(OUT, name + ".jsonl")
    if not os.path.exists(path):
        log("%s is missing: run make %s first" % (path, "bench-peer" if name == "peer" else "bench"))
        return 1
    rows = [json.loads(l) for l in open(path) if l.strip()]
    if name == "peer":  # illum's own runs of each row, their median
        rows = [dict(r["illum"][0], median_ms=r["illum_ms"], scene=r["scene"]) for r in rows]
    lines = ["# Frame time against the work (from %s)" % os.path.relpath(path, ROOT), "",
             "ms = a · triangles + b · covered pixels + c, least squares of the relative residuals (each "
             "row weighted by 1 / ms²) over every scene of the report (Phong specular); a in ns a "
             "triangle, b in ns a covered pixel, c in ms.", "",
             "| mode | threads | a ns/triangle | b ns/pixel | c ms | scenes | worst residual |",
             "|---|---:|---:|---:|---:|---:|---|"]
    for m in MODES:
        for t in (1, 2):
            pts = [(r["triangles"], r["pixels_covered"], r["median_ms"], r["scene"]) for r in rows
                   if r["mode"] == m and r["threads"] == t and r["spec"] == "phong"]
            if len(pts) < 3:
                continue
            xs = [(p[0], p[1], 1.0) for p in pts]
            w = [1.0 / max(p[2], 1e-3) ** 2 for p in pts]
            ata = [[sum(wk * x[i] * x[j] for wk, x in zip(w, xs)) for j in range(3)] for i in range(3)]
            atb = [sum(wk * x[i] * p[2] for wk, x, p in zip(w, xs, pts)) for i in range(3)]
            a, b, c = solve3(ata, atb)
            res = [(p[2] - (a * p[0] + b * p[1] + c), p[2], p[3]) for p in pts]
            worst = max(res, key=lambda r: abs(r[0]) / max(r[1], 1e-3))
            lines.append("| %s | %d | %.2f | %.2f | %.3f | %d | %+.0f %% (%+.1f ms, %s) |" %
                         (m, t, a * 1e6, b * 1e6, c, len(pts), 100 * worst[0] / max(worst[1], 1e-3),
                          worst[0], worst[2]))
    write("fit", [], "\n".join(lines) + "\n")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["report", "peer", "scaling", "fit"])
    ap.add_argument("--quick", action="store_true", help="fewer scenes and frames")
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--repeats", type=int, default=3, help="A B pairs per row (peer, scaling)")
    ap.add_argument("--source", choices=["report", "peer"], default="report",
                    help="fit: the rows of make bench (report) or of make bench-peer (peer)")
    args = ap.parse_args()
    if not os.path.exists(ILLUM):
        log("build/illum is missing: run make first")
        return 1
    return {"report": report, "peer": peer, "scaling": scaling, "fit": fit}[args.what](args) or 0


if __name__ == "__main__":
    sys.exit(main())
