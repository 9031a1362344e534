#!/usr/bin/env python3
"""What a program links of an archive: text + data by object, from a GNU ld map.

    map_size.py PROGRAM.map ARCHIVE-NAME LIMIT-BYTES

Sums the sizes of the input sections the linker kept (after --gc-sections)
from members of ARCHIVE-NAME (e.g. libillum-core.a), except .bss and debug
sections, and prints the total, each object's part and its largest
sections. Exits with status 1 when the total is over LIMIT-BYTES (0: no
limit).
"""
import collections
import re
import sys


def main():
    path, archive, limit = sys.argv[1], sys.argv[2], int(sys.argv[3])
    lines = open(path).read().split("\n")
    start = next(i for i, l in enumerate(lines) if l.startswith("Linker script and memory map"))
    sizes = collections.Counter()
    sections = collections.Counter()
    pending = None  # a section name on a line of its own (the rest on the next line)
    for line in lines[start:]:
        m = re.match(r"^ (\.\S+)\s*$", line)
        if m:
            pending = m.group(1)
            continue
        m = re.match(r"^ (\.\S+)?\s+0x[0-9a-f]+\s+0x([0-9a-f]+)\s+(\S+)$", line)
        name = (m.group(1) or pending) if m else None
        pending = None
        if not m or not name or f"{archive}(" not in m.group(3):
            continue
        if re.match(r"\.(bss|debug|comment|ARM\.attributes|noinit)", name):
            continue
        obj = m.group(3).split("(")[1].rstrip(")")
        sizes[obj] += int(m.group(2), 16)
        sections[f"{obj}:{name.split('.', 2)[-1]}"] += int(m.group(2), 16)
    total = sum(sizes.values())
    kernel = sum(v for k, v in sizes.items() if k.startswith("light_scalar"))
    kib = lambda b: f"{b / 1024:.1f} KiB"
    target = f", target {kib(limit)}: {'met' if total <= limit else 'NOT met'}" if limit else ""
    print(f"  linked into tests/cortexm/size.c (-Os, --gc-sections): {total} bytes "
          f"({kib(total)}){target}")
    print(f"    of which the scalar kernel {kernel} bytes ({kib(kernel)}), the rest "
          f"{total - kernel} bytes ({kib(total - kernel)})")
    row = [f"{k} {kib(v)}" for k, v in sizes.most_common()]
    for i in range(0, len(row), 4):
        print("    " + "; ".join(row[i:i + 4]))
    print("    largest functions and tables: " + "; ".join(
        f"{k} {v}" for k, v in sections.most_common(12)))
    return 1 if limit and total > limit else 0

if __name__ == "__main__":
    sys.exit(main())
