"""The command line: `cli` (the parser, progress lines, exit statuses) and the commands of `symdyn`, one
module each, listed in `COMMANDS` in the order `--help` shows them.

A command module has `NAME` (the word on the command line), `HELP` (one line for `symdyn --help`),
`DESCRIPTION`, `EXAMPLES` (the epilog of its `--help`), `add_arguments(parser)` and
`run(args) -> int` (the exit status); `cli` builds the parser, adds `--debug` (unless the
module sets `DEBUG_OPTION = False`) and maps errors to exit statuses. What several commands share
is in `common`.
"""

import importlib

COMMANDS = ("generate", "listing", "show", "report", "check", "simulate", "templates", "identify")


def modules() -> list:
    """The command modules, in `COMMANDS` order."""
    return [importlib.import_module(f"{__name__}.{name}") for name in COMMANDS]
