"""make bench: lcm_loop_overhead_us, the time sg_controller takes from receiving an action's final
status to having published the next action request (commit, binding the measured state,
re-refinement, encoding, publish), measured inside sg_controller with CLOCK_MONOTONIC, over the
full loop (sim_ode node + sg_controller + episodes from subgoal.run.lcm_run) on udpm:// loopback in a
private network namespace.

    python tests/bench/bench_lcm_loop.py OUT.json [--episodes N]

Runs kitchen1 episodes (4 actions, 8 free) with the refined strategy (budget 1000, the default of
lcm-run) and, side by side in the same run, with the default strategy (no search: the messaging
and binding share of the overhead); kitchen2 (8 actions, 16 free) refined; and soccer episodes
(refined and default). Models:
models/<world>-*.sgmt when present, else quick tables (subgoal.learn.quick) under
build/bench-bin/models (the JSON notes which)."""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _in_netns() -> None:
    """Re-run this script inside a private network namespace with a multicast route."""
    if os.environ.get("SUBGOAL_NETNS") == "1":
        return
    if os.geteuid() != 0:
        out = Path(sys.argv[1])
        out.write_text(json.dumps({"_notes": {"lcm_loop_overhead_us": "not measured: needs root "
                                              "for a private network namespace (unshare -n)"}}))
        print("bench_lcm_loop: skipped (needs root for unshare -n)", file=sys.stderr)
        sys.exit(0)
    cmd = ("ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo "
           "&& SUBGOAL_NETNS=1 exec \"$0\" \"$@\"")
    os.execvp("unshare", ["unshare", "-n", "bash", "-c", cmd, sys.executable, *sys.argv])


def _models(world: str) -> tuple[Path, str]:
    real = sorted((ROOT / "models").glob(f"{world}-*.sgmt"))
    if real:
        return ROOT / "models", "models/ (learned tables)"
    from subgoal.learn.quick import write_quick_models

    out = ROOT / "build" / "bench-bin" / "models"
    if not sorted(out.glob(f"{world}-*.sgmt")):
        write_quick_models(world, out, n=300, seed=1, processes=2)
    return out, "quick tables (subgoal.learn.quick: M5' on 300 episodes per action)"


def _wait_for(path: Path, text: str, proc: subprocess.Popen) -> None:
    end = time.monotonic() + 20
    while text not in (path.read_text() if path.exists() else ""):
        if proc.poll() is not None or time.monotonic() > end:
            raise RuntimeError(f"{proc.args[0]} did not start: {path.read_text()}")
        time.sleep(0.02)


def run_world(world: str, scenario: str, episodes: int, strategies: list[str], port: int,
              work: Path) -> tuple[dict[str, list[float]], str, int]:
    import lcm

    from subgoal.core import lcm_io
    from subgoal.run import lcm_run
    from subgoal.core.lcm_msgs import chain_result_t

    models, source = _models(world)
    url = f"udpm://239.255.76.67:{port}?ttl=0"
    runs = [lcm_run.prepare(scenario, k, seed=0) for k in range(episodes)]
    samples: dict[str, list[float]] = {}
    failed = 0
    reasons: Counter[str] = Counter()
    for strategy in strategies:
        stats = work / f"{scenario}-{strategy}.json"
        err_s, err_c = work / f"{scenario}-sim.err", work / f"{scenario}-ctl.err"
        sim = subprocess.Popen([str(ROOT / "build/bin/sim_ode"), "--world", world, "--lcm-url",
                                url], stderr=open(err_s, "w"))
        ctl = subprocess.Popen([str(ROOT / "build/bin/sg_controller"), "--lcm-url", url,
                                "--models", str(models), "--world", world, "--stats",
                                str(stats)], stderr=open(err_c, "w"))
        try:
            _wait_for(err_s, "sim_ode:", sim)
            _wait_for(err_c, "models, chain", ctl)
            lc = lcm.LCM(url)
            for k, run in enumerate(runs):
                res = lcm_run.run_over_lcm(lc, run, 1000 + k, strategy=strategy,
                                           eval_budget=1000, timeout=120)
                if res.status != chain_result_t.STATUS_SUCCEEDED:
                    failed += 1
                    reasons[lcm_io.unpack_name(res.error_text)] += 1
        finally:
            for p in (ctl, sim):
                p.send_signal(signal.SIGINT)
                p.wait(timeout=20)
        samples[strategy] = json.loads(stats.read_text())["overhead_us"]
    for text, n in reasons.most_common():
        print(f"bench_lcm_loop: {scenario}: {n} chains: {text}", file=sys.stderr)
    return samples, source, failed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--episodes", type=int, default=10)
    args = ap.parse_args()
    _in_netns()
    sys.path.insert(0, str(ROOT / "harness"))
    work = ROOT / "build" / "bench-bin" / "lcm_loop"
    work.mkdir(parents=True, exist_ok=True)
    soccer, src_s, fail_s = run_world("soccer", "soccer", args.episodes, ["refined", "default"],
                                      7800, work)
    kitchen, src_k, fail_k = run_world("kitchen", "kitchen1", 2 * args.episodes,
                                       ["refined", "default"], 7801, work)
    kitchen2, _, fail_k2 = run_world("kitchen", "kitchen2", args.episodes, ["refined"], 7802,
                                     work)
    med = statistics.median
    refined = kitchen["refined"]
    out = {
        "lcm_loop_overhead_us": med(refined),
        "lcm_loop_overhead_us_p90": sorted(refined)[int(0.9 * (len(refined) - 1))],
        "lcm_loop_overhead_us_max": max(refined),
        "lcm_loop_overhead_us_kitchen1_default": med(kitchen["default"]),
        "lcm_loop_overhead_us_kitchen2_refined": med(kitchen2["refined"]),
        "lcm_loop_overhead_us_soccer_refined": med(soccer["refined"]),
        "lcm_loop_overhead_us_soccer_default": med(soccer["default"]),
        "lcm_loop_transitions": len(refined),
        "lcm_loop_failed_chains": fail_s + fail_k + fail_k2,
        "_notes": {
            "lcm_loop_overhead_us": "goal < 2000; unit us; median over the action boundaries of "
                                    "kitchen1 episodes (4 actions, 8 free), refined, budget 1000 "
                                    "per refinement; from the final status received to the next "
                                    "request published",
            "lcm_loop_overhead_us_kitchen1_default": "the same without search (default "
                                                     "strategy): decode, commit, bind, encode, "
                                                     "publish",
            "lcm_loop_overhead_us_kitchen2_refined": "kitchen2 (8 actions, 16 free), refined, "
                                                     "budget 1000",
            "lcm_loop_overhead_us_soccer_refined": "soccer: after the approach nothing is left "
                                                   "free (the measured state binds it), so no "
                                                   "search",
            "lcm_loop_failed_chains": f"chains that did not succeed; models: soccer {src_s}, "
                                      f"kitchen {src_k}",
        },
    }
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
