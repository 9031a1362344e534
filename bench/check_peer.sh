#!/bin/sh
# The independent check of issue 6 (`make check-peer`): the Phong image of
# spheres-64 by illum against the llvmpipe peer's image of the same
# generated file, both float32 EXR, 1920x1080, Phong specular, EV 0.
#
#   sh bench/check_peer.sh ILLUM GLPEER OUTDIR
#
# Writes OUTDIR/{spheres-64.gltf,.bin, peer.exr, illum.exr, analytic.exr,
# reference.exr}, OUTDIR/peer-vs-illum.{json,png} (the 20 worst pixels and
# the count above 2^-8 in the JSON) and the analytic comparisons, and prints
# a summary. Exit status: non-zero when a step fails (not for differences:
# they are reported, and explained in README.md, "Run time against error").
set -eu
ILLUM=$1
GLPEER=$2
OUT=$3
mkdir -p "$OUT"
T=0.00390625 # 2^-8

"$ILLUM" gen spheres-64 "$OUT/spheres-64.gltf"
GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=2 "$GLPEER" "$OUT/spheres-64.gltf" --mode phong --spec phong \
    --width 1920 --height 1080 --frames 1 --warmup 0 --float --out "$OUT/peer.exr" >"$OUT/peer-run.json"
"$ILLUM" render "$OUT/spheres-64.gltf" --mode phong --spec phong --float --threads 2 --out "$OUT/illum.exr"
"$ILLUM" render spheres-64 --analytic --float --out "$OUT/analytic.exr"
"$ILLUM" render "$OUT/spheres-64.gltf" --reference --float --threads 2 --out "$OUT/reference.exr"

# compare exits 1 above the tolerance: that is a finding here, not a failure
cmp_json() { # A B NAME [heatmap]
    st=0
    if [ $# -gt 3 ]; then
        "$ILLUM" compare "$1" "$2" --json --tolerance $T --list 20 --heatmap "$4" >"$OUT/$3.json" || st=$?
    else
        "$ILLUM" compare "$1" "$2" --json --tolerance $T >"$OUT/$3.json" || st=$?
    fi
    [ $st -le 1 ] || { echo "check-peer: illum compare $1 $2 failed" >&2; exit 1; }
}
cmp_json "$OUT/peer.exr" "$OUT/illum.exr" peer-vs-illum "$OUT/peer-vs-illum.png"
cmp_json "$OUT/reference.exr" "$OUT/illum.exr" reference-vs-illum
cmp_json "$OUT/reference.exr" "$OUT/peer.exr" reference-vs-peer
cmp_json "$OUT/analytic.exr" "$OUT/illum.exr" analytic-vs-illum
cmp_json "$OUT/analytic.exr" "$OUT/peer.exr" analytic-vs-peer

python3 - "$OUT" <<'EOF'
import json, os, sys
out = sys.argv[1]
print("check-peer: spheres-64, Phong, 1920x1080, float32 (A = first image, B = second)")
print("  %-20s %10s %10s %10s %9s %9s %s" % ("A vs B", "max", "rms", "max both", "mismatch", "> 2^-8", "(of which mismatch)"))
for name in ["peer-vs-illum", "reference-vs-illum", "reference-vs-peer", "analytic-vs-illum", "analytic-vs-peer"]:
    j = json.load(open(os.path.join(out, name + ".json")))
    print("  %-20s %10.4g %10.4g %10.4g %9d %9d %d" % (name, j["max"], j["rms"], j["max_both"],
          j["coverage_mismatch"], j["over_tolerance"], j["over_tolerance_mismatch"]))
j = json.load(open(os.path.join(out, "peer-vs-illum.json")))
print("  peer vs illum, the pixels above 2^-8:")
for p in j["worst"]:
    if p["error"] > 2 ** -8:
        print("    (%d, %d) error %.4g  peer %s  illum %s" % (p["x"], p["y"], p["error"],
              ["%.6g" % v for v in p["a"]], ["%.6g" % v for v in p["b"]]))
print("  heatmap: %s" % os.path.join(out, "peer-vs-illum.png"))
EOF
