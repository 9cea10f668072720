#!/usr/bin/env python3
"""The running tally of an experiment's kept shards (a folder of shard-K-of-N/ folders, as
launch/doc/shards.sh keeps them), for the README until their merge: trials in of the plan's,
episodes, goals, the sum of the shards' wall times (each shard's last invocation), and for each
agent over the last 10 % of its episodes the mean steps, the goal rate and the decisions an
episode. `python3 launch/doc/tally.py launch/doc/aces-paper`."""
import csv
import glob
import json
import os
import sys

if len(sys.argv) != 2:
    sys.exit("usage: tally.py DIR (a folder of kept shard-K-of-N/ folders)")
here = sys.argv[1]
trials, episodes, goals, wall, planned, last = set(), 0, 0, 0.0, None, {}
for shard in sorted(glob.glob(os.path.join(here, "shard-*-of-*"))):
    if not os.path.exists(os.path.join(shard, "manifest.json")):
        continue
    with open(os.path.join(shard, "manifest.json")) as f:
        manifest = json.load(f)
    planned = len(manifest["units"])
    late = manifest["config"]["protocol"]["episodes"] * 9 // 10
    with open(os.path.join(shard, "invocation.json")) as f:
        wall += json.load(f)["invocations"][-1]["wall_seconds"] or 0.0
    with open(os.path.join(shard, "episodes.csv")) as f:
        for row in csv.DictReader(f):
            trials.add((row["agent"], row["trial_id"]))
            episodes += 1
            goals += row["outcome"] == "goal"
            if int(row["episode"]) >= late:
                n, steps, goal, decisions = last.get(row["agent"], (0, 0, 0, 0))
                last[row["agent"]] = (
                    n + 1,
                    steps + int(row["steps"]),
                    goal + (row["outcome"] == "goal"),
                    decisions + int(row["decisions"]),
                )
if planned is None:
    sys.exit(f"{here} holds no kept shard (shard-K-of-N/manifest.json)")
print(f"trials {len(trials)} of {planned}, episodes {episodes:,}, goals {goals}, shards' walls {wall:,.0f} s")
for agent, (n, steps, goal, decisions) in sorted(last.items()):
    print(
        f"{agent}, last 10 %: {steps / n:.0f} steps an episode, goals {100 * goal / n:.1f} %, "
        f"{decisions / n:.1f} decisions an episode, {steps / decisions:.0f} steps a decision"
    )
