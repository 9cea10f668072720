"""run.sh's JSON, build by build: each map's median in-process trial-steps/s and sim us a
trial-step, and its median cost over aces. Writes summary.txt."""
import json
from pathlib import Path

here = Path(__file__).parent
out = [__doc__.strip(), ""]
for build in ["base", "new"]:
    for p in sorted(here.glob(f"{build}-*.json")):
        d = json.loads(p.read_text())
        cells = [
            f"{m} {round(r):,}/s sim {s['sim']:.2f} us cost {c:.2f}"
            for m, r, s, c in zip(d["maps"], d["trial_steps_per_s"], d["stage_us"], d["median_cost_over_first"])
        ]
        out.append(f"{p.stem}: " + "; ".join(cells))
(here / "summary.txt").write_text("\n".join(out) + "\n")
print("\n".join(out))
