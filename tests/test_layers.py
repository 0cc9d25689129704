"""The package's folders are its layers: no module imports from a layer above its own.

The layers, their order and the few imports on call that go upwards are listed once, in the tables
of docs/architecture.md; this test reads them from there. Every import counts, those inside
functions too.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "symdyn"
ARCHITECTURE = ROOT / "docs" / "architecture.md"


def _table(heading: str) -> list[list[str]]:
    """The rows of the Markdown table under `## heading` in docs/architecture.md, cells stripped."""
    text = ARCHITECTURE.read_text()
    section = text.split(f"## {heading}\n", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("|")]
    return [[cell.strip() for cell in row.strip("|").split("|")] for row in rows[2:]]


def layers() -> dict[str, int]:
    """Folder (or top-level module) -> rank, 1 at the bottom."""
    ranks = {}
    for rank, _, folders, _ in _table("Layers"):
        for folder in re.findall(r"`([\w.]+)/?`", folders):
            ranks[folder.removesuffix(".py")] = int(rank)
    return ranks


def exceptions() -> set[tuple[str, str]]:
    """The upward imports made on call, as (importing module, imported module)."""
    return {tuple(re.findall(r"`([\w.]+)`", row[0])[:2]) for row in _table("Imports on call")}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported(source: str, module: str, is_package: bool) -> set[str]:
    """The symdyn modules (or packages) `source`, the text of `module`, imports, anywhere in it."""
    package = module if is_package else module.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "symdyn"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            if base.split(".")[0] != "symdyn":
                continue
            for alias in node.names:  # `from . import x` names a module when x is one
                if base == "symdyn" and alias.name == "__version__":
                    continue  # the version string, set before anything is imported
                candidate = f"{base}.{alias.name}"
                path = ROOT / candidate.replace(".", "/")
                out.add(candidate if path.with_suffix(".py").exists() or (path / "__init__.py").exists() else base)
    return out


def layer_of(module: str) -> str:
    """The folder of a symdyn module ("__init__" for the package itself, "__main__" for its main)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def violations(module: str, targets: set[str], ranks: dict[str, int], allowed: set) -> list[str]:
    own = layer_of(module)
    out = []
    for target in sorted(targets):
        other = layer_of(target)
        if ranks[other] > ranks[own] and (module, target) not in allowed:
            out.append(f"{module} (layer {own}, {ranks[own]}) imports {target} (layer {other}, {ranks[other]})")
    return out


def modules():
    return sorted(PACKAGE.rglob("*.py"))


def test_every_folder_is_a_layer_and_says_what_it_holds_in_two_lines():
    ranks = layers()
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    top = {p.stem for p in PACKAGE.glob("*.py")}
    assert top == {"__init__", "__main__"}, f"modules outside a layer's folder: {sorted(top - {'__init__', '__main__'})}"
    assert folders == set(ranks) - top, f"folders {sorted(folders)}, layers {sorted(ranks)}"
    for folder in folders:
        doc = ast.get_docstring(ast.parse((PACKAGE / folder / "__init__.py").read_text()))
        assert doc, f"symdyn/{folder}/__init__.py has no docstring"
        first = doc.split("\n\n")[0].splitlines()
        assert len(first) <= 2, f"symdyn/{folder}/__init__.py: say what it holds in two lines, not {len(first)}"


def test_no_module_imports_from_a_layer_above_its_own():
    ranks, allowed = layers(), exceptions()
    found = []
    for path in modules():
        module = module_name(path)
        found += violations(module, imported(path.read_text(), module, path.name == "__init__.py"), ranks, allowed)
    assert not found, "\n".join(found)


def test_the_imports_on_call_are_still_made():
    """Each listed exception is an import the code makes (a stale entry would hide a new one)."""
    for module, target in exceptions():
        path = ROOT / (module.replace(".", "/") + ".py")
        assert target in imported(path.read_text(), module, False), f"{module} no longer imports {target}"


@pytest.mark.parametrize("line, expected", [
    ("from ..export.runtime import compiled", ["symdyn.model.robot (layer model, 2) imports symdyn.export.runtime"]),
    ("from .joints import REVOLUTE", []),
    ("from ..programs.program import Recorder", []),
    ("from .. import derive", ["symdyn.model.robot (layer model, 2) imports symdyn"]),
    ("from .. import __version__", []),
])
def test_the_check_finds_an_upward_import(line, expected):
    ranks = layers()
    found = violations("symdyn.model.robot", imported(line, "symdyn.model.robot", False), ranks, set())
    assert [f.rsplit(" (layer ", 1)[0] for f in found] == expected  # without the imported layer's rank
