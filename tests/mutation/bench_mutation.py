#!/usr/bin/env python3
"""`make bench`'s mutation fragment (build/bench/mutation.json) from the last full mutation runs'
summaries in build/reports, without running any mutant:

  mutation-c-summary.json   written by a full `make mutate-c` (tests/mutation/run_c_mutants.py)
  mutation_python.json      written by the Python half (tests/mutation/run_python_mutants.py), if
                            it has run over the whole set: its "summary" (mutants = valid ones,
                            killed, equivalent); a --sample or --part run is left out

mutation_kill_rate (issue 18's bench key, goal >= 0.9) is killed / valid over the runs found,
mutation_mutants their valid mutants; the C run's own numbers are kept under *_c keys. When no run
has happened the fragment is only a note saying so.

    python tests/mutation/bench_mutation.py build/reports build/bench/mutation.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    reports, out = Path(argv[0]), Path(argv[1])
    frag: dict[str, object] = {}
    notes: dict[str, str] = {}
    valid = killed = 0
    runs = []
    c_path = reports / "mutation-c-summary.json"
    if c_path.exists():
        c = json.loads(c_path.read_text())
        meta = c.pop("_meta", {})
        frag.update({k: v for k, v in c.items() if not k.startswith("_")})
        valid += int(c["mutation_mutants_c"])
        killed += int(c["mutation_killed_c"])
        runs.append(f"C {meta.get('date', '?')} at {meta.get('commit', '?')}"
                    f"{' (dirty)' if meta.get('dirty') else ''}")
        notes["mutation_kill_rate_c"] = ("killed / valid mutants of libsubgoal, sg_controller "
                                         "and the simulator (build/reports/mutation.md)")
    py_path = reports / "mutation_python.json"
    if py_path.exists():
        doc = json.loads(py_path.read_text())
        s, subset = doc.get("summary", {}), doc.get("meta", {}).get("subset")
        if subset:      # a --sample or --part run is not the score of the whole set
            notes["mutation_kill_rate_python"] = f"last Python run was a subset ({subset}): left out"
        elif s.get("mutants"):
            frag["mutation_kill_rate_python"] = s.get("mutation_kill_rate")
            frag["mutation_mutants_python"] = s["mutants"]
            valid += int(s["mutants"])
            killed += int(s["killed"])
            runs.append("Python (build/reports/mutation_python.md)")
    if runs:
        frag["mutation_kill_rate"] = round(killed / valid, 4) if valid else None
        frag["mutation_mutants"] = valid
        notes["mutation_kill_rate"] = ("goal >= 0.9: killed / valid mutants of the last mutation "
                                       "runs: " + "; ".join(runs))
    else:
        notes["mutation_kill_rate"] = ("make mutate has not run: no build/reports/"
                                       "mutation-c-summary.json or mutation_python.json")
    frag["_notes"] = notes
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(frag, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
