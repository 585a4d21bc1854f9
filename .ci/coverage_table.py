"""The README's coverage table from ``coverage json`` output: statements and the share
covered per package of doorbench (each sub-package with its modules; the top-level modules
one by one), plus the files the README names and the total."""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

NAMED = ("doorbench/commands/eval.py", "doorbench/cli.py")


def main(path: str) -> None:
    files = json.loads(Path(path).read_text())["files"]
    groups: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    named: dict[str, list[int]] = {}
    total = [0, 0]
    for name, data in files.items():
        rel = name.replace("\\", "/").split("toolkit/", 1)[-1]
        parts = rel.split("/")
        key = "/".join(parts[:2]) + ("/" if len(parts) > 2 else "")
        s = data["summary"]
        counts = [s["num_statements"], s["covered_lines"]]
        for group in (groups[key], total):
            group[0] += counts[0]
            group[1] += counts[1]
        if rel in NAMED:
            named[rel] = counts
    print("| package or module | statements | covered |")
    print("| --- | ---: | ---: |")
    for key, (n, k) in sorted(groups.items()):
        print(f"| `{key}` | {n} | {100 * k / n:.0f} % |" if n else f"| `{key}` | 0 | - |")
    for rel, (n, k) in sorted(named.items()):
        print(f"| of which `{rel}` | {n} | {100 * k / n:.0f} % |")
    print(f"| **total** | {total[0]} | {100 * total[1] / total[0]:.1f} % |")


if __name__ == "__main__":
    main(sys.argv[1])
