"""The target registry (`symdyn.export.targets`) and the command modules (`symdyn.commands`)."""

from __future__ import annotations

import subprocess
import sys

import pytest

import symdyn
from cli_helpers import symdyn_env
from symdyn.commands import cli
from symdyn import commands
from symdyn.export import pipeline
from symdyn.export import targets
from symdyn.export.templating import template_dir


def test_registry_order_is_the_pipeline_s():
    assert tuple(targets.TARGETS) == pipeline.TARGETS == ("c", "numpy", "casadi", "latex", "cpp", "matlab", "jax", "torch")
    for name, target in targets.TARGETS.items():
        assert target.name == name and target.description
        assert (template_dir() / target.template_folder).is_dir()


def test_export_is_the_exporter_module_s():
    from symdyn.export import c

    assert targets.target("c").export is c.export


def test_unknown_target():
    with pytest.raises(symdyn.ModelError) as raised:
        targets.target("fortran")
    assert str(raised.value) == ("--target: unknown target 'fortran'; choose from c, numpy, casadi, latex, cpp, matlab, jax, torch "
                                 "(or --templates DIR with DIR/fortran/)")
    with pytest.raises(symdyn.ModelError, match="unknown target 'fortran'"):
        pipeline.generate_files(symdyn.derive(symdyn.load("planar2r")), ["c", "fortran"])


def test_the_registry_and_the_parser_import_no_exporter():
    code = ("import sys, symdyn.export.targets, symdyn.commands.cli; symdyn.commands.cli.build_parser(); "
            "print(*sorted(m for m in sys.modules if m.split('.')[0] == 'casadi' or m.startswith('symdyn.export.')))")
    out = subprocess.run([sys.executable, "-c", code], env=symdyn_env(), capture_output=True, text=True, check=True)
    loaded = set(out.stdout.split())
    assert "casadi" not in loaded and not loaded & {t.module for t in targets.TARGETS.values()}


def test_every_command_module_is_on_the_command_line():
    modules = commands.modules()
    assert [m.NAME for m in modules] == ["generate", "list", "show", "report", "check", "simulate", "templates", "identify"]
    parser = cli.build_parser()
    required = {"identify": ["--data", "samples.csv"]}  # the options a command cannot do without
    for module in modules:
        assert parser.parse_args([module.NAME, *required.get(module.NAME, [])]).run is module.run
