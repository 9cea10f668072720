"""Each SLAM map's cost over the hand-drawn floor's, from run.sh's JSON, round by round: a run's
us of a core a trial-step divided by its own perception + agent us (the same work on every map,
so a gauge of the host's speed), and the raw ratio of the in-process trial-steps/s. Writes
ratios.txt."""
import json
import statistics as st
from pathlib import Path

here = Path(__file__).parent
rounds = sorted({int(p.stem.rsplit("-", 1)[1]) for p in here.glob("aces-*.json")})


def run(m, r):
    d = json.loads((here / f"{m}-{r}.json").read_text())
    s = d["in_process_stage_us"]
    return d["in_process_trial_steps_per_s"], sum(s.values()) / (s["perception"] + s["agent"]), s


out = [__doc__.strip(), "", f"rounds: {', '.join(map(str, rounds))}"]
for m in ["aces", "aces3", "aces3-traced"]:
    rates = [run(m, r)[0] for r in rounds]
    out.append(f"{m} in-process trial-steps/s: {', '.join(f'{round(x):,}' for x in rates)}")
for m in ["aces3", "aces3-traced"]:
    norm = [run(m, r)[1] / run("aces", r)[1] for r in rounds]
    raw = [run("aces", r)[0] / run(m, r)[0] for r in rounds]
    out.append(
        f"{m} / aces: normalised {', '.join(f'{x:.2f}' for x in norm)} (median {st.median(norm):.2f});"
        f" raw {', '.join(f'{x:.2f}' for x in raw)} (median {st.median(raw):.2f})"
    )
for m in ["aces", "aces3", "aces3-traced"]:
    for r in rounds:
        s = run(m, r)[2]
        out.append(f"{m} round {r} stage us: " + ", ".join(f"{k} {v:.2f}" for k, v in s.items()))
(here / "ratios.txt").write_text("\n".join(out) + "\n")
print("\n".join(out))
