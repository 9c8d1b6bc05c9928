"""Subcommands of the `subgoal` CLI: one module per part, each with `register(subparsers)`.

A command sets `run=<function(args) -> int>` with `parser.set_defaults(run=...)`."""
