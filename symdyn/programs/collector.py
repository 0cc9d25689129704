"""CPython's cycle collector, paused while programs are built.

A derivation allocates millions of small containers (IR nodes, their payloads, SymPy expressions)
and keeps most of them alive until it ends. The collector's generations then traverse that
growing heap again and again for little garbage: 20 % of the symbolic PUMA's `generate` and 30 %
of a humanoid's was spent there (the cyclic garbage is mostly discarded graphs, whose nodes point
back at them). `paused` disables the collector for the outermost call and restores it after, so
everything allocated meanwhile is examined once, by the next young-generation collection; `derive`,
`Dynamics.program`, `closed_form` and `generate_files` run paused. A caller that disabled the
collector itself keeps it disabled.

`whole_process` runs a command that is the whole of its process (`symdyn`, `python -m
symdyn.export.pipeline`): the collector off throughout, and no freeing of those objects one by
one at exit (0.3 s of the symbolic PUMA's 2 s), only the exit handlers and the flush of the output.
The price is the cyclic garbage kept until the exit: talos_full_v2 in every target peaks at 650 MB
instead of 470 MB, the regeneration of generated/ at 740 MB instead of 220 MB.
"""

from __future__ import annotations

import atexit
import contextlib
import gc
import os
import sys
import threading
from typing import Callable, NoReturn

__all__ = ["paused", "whole_process"]


@contextlib.contextmanager
def paused():
    """Disable the cycle collector within (a context manager and a decorator; nested uses are free)."""
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()


def whole_process(main: Callable[[], int]) -> NoReturn:
    """Exit with the status of `main()`, run with the collector off; the interpreter's teardown is
    skipped once the exit handlers have run and stdout and stderr are flushed (unless a thread is
    still running)."""
    gc.disable()
    status = int(main() or 0)
    if threading.active_count() > 1:  # a thread still runs: the interpreter's own exit joins it first
        sys.exit(status)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(status)
