"""`subgoal sim`: execute one action in the ODE simulator, print the result, draw the path."""

from __future__ import annotations

import argparse

from subgoal.commands._lazy import LazyChoices
from subgoal.paths import check_output_file
from subgoal.errors import UsageError

EPILOG = """\
parameter layouts: `subgoal actions` lists each action type's parameters in order, with their
domains (libsubgoal's catalogue). Soccer: x,y is the ball-holding point; grip, put: the base
faces a table 0.40-0.80 m from its edge, tx,ty is the cup or place point in the world frame.
A list that starts with a minus sign needs the = form: --params=-0.4,0.3,...

examples:
  subgoal sim --world soccer --action goto_pose --params 0,0,0,0,3,1,0,0 --no-ball --plot a.png
  subgoal sim --world soccer --action dribble_ball --params 0,0,0,0.2,2,1,0.8,0
  subgoal sim --world arm2 --action reach --params 0,0,0,0,1,1,1,0.5,0,0,2,2 --plot r.png
  subgoal sim --world kitchen --action grip --params 1.0,0,0,1.8,0.1,1.2,-2.4
  subgoal sim --world arm2 --action reach --params=-0.4,0.3,0,0,1,1,0.2,0.3,0.5,0,2,2
"""


def parse_params(text: str, action: str) -> list[float]:
    """--params for `action`: as many numbers as its catalogue layout has, each inside the
    parameter's domain (ParamInfo.min/max of libsubgoal's catalogue)."""
    from subgoal.core.catalogue import action_type

    t = action_type(action)
    cells = [c.strip() for c in text.split(",")]
    if len(cells) != t.n_params:
        raise UsageError(f"--params: {len(cells)} value(s), {action} takes {t.n_params}: "
                         f"{','.join(t.param_names)}")
    values = []
    for p, cell in zip(t.params, cells):
        try:
            v = float(cell)
        except ValueError:
            raise UsageError(f"--params: {p.name} {cell!r} is not a number") from None
        if not (p.min <= v <= p.max):  # also rejects NaN
            hi = "inf" if p.max >= 1e299 else f"{p.max:g}"
            lo = "-inf" if p.min <= -1e299 else f"{p.min:g}"
            raise UsageError(f"--params: {p.name} = {cell} is outside its domain [{lo}, {hi}] "
                             f"({p.unit}; subgoal actions)")
        values.append(v)
    return values


def _run(args: argparse.Namespace) -> int:
    from subgoal.sim.world import OPTIONS, World

    check_output_file(args.plot, "--plot")
    options: dict[str, float] = {}
    for item in args.option or []:
        if "=" not in item:
            raise UsageError(f"--option expects NAME=VALUE, got {item!r}")
        k, v = (part.strip() for part in item.split("=", 1))
        if k not in OPTIONS:
            raise UsageError(f"--option {item!r}: unknown option {k!r} (one of "
                             f"{', '.join(OPTIONS)})")
        try:
            options[k] = float(v)
        except ValueError:
            raise UsageError(f"--option {item!r}: {v!r} is not a number") from None
    params = parse_params(args.params, args.action)
    w = World(args.world, seed=args.seed, **options)
    if args.no_ball:
        s = w.state()
        s.ball_present = False
        w.set_state(s)
    start = w.state()
    r = w.execute(args.action, params, from_current=args.from_current,
                  trajectory=bool(args.plot), sample_period=0.02)
    fs = r.final_state
    print(f"{args.world} {args.action}: {'success' if r.success else 'FAILED (' + r.failure + ')'}"
          f" after {r.duration:.3f} s ({r.steps} steps of {w.dt * 1000:g} ms)"
          + (f": {r.detail}" if r.detail else ""))
    if args.world == "arm2":
        print(f"final q = ({fs.q[0]:.4f}, {fs.q[1]:.4f}) rad, dq = ({fs.dq[0]:.3f}, {fs.dq[1]:.3f})"
              f" rad/s; max |dq| = ({r.max_joint_speed[0]:.3f}, {r.max_joint_speed[1]:.3f})")
    else:
        print(f"final pose x={fs.x:.3f} y={fs.y:.3f} phi={fs.phi:.3f} v={fs.v:.3f} "
              f"omega={fs.omega:.3f}; max speed {r.max_speed:.3f} m/s")
        if args.world == "soccer" and fs.ball_present:
            print(f"ball at ({fs.ball[0]:.3f}, {fs.ball[1]:.3f})")
        if args.world == "kitchen":
            print(f"arm q = ({fs.q[0]:.3f}, {fs.q[1]:.3f}), lift {fs.lift:.3f} m, "
                  f"grip {fs.grip:.3f}"
                  f" m, holding cup {fs.held_cup}")
    if args.plot:
        from subgoal.sim.plot import plot_result
        # the start state is only known here when the action started from it
        shown = start if args.from_current else None
        print(f"wrote {plot_result(r, args.world, args.plot, start=shown)}")
    return 0 if r.success else 3


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sim", help="execute one action in the ODE simulator",
                       description="Execute one action in the ODE simulator (libsim_ode), print "
                       "its duration, outcome and final state, optionally draw its trajectory. "
                       "Exit status 3 when the action failed.",
                       epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--world", choices=LazyChoices("subgoal.sim.world.WORLDS"), metavar="WORLD",
                   required=True, help="the simulator world: %(choices)s")
    p.add_argument("--action", required=True,
                   choices=LazyChoices("subgoal.core.catalogue.builtin_types"),
                   metavar="ACTION", help="a built-in action type: %(choices)s")
    p.add_argument("--params", required=True, help="comma-separated parameters (layouts below); "
                   "each must lie in its domain of the action catalogue (`subgoal actions`)")
    p.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    p.add_argument("--from-current", action="store_true",
                   help="start from the world's current (default) state, not the parameters'")
    p.add_argument("--no-ball", action="store_true", help="soccer: take the ball off the field")
    option = p.add_argument("--option", action="append", metavar="NAME=VALUE",
                            help="simulator option, repeatable: %(names)s")
    option.names = LazyChoices("subgoal.sim.world.OPTIONS")  # type: ignore[attr-defined]
    p.add_argument("--plot", metavar="PNG", help="draw the trajectory into this file")
    p.set_defaults(run=_run)
