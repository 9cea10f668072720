#!/usr/bin/env python3
"""One Markdown row per sweep cell under the folders given: the row of each agent in the
cell's summary.md (steps in the last 10 % and over all episodes, ± 1 s.e. over trials, goals
in the last 10 %, decisions per episode in the last 10 %)."""
import json, pathlib, sys

print("| sweep | cell | seed | agent | steps, last 10 % | steps, all | goals, last 10 % | decisions, last 10 % |")
print("|---|---|---|---|---|---|---|---|")
for root in map(pathlib.Path, sys.argv[1:]):
    for summary in sorted(root.glob("*/seed-*/summary.md")):
        common = json.loads((root / "sweep.json").read_text())["sets"]
        sets = json.loads((summary.parent / "manifest.json").read_text()).get("sets", [])
        cell = ", ".join(s for s in sets if s not in common)
        for line in summary.read_text().splitlines():
            parts = [p.strip() for p in line.strip("|").split("|")]
            if len(parts) == 7 and parts[0] in ("options", "primitive", "macros") and parts[1].isdigit():
                strip = lambda s: s.split(" (n")[0]
                print(f"| {root.name} | `{cell}` | {summary.parent.name.removeprefix('seed-')} | {parts[0]} | {strip(parts[3])} | {strip(parts[4])} | {parts[5]} | {parts[6]} |")
