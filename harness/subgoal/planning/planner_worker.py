"""The planner worker: a separate, kept-alive process that imports pyperplan once and plans on
request (started by subgoal.planning.planner; see docs/planning.md, "The planner process").

Run as a script, `python planner_worker.py PARENT_PID`, with PYTHONHASHSEED=0. It imports nothing
from subgoal (pyperplan, being GPL, is imported in this process only) and talks JSON lines:

    request  {"domain": TEXT, "problem": TEXT, "search": "bfs", "heuristic": null | "hff"}
    answer   {"plan": ["(op a b)", ...] | null, "output": LOG}      null: no plan exists
             {"error": LAST LINE, "output": LOG + TRACEBACK}         pyperplan raised

on its stdin/stdout, one request at a time. It ends at the end of its stdin, and by itself when
its parent is gone (the parent's pid changes), so a killed parent leaves no orphan searching on.
"""

import io
import json
import logging
import os
import sys
import tempfile
import threading
import time
import traceback

# run as a script, this file's folder is sys.path[0]: its modules must not shadow anything
if sys.path and os.path.abspath(sys.path[0]) == os.path.dirname(os.path.abspath(__file__)):
    sys.path.pop(0)

from pyperplan.planner import HEURISTICS, SEARCHES, search_plan  # noqa: E402

PARENT_POLL_S = 0.2


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(PARENT_POLL_S)
        if os.getppid() != parent:
            os._exit(0)


def _plan(req: dict, tmp: str, log: logging.Handler) -> dict:
    buf = io.StringIO()
    log.setStream(buf)          # type: ignore[attr-defined]
    dpath, ppath = os.path.join(tmp, "domain.pddl"), os.path.join(tmp, "problem.pddl")
    with open(dpath, "w") as f:
        f.write(req["domain"])
    with open(ppath, "w") as f:
        f.write(req["problem"])
    search = SEARCHES[req["search"]]
    heuristic = HEURISTICS[req["heuristic"]] if req.get("heuristic") else None
    # what `python -m pyperplan` logs around its search, so both paths print the same
    logging.info("using search: %s", search.__name__)
    logging.info("using heuristic: %s", heuristic.__name__ if heuristic else None)
    try:
        solution = search_plan(dpath, ppath, search, heuristic)
    except (Exception, SystemExit) as exc:  # pyperplan's parser raises anything; report it
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return {"error": last, "output": buf.getvalue() + traceback.format_exc()}
    if solution is None:
        logging.warning("No solution could be found")
        return {"plan": None, "output": buf.getvalue()}
    logging.info("Plan length: %s", len(solution))
    return {"plan": [op.name for op in solution], "output": buf.getvalue()}


def main(argv: list[str]) -> int:
    parent = int(argv[0]) if argv else os.getppid()
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    proto_in, proto_out = sys.stdin.buffer, sys.stdout.buffer
    # anything pyperplan prints goes to the log of the request, never into the answers
    sys.stdout = sys.stderr
    log = logging.StreamHandler(io.StringIO())
    log.setFormatter(logging.Formatter("%(asctime)s %(levelname)-8s %(message)s"))
    logging.basicConfig(level=logging.INFO, handlers=[log])
    with tempfile.TemporaryDirectory(prefix="subgoal-planner-") as tmp:
        for line in proto_in:
            answer = _plan(json.loads(line), tmp, log)
            proto_out.write(json.dumps(answer).encode() + b"\n")
            proto_out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
