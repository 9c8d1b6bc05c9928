"""make bench: the LCM loop on a faulty network. The same episodes run over three networks joined
by the fault relay (tests/python/loop_fixture.py: host, controller and executor each on their
own), first without faults, then with 10 % of the datagrams lost on every channel, then with
30 % duplicated on every channel, then with everything at once (loss, duplication, delay and
reordering). Every chain result is audited against the simulator's log of what it executed.

    python tests/bench/bench_lcm_faults.py OUT.json [--soccer N] [--kitchen N]

Keys: lcm_chain_success_loss10 and lcm_chain_success_dup30 (the fraction of chains that succeed,
divided by the fraction without faults; goals >= 0.99 and 1.0), lcm_wrong_answers (chain results
that contradict what the simulator executed, over all fault runs; goal 0), and the same episodes'
results compared with the clean run (the simulator is paused between actions, so a fault may
cost time, never change a result). Models: models/ as committed."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROFILES = {
    "clean": {},
    "loss10": {"drop": {"*": 0.1}},
    "dup30": {"dup": {"*": 0.3}},
    "mixed": {"drop": {"*": 0.1}, "dup": {"*": 0.1}, "delay": {"*": (0, 2)},
              "reorder": {"*": 0.1}},
}


def _in_netns() -> None:
    """Re-run this script inside a private network namespace with a multicast route."""
    if os.environ.get("SUBGOAL_NETNS") == "1":
        return
    if os.geteuid() != 0:
        Path(sys.argv[1]).write_text(json.dumps({"_notes": {"lcm_wrong_answers": (
            "not measured: needs root for a private network namespace (unshare -n)")}}))
        print("bench_lcm_faults: skipped (needs root for unshare -n)", file=sys.stderr)
        sys.exit(0)
    cmd = ("ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo "
           "&& SUBGOAL_NETNS=1 exec \"$0\" \"$@\"")
    os.execvp("unshare", ["unshare", "-n", "bash", "-c", cmd, sys.executable, *sys.argv])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--soccer", type=int, default=30, help="soccer episodes per profile")
    ap.add_argument("--kitchen", type=int, default=15, help="kitchen1 episodes per profile")
    args = ap.parse_args()
    _in_netns()
    sys.path[:0] = [str(ROOT / "harness"), str(ROOT / "tests" / "python")]
    from chain_audit import contradictions, outcome
    from loop_fixture import FaultyLoop

    from subgoal.run import lcm_run
    from subgoal.core.lcm_msgs import chain_result_t

    episodes = {"soccer": [lcm_run.prepare("soccer", k, seed=0) for k in range(args.soccer)],
                "kitchen": [lcm_run.prepare("kitchen1", k, seed=0) for k in range(args.kitchen)]}
    results: dict[str, dict[tuple[str, int], object]] = {}
    wrong: dict[str, list[str]] = {}
    walls: dict[str, float] = {}
    counters: dict[str, dict[str, int]] = {}
    with tempfile.TemporaryDirectory(prefix="sg-bench-faults") as tmp:
        for name, faults in PROFILES.items():
            results[name], wrong[name] = {}, []
            t0 = time.monotonic()
            counters[name] = {"retransmissions": 0, "queries": 0, "duplicates": 0, "dropped": 0}
            for world, runs in episodes.items():
                with FaultyLoop(Path(tmp) / name / world, world, ROOT / "models", seed=7,
                                name=f"{name}-{world}", **faults) as loop:
                    for k, run in enumerate(runs):
                        try:
                            res = loop.run(run, 1000 + k, eval_budget=1000, timeout=120)
                        except TimeoutError as exc:   # no result at all: the worst answer
                            wrong[name].append(f"{world} {k}: {exc}")
                            continue
                        results[name][(world, k)] = res
                audit = [w for (wd, _), r in results[name].items() if wd == world
                         for w in contradictions(r, loop.executed())]
                wrong[name] += audit
                st, rs = loop.controller_stats, loop.relay_stats["totals"]
                counters[name]["retransmissions"] += st.get("retransmissions", 0)
                counters[name]["queries"] += st.get("queries", 0)
                counters[name]["duplicates"] += st.get("duplicate", 0)
                counters[name]["dropped"] += rs.get("dropped", 0)
            walls[name] = time.monotonic() - t0
            print(f"bench_lcm_faults: {name}: {len(results[name])} results, "
                  f"{len(wrong[name])} wrong, {walls[name]:.1f} s", file=sys.stderr)

    def success(name: str) -> float:
        n = sum(len(r) for r in episodes.values())
        return sum(1 for r in results[name].values()
                   if r.status == chain_result_t.STATUS_SUCCEEDED) / n

    clean = success("clean")
    differ = {name: sum(1 for key, r in results[name].items()
                        if key in results["clean"] and outcome(r) != outcome(results["clean"][key]))
              for name in PROFILES if name != "clean"}
    n_chains = sum(len(r) for r in episodes.values())
    out = {
        "lcm_chain_success_loss10": round(success("loss10") / clean, 4) if clean else None,
        "lcm_chain_success_dup30": round(success("dup30") / clean, 4) if clean else None,
        "lcm_chain_success_mixed": round(success("mixed") / clean, 4) if clean else None,
        "lcm_chain_success_clean": round(clean, 4),
        "lcm_wrong_answers": sum(len(w) for name, w in wrong.items() if name != "clean"),
        "lcm_results_differ_from_clean": sum(differ.values()),
        "lcm_fault_chains": n_chains,
        "lcm_fault_wall_s": {k: round(v, 1) for k, v in walls.items()},
        "lcm_fault_counters": counters,
        "_notes": {
            "lcm_chain_success_loss10": f"goal >= 0.99; fraction of {n_chains} chains "
                                        f"({args.soccer} soccer, {args.kitchen} kitchen1, models/) "
                                        f"that succeed with 10 % loss on every channel, divided "
                                        f"by the fraction without faults",
            "lcm_chain_success_dup30": "goal 1.0; the same with 30 % of the datagrams duplicated "
                                       "on every channel",
            "lcm_chain_success_mixed": "10 % loss, 10 % duplication, 0-2 ms delay and 10 % "
                                       "reordered on every channel at once",
            "lcm_chain_success_clean": "fraction of the chains that succeed without faults (the "
                                       "simulator's own failures: grasps, lost balls)",
            "lcm_wrong_answers": "goal 0; chain results that contradict the simulator's log of "
                                 "what it executed (or that never came), over the three fault "
                                 "runs: " + "; ".join(w for name, ws in wrong.items()
                                                      for w in ws[:3]),
            "lcm_results_differ_from_clean": "chain results (status, steps, durations, values) "
                                             "that differ from the same episode without faults",
        },
    }
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps({k: v for k, v in out.items() if k != "_notes"}, indent=1))


if __name__ == "__main__":
    main()
