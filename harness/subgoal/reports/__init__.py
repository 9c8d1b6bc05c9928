"""Reproductions of the paper's tables and figures, one module each, behind `subgoal reproduce`.

Every module here has `register(subparsers)` adding one `subgoal reproduce <name>` subcommand
(with `parser.set_defaults(run=fn)`), so each report is added without editing the others."""
