#!/usr/bin/env python3
"""The image error of each accuracy class on the built-in board (README,
"Accuracy classes"): spheres-64 at 960 x 540, float EXR, rendered through
the reference path and in each class (Phong mode, the best ISA of the CPU
or ILLUM_ISA), compared with `illum compare --json` over the covered pixels.
make accuracy-board: the Markdown table on stdout and in OUT/accuracy-board.md.

    python3 bench/accuracy_board.py --illum build/illum --out build
"""
import argparse
import json
import os
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--illum", default="build/illum")
    ap.add_argument("--out", default="build")
    ap.add_argument("--size", default="960x540")
    a = ap.parse_args()
    work = os.path.join(a.out, "accuracy-board")
    os.makedirs(work, exist_ok=True)
    base = [a.illum, "render", "spheres-64", "--size", a.size, "--float"]
    ref = os.path.join(work, "ref.exr")
    subprocess.run(base + ["--reference", "--out", ref], check=True, stdout=subprocess.DEVNULL)
    isa = None
    rows = []
    for cls in ("exact", "half", "fast"):
        img = os.path.join(work, cls + ".exr")
        r = subprocess.run(base + ["--precision", cls, "--out", img, "-v"], check=True,
                           capture_output=True, text=True)
        for line in (r.stdout + r.stderr).splitlines():  # "kernel: … (isa avx512)" of -v
            if isa is None and "(isa " in line:
                isa = line.split("(isa ", 1)[1].split(")")[0]
        c = subprocess.run([a.illum, "compare", img, ref, "--json"], capture_output=True, text=True)
        if c.returncode not in (0, 1):
            sys.exit(c.stderr)
        j = json.loads(c.stdout)
        psnr = "inf" if j["psnr"] is None else "%.1f" % j["psnr"]
        rows.append("| %s | %.1e | %.1e | %s |" % (cls, j["max"], j["rms"], psnr))
    text = "\n".join(["| class | max abs error | RMS | PSNR (dB) |", "|---|---:|---:|---:|"] + rows)
    text += "\n\nspheres-64, %s, float EXR, against `--reference`; ISA %s (make accuracy-board)\n" % (
        a.size, isa or "?")
    with open(os.path.join(a.out, "accuracy-board.md"), "w") as f:
        f.write(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
