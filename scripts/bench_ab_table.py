#!/usr/bin/env python3
"""Medians and ratios of a scripts/bench_ab.sh run.

    python3 scripts/bench_ab_table.py RAW [VARIANTS] [REFERENCE]

For each benchmark: the median over rounds of divan's per-round median, for each variant
(default old,new,oldbase,newbase; missing ones are left out), then each variant's ratio
to REFERENCE (default old) and newbase/oldbase. Markdown on standard output.
"""
import collections
import re
import statistics
import sys

UNIT_NS = {"ps": 1e-3, "ns": 1.0, "µs": 1e3, "us": 1e3, "ms": 1e6, "s": 1e9}


def read(path):
    data = collections.defaultdict(list)  # (variant, bench, name) -> [median ns]
    variant = bench = None
    groups = []
    for line in open(path, encoding="utf-8"):
        m = re.match(r"### variant=(\S+) bench=(\S+) round=(\d+)", line)
        if m:
            variant, bench, groups = m.group(1), m.group(2), []
            continue
        m = re.match(r"^([│ ]*)[├╰]─ (\S+)\s*(.*)$", line)
        if not m:
            continue
        depth = len(m.group(1)) // 3
        name, rest = m.group(2), m.group(3)
        groups = groups[:depth]
        cols = [c.strip() for c in rest.split("│")]
        if len(cols) < 4 or not cols[0]:
            groups.append(name)  # a group heading
            continue
        value = re.match(r"([\d.]+)\s*(\S+)", cols[2])  # fastest │ slowest │ median │ mean
        data[(variant, bench, "::".join(groups + [name]))].append(float(value.group(1)) * UNIT_NS[value.group(2)])
    return data


def fmt(ns):
    if ns >= 1e6:
        return f"{ns / 1e6:.2f} ms"
    if ns >= 1e3:
        return f"{ns / 1e3:.1f} µs"
    return f"{ns:.1f} ns"


def main():
    data = read(sys.argv[1])
    present = {v for (v, _, _) in data}
    variants = [v for v in (sys.argv[2] if len(sys.argv) > 2 else "old,new,oldbase,newbase").split(",") if v in present]
    ref = sys.argv[3] if len(sys.argv) > 3 else "old"
    ratios = [v for v in variants if v != ref]
    extra = "oldbase" in variants and "newbase" in variants
    head = ["bench", "name", *variants, *[f"{v}/{ref}" for v in ratios]] + (["newbase/oldbase"] if extra else []) + ["rounds"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for bench, name in sorted({(b, n) for (_, b, n) in data}):
        med = {v: statistics.median(data[(v, bench, name)]) for v in variants if data.get((v, bench, name))}
        row = [bench, name] + [fmt(med[v]) if v in med else "–" for v in variants]
        row += [f"{med[v] / med[ref]:.2f}" if v in med and ref in med else "–" for v in ratios]
        if extra:
            row.append(f"{med['newbase'] / med['oldbase']:.2f}" if "newbase" in med and "oldbase" in med else "–")
        row.append(str(min(len(data.get((v, bench, name), [])) for v in variants)))
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
