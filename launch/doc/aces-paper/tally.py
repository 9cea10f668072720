#!/usr/bin/env python3
"""The running tally of the kept shards of the paper-scale ACES run, for the README's paragraph
until the merge: trials and episodes in, goals reached, the sum of the shards' wall times (each
shard's last invocation), and the options agent's decisions an episode in the last 10 % of
episodes (episodes 900-999). `python3 launch/doc/aces-paper/tally.py`."""
import csv
import glob
import json
import os

here = os.path.dirname(os.path.abspath(__file__))
trials, episodes, goals, wall = set(), 0, 0, 0.0
late_episodes = late_decisions = late_steps = 0
for shard in sorted(glob.glob(os.path.join(here, "shard-*-of-*"))):
    if not os.path.exists(os.path.join(shard, "manifest.json")):
        continue
    with open(os.path.join(shard, "invocation.json")) as f:
        wall += json.load(f)["invocations"][-1]["wall_seconds"] or 0.0
    with open(os.path.join(shard, "episodes.csv")) as f:
        for row in csv.DictReader(f):
            trials.add((row["agent"], row["trial_id"]))
            episodes += 1
            goals += row["outcome"] == "goal"
            if row["agent"] == "options" and int(row["episode"]) >= 900:
                late_episodes += 1
                late_decisions += int(row["decisions"])
                late_steps += int(row["steps"])
print(f"trials {len(trials)} of 100, episodes {episodes:,}, goals {goals}, shards' walls {wall:,.0f} s")
if late_episodes:
    print(
        f"options, last 10 %: {late_decisions / late_episodes:.1f} decisions an episode, "
        f"{late_steps / late_decisions:.0f} steps a decision"
    )
