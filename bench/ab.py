#!/usr/bin/env python3
"""One build of illum against another, A B A B on one core: the README's
before/after tables. Standard library only.

  bench/ab.py --base REV [--rounds 3] [--frames 7] SCENE:MODE ...

REV is built in a git worktree under build/ab/ (once; reused while REV names
the same commit); the new build is this checkout's build/illum. Each round
runs `illum bench SCENE --mode MODE --threads 1 --frames N --no-textures`
with each build in turn, pinned with `taskset -c 1`; a row gives the
minimum over the rounds of each build's median frame and their ratio. A
SCENE is a BENCH.md name or the name of a real model of ../shared/scenes/ext
(ILLUM_EXT_SCENES to look elsewhere). Prints a Markdown table.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys

from throughput import EXT, ILLUM, ROOT, log, run


def build_base(rev):
    """The illum binary of revision rev, built in its own worktree."""
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--verify", rev + "^{commit}"],
                            capture_output=True, text=True, check=True).stdout.strip()
    tree = os.path.join(ROOT, "build", "ab", commit[:12])
    if not os.path.isdir(tree):
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", tree, commit], check=True,
                       stdout=subprocess.DEVNULL)
    log("building %s in %s" % (commit[:12], os.path.relpath(tree, ROOT)))
    subprocess.run(["make", "-s", "-C", tree, "build/illum"], check=True, stdout=subprocess.DEVNULL)
    return os.path.join(tree, "build", "illum"), commit[:7]


def scene_path(name):
    """A BENCH.md name as it is, a real model's name as its file."""
    index = os.path.join(EXT, "index.json")
    if os.path.exists(index):
        for m in json.load(open(index)):
            if m["name"] == name:
                return os.path.join(EXT, m["file"])
    return name


def median_ms(illum, scene, mode, frames):
    cmd = [illum, "bench", scene, "--mode", mode, "--threads", "1", "--frames", str(frames), "--no-textures"]
    if shutil.which("taskset"):
        cmd = ["taskset", "-c", "1"] + cmd
    out, _ = run(cmd)
    return json.loads(out.strip().splitlines()[-1])["median_ms"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="the revision to compare with (built under build/ab/)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=7)
    ap.add_argument("rows", nargs="+", metavar="SCENE:MODE")
    args = ap.parse_args()
    if not os.path.exists(ILLUM):
        log("build/illum is missing: run make first")
        return 1
    base, base_name = build_base(args.base)
    lines = ["| scene | mode | %s ms | this build ms | ratio |" % base_name, "|---|---|---:|---:|---:|"]
    for row in args.rows:
        scene, mode = row.split(":")
        path = scene_path(scene)
        a, b = [], []
        for k in range(args.rounds):
            log("%s %s, round %d" % (scene, mode, k + 1))
            a.append(median_ms(base, path, mode, args.frames))
            b.append(median_ms(ILLUM, path, mode, args.frames))
        lines.append("| %s | %s | %.2f | %.2f | %.2f× |" % (scene, mode, min(a), min(b), min(a) / min(b)))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
