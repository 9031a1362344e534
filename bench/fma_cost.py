#!/usr/bin/env python3
"""What FMA is worth to the lighting kernel (issue 19): bench/kernel built as
is and with -DLIGHT_UNFUSED (vf_fmadd as a multiply and an add on AVX2 and
AVX-512), run in turn PAIRS times, and per (ISA, class, lights) the median of
the pair ratios unfused / fused. Run by `make bench-fma`; a Markdown table on
stdout."""
import json
import statistics
import subprocess
import sys
import tempfile


def run(binary, rounds):
    with tempfile.NamedTemporaryFile(suffix=".json") as f:
        subprocess.run([binary, "--rounds", str(rounds), "--json", f.name], check=True,
                       stdout=subprocess.DEVNULL)
        return {(r["isa"], r["precision"], r["lights"]): r["ns_per_pixel"]
                for r in json.load(open(f.name))}


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: fma_cost.py FUSED_KERNEL UNFUSED_KERNEL [PAIRS]")
    fused, unfused = sys.argv[1], sys.argv[2]
    pairs = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    ratios, ns = {}, {}
    for _ in range(pairs):
        a, b = run(fused, 5), run(unfused, 5)
        for key in a:
            if key[0] not in ("avx2", "avx512") or key not in b:
                continue
            ratios.setdefault(key, []).append(b[key] / a[key])
            ns.setdefault(key, ([], []))
            ns[key][0].append(a[key])
            ns[key][1].append(b[key])
    if not ratios:
        sys.exit("no AVX2 or AVX-512 kernel on this CPU")
    print(f"lighting kernel, FMA against multiply + add: {pairs} pairs, medians "
          "(make bench-fma)\n")
    print("| ISA | class | lights | fused ns/pixel | unfused ns/pixel | unfused / fused |")
    print("|---|---|---:|---:|---:|---:|")
    for key in sorted(ratios, key=lambda k: (k[0], ["exact", "half", "fast"].index(k[1]), k[2])):
        f, u = ns[key]
        print(f"| {key[0]} | {key[1]} | {key[2]} | {statistics.median(f):.2f} | "
              f"{statistics.median(u):.2f} | {statistics.median(ratios[key]):.2f} |")


if __name__ == "__main__":
    main()
