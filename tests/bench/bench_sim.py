"""`python tests/bench/bench_sim.py OUT.json`: the simulator's bench figures (make bench).

sim_rtf_<world>: simulated seconds per wall second on one core over a fixed set of typical
babbled actions (median of 3 runs). babble_episodes_per_s_soccer: random soccer goto_pose
episodes per second with 2 worker processes (750 episodes, the paper's data set size; median of
3 runs)."""

from __future__ import annotations

import json
import statistics
import sys
import time

from subgoal.sim.babble import babble

RTF_SETS = {"arm2": [("reach", 60)], "soccer": [("goto_pose", 30), ("dribble_ball", 20)],
            "kitchen": [("goto_pose_arm", 15), ("grip", 10), ("put", 10)]}


def rtf(world: str) -> float:
    runs = []
    for rep in range(3):
        sim_t, wall = 0.0, 0.0
        for action, n in RTF_SETS[world]:
            t0 = time.perf_counter()
            rows = babble(world, action, n, seed=11)
            wall += time.perf_counter() - t0
            sim_t += sum(r.duration for r in rows)
        runs.append(sim_t / wall)
    return statistics.median(runs)


def main(argv: list[str]) -> int:
    out = {f"sim_rtf_{w}": round(rtf(w), 1) for w in RTF_SETS}
    rates = []
    for rep in range(3):
        t0 = time.perf_counter()
        rows = babble("soccer", "goto_pose", 750, seed=1 + rep, processes=2)
        rates.append(len(rows) / (time.perf_counter() - t0))
    rate = statistics.median(rates)
    el = 750 / rate
    out["babble_episodes_per_s_soccer"] = round(rate, 1)
    notes = {f"sim_rtf_{w}": "goal >= 200, simulated s per wall s, one core" for w in RTF_SETS}
    ok = sum(r.success for r in rows)
    notes["babble_episodes_per_s_soccer"] = (f"goal >= 25 (750 in < 30 s), 2 processes; 750 took "
                                             f"{el:.1f} s (median), {ok} of the last run succeeded")
    out["_notes"] = notes  # type: ignore[assignment]
    with open(argv[0], "w") as f:
        json.dump(out, f, indent=1)
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
