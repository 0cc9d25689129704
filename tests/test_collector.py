"""The cycle collector around the derivation (`symdyn.programs.collector`): paused within and
restored after, a caller's own setting kept; off for a command that is its whole process, whose
output still arrives in full."""

from __future__ import annotations

import gc
import subprocess
import sys

import pytest

import symdyn
from symdyn.programs.collector import paused

from cli_helpers import symdyn_command, symdyn_env


@pytest.fixture
def collector_enabled():
    was = gc.isenabled()
    gc.enable()
    yield
    if not was:
        gc.disable()


def test_paused_within_and_restored_after(collector_enabled):
    with paused():
        assert not gc.isenabled()
        with paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # the inner use leaves the outer's pause alone
    assert gc.isenabled()
    with pytest.raises(RuntimeError):
        with paused():
            raise RuntimeError("inside")
    assert gc.isenabled()


def test_a_callers_disabled_collector_stays_disabled(collector_enabled):
    gc.disable()
    with paused():
        pass
    assert not gc.isenabled()


def test_derive_and_its_exports_run_without_collections(collector_enabled):
    """No collection starts while `derive`, `Dynamics.program` or `generate_files` runs (the
    young generation is collected after each, once)."""
    from symdyn.dynamics.terms import Dynamics, derive
    from symdyn.export.pipeline import generate_files

    watched = {f.__wrapped__.__code__: f.__name__ for f in (derive, Dynamics.program, generate_files)}
    inside, outside = [], []

    def count(phase, info):
        if phase == "start":
            frame = sys._getframe(1)
            while frame is not None and frame.f_code not in watched:
                frame = frame.f_back
            (inside if frame is not None else outside).append(watched.get(getattr(frame, "f_code", None)))

    gc.callbacks.append(count)
    try:
        d = derive(symdyn.load("puma560"), progress=False)
        d.program("forward_dynamics")  # built on use
        generate_files(d, ["c", "numpy"], "puma560")
    finally:
        gc.callbacks.remove(count)
    assert inside == []  # unpaused: dozens of collections in derive alone
    assert outside  # the watch sees collections: those after each call
    assert gc.isenabled()


def test_a_whole_process_command_flushes_its_output(tmp_path):
    """`symdyn list` into a pipe (block-buffered) ends with os._exit: every line arrives."""
    from symdyn.robots import NAMES

    done = subprocess.run(symdyn_command("list"), cwd=tmp_path, env=symdyn_env(), capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    listed = [line.split()[0] for line in done.stdout.splitlines() if line.strip()]
    assert [n for n in listed if n in NAMES] == list(NAMES)
    assert done.stdout.endswith("\n")


def test_a_whole_process_command_runs_the_exit_handlers(tmp_path):
    script = ("import atexit, sys; from symdyn.programs.collector import whole_process; "
              "atexit.register(lambda: print('handled', flush=True)); "
              "whole_process(lambda: print('ran', end=' ') or 3)")
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=symdyn_env(), capture_output=True,
                          text=True, timeout=300)
    assert (done.returncode, done.stdout) == (3, "ran handled\n")


def test_a_whole_process_command_waits_for_its_threads(tmp_path):
    script = ("import threading, time; from symdyn.programs.collector import whole_process; "
              "whole_process(lambda: threading.Thread(target=lambda: (time.sleep(0.2), print('joined'))).start() or 0)")
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=symdyn_env(), capture_output=True,
                          text=True, timeout=300)
    assert (done.returncode, done.stdout) == (0, "joined\n")
