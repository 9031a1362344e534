#!/usr/bin/env python3
"""What a program links of an archive: text + data by object, from a GNU ld map.

    map_size.py PROGRAM.map ARCHIVE-NAME LIMIT-BYTES [PROGRAM-LTO.map]

Sums the sizes of the input sections the linker kept (after --gc-sections)
from members of ARCHIVE-NAME (e.g. libillum-core.a), except .bss and debug
sections, and prints the total, each object's part and its largest
sections. With PROGRAM-LTO.map, the map of the same program linked with
-flto (its own objects compiled without, so that the LTO partitions,
*.ltrans.o, hold the archive's code alone): their total too, which is then
the figure LIMIT-BYTES applies to (the by-object table stays the plain
link's: LTO's partitions do not say which object a function came from).
Exits with status 1 when the figure is over LIMIT-BYTES (0: no limit).
"""
import collections
import re
import sys

SKIP = re.compile(r"\.(bss|debug|comment|ARM\.attributes|noinit)")


def kept_sections(path):
    """(section, size, file) of every input section the map lists as kept."""
    lines = open(path).read().split("\n")
    start = next(i for i, l in enumerate(lines) if l.startswith("Linker script and memory map"))
    pending = None  # a section name on a line of its own (the rest on the next line)
    for line in lines[start:]:
        m = re.match(r"^ (\.\S+)\s*$", line)
        if m:
            pending = m.group(1)
            continue
        m = re.match(r"^ (\.\S+)?\s+0x[0-9a-f]+\s+0x([0-9a-f]+)\s+(\S+)$", line)
        name = (m.group(1) or pending) if m else None
        pending = None
        if m and name and not SKIP.match(name):
            yield name, int(m.group(2), 16), m.group(3)


def kib(b):
    return f"{b / 1024:.1f} KiB"


def main():
    path, archive, limit = sys.argv[1], sys.argv[2], int(sys.argv[3])
    lto = sys.argv[4] if len(sys.argv) > 4 else None
    sizes = collections.Counter()
    sections = collections.Counter()
    for name, size, src in kept_sections(path):
        if f"{archive}(" not in src:
            continue
        obj = src.split("(")[1].rstrip(")")
        sizes[obj] += size
        sections[f"{obj}:{name.split('.', 2)[-1]}"] += size
    total = sum(sizes.values())
    figure = total
    if lto:
        figure = sum(size for _, size, src in kept_sections(lto) if src.endswith(".ltrans.o"))
    kernel = sum(v for k, v in sizes.items() if k.startswith("light_scalar"))
    target = f", target {kib(limit)}: {'met' if figure <= limit else 'NOT met'}" if limit else ""
    if lto:
        print(f"  linked into tests/cortexm/size.c (-Os, --gc-sections, -flto): {figure} bytes "
              f"({kib(figure)}){target}")
        print(f"  without -flto {total} bytes ({kib(total)}), by object:")
    else:
        print(f"  linked into tests/cortexm/size.c (-Os, --gc-sections): {total} bytes "
              f"({kib(total)}){target}")
    print(f"    of which the scalar kernel {kernel} bytes ({kib(kernel)}), the rest "
          f"{total - kernel} bytes ({kib(total - kernel)})")
    row = [f"{k} {kib(v)}" for k, v in sizes.most_common()]
    for i in range(0, len(row), 4):
        print("    " + "; ".join(row[i:i + 4]))
    print("    largest functions and tables: " + "; ".join(
        f"{k} {v}" for k, v in sections.most_common(12)))
    return 1 if limit and figure > limit else 0


if __name__ == "__main__":
    sys.exit(main())
