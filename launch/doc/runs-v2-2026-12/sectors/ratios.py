"""The ratios of run.sh's JSON (five rounds): map / aces, each run's us of a core a trial-step
divided by its own perception + agent us (the same work on every map, so a gauge of the host's
speed), and the raw ratio of the two runs' in-process trial-steps/s. Writes ratios.txt."""
import json
import statistics as st
from pathlib import Path

here = Path(__file__).parent
rounds = range(1, 6)
res = {}
for b in ["base", "new"]:
    for r in rounds:
        for m in ["aces", "aces3", "aces3-0.1"]:
            d = json.loads((here / f"{b}-{m}-{r}.json").read_text())
            s = d["in_process_stage_us"]
            res[b, m, r] = (d["in_process_trial_steps_per_s"], sum(s.values()) / (s["perception"] + s["agent"]))
lines = [__doc__.strip(), ""]
for b in ["base", "new"]:
    for m in ["aces3", "aces3-0.1"]:
        norm = [res[b, m, r][1] / res[b, "aces", r][1] for r in rounds]
        raw = [res[b, "aces", r][0] / res[b, m, r][0] for r in rounds]
        lines.append(
            f"{b} {m}: normalised {', '.join(f'{x:.2f}' for x in norm)} (median {st.median(norm):.2f});"
            f" raw {', '.join(f'{x:.2f}' for x in raw)} (median {st.median(raw):.2f})"
        )
for b in ["base", "new"]:
    for m in ["aces", "aces3", "aces3-0.1"]:
        lines.append(f"{b} {m} in-process trial-steps/s: {', '.join(f'{round(res[b, m, r][0]):,}' for r in rounds)}")
(here / "ratios.txt").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
