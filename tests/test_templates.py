"""Users' templates: a folder laid over the shipped templates (`--templates DIR`, `templates=`),
targets of its own (`DIR/<name>/`), one-line errors naming the template and line, the manifest's
hash of the folder, `symdyn templates --list/--copy`, and docs/templates.md (its context and
macros complete, its worked example rendered and compiled)."""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import symdyn
from cli_helpers import REPO, run_symdyn, snapshot
from codegen_helpers import COMPILERS, STRICT, derived
from symdyn.export import pipeline
from symdyn.export import c, cpp, matlab, numpy_code, targets, user
from symdyn.export.templating import folder_hash, template_dir

DOCS = REPO / "docs" / "templates.md"


@pytest.fixture(scope="module")
def planar():
    return derived("planar2r")


def write_tree(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root


def test_a_file_of_the_same_name_replaces_the_shipped_one_and_only_it(planar, tmp_path):
    shipped = (template_dir() / "c" / "dynamics.h.jinja").read_text()
    write_tree(tmp_path, {"c/dynamics.h.jinja": shipped.replace("#ifndef", "/* house rule: checked by review */\n#ifndef", 1)})
    mine = c.export(planar, templates=tmp_path)
    theirs = c.export(planar)
    assert mine["planar2r_dynamics.c"] == theirs["planar2r_dynamics.c"]
    assert mine["planar2r_dynamics.h"] != theirs["planar2r_dynamics.h"]
    assert mine["planar2r_dynamics.h"].replace("/* house rule: checked by review */\n", "") == theirs["planar2r_dynamics.h"]


def test_a_macro_of_the_same_name_replaces_it_for_every_target(planar, tmp_path):
    common = (template_dir() / "_macros" / "common.jinja").read_text()
    write_tree(tmp_path, {"_macros/common.jinja": common.replace("do not edit.", "do not edit (ACME build).")})
    files = pipeline.generate_files(planar, ["c", "numpy", "cpp", "matlab"], "planar2r", templates=tmp_path)
    for name, content in files.items():
        if name != "manifest.json":
            assert b"do not edit (ACME build)." in content, name


def test_the_manifest_records_the_folder_s_hash_only_when_used(planar, tmp_path):
    write_tree(tmp_path, {"mine/{robot}.txt.jinja": "{{ robot }}\n", "mine/_part.jinja": "x"})
    plain = json.loads(pipeline.generate_files(planar, ["c"], "planar2r")["manifest.json"])
    assert "templates_sha256" not in plain
    used = json.loads(pipeline.generate_files(planar, ["c"], "planar2r", templates=tmp_path)["manifest.json"])
    lines = "".join(f"{hashlib.sha256((tmp_path / n).read_bytes()).hexdigest()}  {n}\n"
                    for n in sorted(["mine/_part.jinja", "mine/{robot}.txt.jinja"]))
    assert used.pop("templates_sha256") == hashlib.sha256(lines.encode()).hexdigest() == folder_hash(tmp_path)
    assert used == plain
    (tmp_path / "mine" / "_part.jinja").write_text("y")
    assert folder_hash(tmp_path) != hashlib.sha256(lines.encode()).hexdigest()


def test_a_user_target_renders_every_template_with_the_shared_context(planar, tmp_path):
    write_tree(tmp_path, {
        "mine/{robot}_list.txt.jinja": ("{{ target }} {{ robot }} {{ dof }} {{ joint_names | join(',') }} "
                                        "{{ parameter_names | join(',') }} {{ header }} {{ source }}\n"
                                        "{% for fn in functions %}{{ fn.name }} {{ fn.output.rows }}x{{ fn.output.cols }}\n{% endfor %}"
                                        "{% include 'mine/_parts/tail.jinja' %}"),
        "mine/_parts/tail.jinja": "{{ contexts.cpp.namespace }} {{ contexts.numpy.functions[1].code.outputs[0][3] }}\n",
        "mine/nested/{robot}/info.md.jinja": "# {{ prefix }} {{ template_name }}\n",
        "mine/README.txt": "not a template: ignored\n",
        "mine/.hidden.jinja": "{{ broken",
    })
    assert list(targets.user_targets(tmp_path)) == ["mine"]
    target = targets.target("mine", tmp_path)
    assert target.user and target.module == "symdyn.export.user"
    files = pipeline.generate_files(planar, ["c", "mine"], "planar2r", templates=tmp_path)
    assert sorted(files) == ["c/planar2r_dynamics.c", "c/planar2r_dynamics.h", "c/planar2r_dynamics_batch.c", "manifest.json",
                             "mine/nested/planar2r/info.md", "mine/planar2r_list.txt"]
    lines = files["mine/planar2r_list.txt"].decode().splitlines()
    assert lines[0] == "mine planar2r 2 joint1,joint2 l1,l2,m1,m2,g planar2r_dynamics.h planar2r_dynamics.c"
    assert lines[1:-1] == [f"planar2r_{f['term']} {f['output']['rows']}x{f['output']['cols']}"
                           for f in c.context(planar)["functions"]]
    numpy_m11 = numpy_code.context(planar)["functions"][1]["code"].outputs[0][3]
    assert lines[-1] == f"planar2r {numpy_m11}"
    assert files["mine/nested/planar2r/info.md"] == b"# planar2r mine/nested/{robot}/info.md.jinja\n"
    assert user.output_name("{robot}_a/{robot}.h.jinja", "ur5") == "ur5_a/ur5.h"


def test_unknown_and_colliding_targets(planar, tmp_path):
    write_tree(tmp_path, {"mine/{robot}_dynamics.h.jinja": "x\n", "mine/manifest.json.jinja": "{}\n", "_macros/x.jinja": "",
                          "2bad/a.jinja": ""})
    assert list(targets.user_targets(tmp_path)) == ["mine"]
    with pytest.raises(symdyn.ModelError, match=r"target mine.*writes manifest.json, which the manifest writes too"):
        pipeline.generate_files(planar, ["mine"], "planar2r", templates=tmp_path)  # one target: its files beside the manifest
    both = pipeline.generate_files(planar, ["c", "mine"], "planar2r", templates=tmp_path)  # each in its folder
    assert both["mine/planar2r_dynamics.h"] == b"x\n" and b"#ifndef" in both["c/planar2r_dynamics.h"]
    with pytest.raises(symdyn.ModelError, match=r"unknown target 'other'; choose from c, numpy, casadi, latex, cpp, matlab, jax, torch, mine"):
        pipeline.generate_files(planar, ["other"], templates=tmp_path)
    with pytest.raises(symdyn.ModelError, match="--templates DIR with DIR/mine/"):
        targets.target("mine")
    with pytest.raises(symdyn.ModelError, match="no such folder"):
        pipeline.generate_files(planar, ["c"], templates=tmp_path / "nothere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(symdyn.ModelError, match=r"holds no templates to render"):
        pipeline.generate_files(planar, ["empty"], templates=tmp_path)


BROKEN = {  # template text -> (line, Jinja's message)
    "syntax": ("ok\n{% for x in %}\n{% endfor %}\n", 2, "Expected an expression"),
    "undefined": ("ok\n\n{{ no_such_variable }}\n", 3, "'no_such_variable' is undefined"),
    "attribute": ("{% for fn in functions %}\n{{ fn.nosuch }}\n{% endfor %}\n", 2, "has no attribute 'nosuch'"),
    "exception": ("a\nb\n{{ 1 // 0 }}\n", 3, "ZeroDivisionError"),
    "missing include": ("{% include 'mine/_nothere.jinja' %}\n", 1, "template 'mine/_nothere.jinja' not found"),
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_a_broken_template_is_one_error_naming_file_and_line(planar, tmp_path, case):
    text, line, message = BROKEN[case]
    write_tree(tmp_path, {"mine/{robot}.h.jinja": text})
    with pytest.raises(symdyn.ModelError) as raised:
        pipeline.generate_files(planar, ["mine"], "planar2r", templates=tmp_path)
    where = f"{tmp_path / 'mine' / '{robot}.h.jinja'}:{line}"
    assert str(raised.value).startswith(where + ": ") and message in str(raised.value), str(raised.value)


def test_a_broken_macro_names_the_macro_s_file(planar, tmp_path):
    write_tree(tmp_path, {"_macros/c.jinja": "{% macro body(code, out, trig=none, prefix='') %}\n{{ code.nosuch }}\n{% endmacro %}\n"
                                             "{% macro signature(a, b, c, d, e) %}x{% endmacro %}\n"
                                             "{% macro batch_signature(a, b, c, d, e) %}x{% endmacro %}\n"
                                             "{% macro trig_helpers(a, b) %}{% endmacro %}\n"
                                             "{% macro sign_helper(a) %}{% endmacro %}\n"
                                             "{% macro fp_contract(a) %}{% endmacro %}\n"})
    with pytest.raises(symdyn.ModelError, match=re.escape(f"{tmp_path / '_macros' / 'c.jinja'}:2: ")):
        c.export(planar, templates=tmp_path)


def test_cli_broken_template_exit_2_one_line_nothing_written(tmp_path):
    mine = write_tree(tmp_path / "mine", {"fixed/{robot}.h.jinja": "{% for fn in functions %}\n{{ fn.nope }}\n{% endfor %}\n"})
    first = run_symdyn("generate", "planar2r", "--templates", "mine", "--target", "c", "--out", "out", "--quiet", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = snapshot(tmp_path)
    for args in (["--target", "c,fixed"], ["--target", "fixed"]):
        result = run_symdyn("generate", "planar2r", "--templates", "mine", *args, "--out", "out", cwd=tmp_path)
        assert result.returncode == 2 and result.stdout == ""
        assert result.stderr.splitlines() == [f"symdyn: error: {Path('mine') / 'fixed' / '{robot}.h.jinja'}:2: "
                                              "'dict object' has no attribute 'nope'"]
        assert snapshot(tmp_path) == before
    (mine / "fixed" / "{robot}.h.jinja").write_text("ok\n{% if %}\n")  # a syntax error shows before the derivation
    result = run_symdyn("generate", "planar2r", "--templates", "mine", "--target", "c", "--out", "out", cwd=tmp_path)
    assert result.returncode == 2 and result.stderr.startswith(f"symdyn: error: {Path('mine') / 'fixed' / '{robot}.h.jinja'}:2: ")
    result = run_symdyn("generate", "planar2r", "--templates", "nothere", "--target", "c", "--out", "out", cwd=tmp_path)
    assert result.returncode == 2 and result.stderr == "symdyn: error: --templates nothere: no such folder\n"
    result = run_symdyn("generate", "planar2r", "--target", "fixed", "--out", "out", cwd=tmp_path)
    assert result.returncode == 2 and "unknown target fixed" in result.stderr and "--templates DIR" in result.stderr
    assert snapshot(tmp_path / "out") == {k.removeprefix("out/"): v for k, v in before.items() if k.startswith("out/")}


def test_templates_list_and_copy(tmp_path):
    listed = run_symdyn("templates", "--list", cwd=tmp_path)
    assert listed.returncode == 0, listed.stderr
    for name in targets.TARGETS:
        assert re.search(rf"^{name} +{re.escape(targets.TARGETS[name].description)}$", listed.stdout, re.M)
    assert "cpp/dynamics.hpp.jinja" in listed.stdout and "imports _macros/common.jinja, _macros/cpp.jinja" in listed.stdout
    copied = run_symdyn("templates", "--copy", "cpp", "mine", cwd=tmp_path)
    assert copied.returncode == 0, copied.stderr
    assert sorted(p.relative_to(tmp_path / "mine").as_posix() for p in (tmp_path / "mine").rglob("*.jinja")) == [
        "_macros/common.jinja", "_macros/cpp.jinja", "cpp/dynamics.hpp.jinja"]
    again = run_symdyn("templates", "--copy", "cpp", "mine", cwd=tmp_path)
    assert again.returncode == 2 and "exists: nothing was copied" in again.stderr
    unknown = run_symdyn("templates", "--copy", "fortran", "other", cwd=tmp_path)
    assert unknown.returncode == 2 and "unknown target 'fortran'" in unknown.stderr and not (tmp_path / "other").exists()
    (tmp_path / "mine" / "ros").mkdir()
    (tmp_path / "mine" / "ros" / "{robot}_node.cpp.jinja").write_text("// {{ robot }}\n")
    listed = run_symdyn("templates", "--list", "--templates", "mine", cwd=tmp_path)
    assert "cpp/dynamics.hpp.jinja  (overridden by " in listed.stdout
    assert "ros      user target, 1 templates" in listed.stdout and "ros/{robot}_node.cpp.jinja" in listed.stdout
    # the copies render what the shipped templates do
    dynamics = derived("planar2r")
    assert cpp.export(dynamics, templates=tmp_path / "mine") == cpp.export(dynamics)


def test_copies_of_every_target_render_the_same_bytes(planar, tmp_path):
    from symdyn.export.template_tools import copy_target

    for name in ("c", "numpy", "matlab"):
        copy_target(name, tmp_path / name)
        assert targets.target(name).render(planar, "planar2r", tmp_path / name) == targets.target(name).render(planar, "planar2r")


# -- docs/templates.md ----------------------------------------------------------------------------

def test_the_docs_name_every_variable_and_macro():
    text = DOCS.read_text()
    documented = set(re.findall(r"`([A-Za-z_][\w.]*)", text))
    documented |= {name.split(".")[-1] for name in documented}
    dynamics = derived("planar2r")
    contexts = {m.__name__: m.context(dynamics) for m in (c, numpy_code, cpp, matlab)}
    function_keys = set(contexts["symdyn.export.c"]["functions"][0])
    missing = {f"{module}: {key}" for module, values in contexts.items() for key in values if key not in documented}
    missing |= {f"function: {key}" for key in function_keys if key not in documented}
    missing |= {f"user: {key}" for key in ("robot", "target", "source", "joint_names", "parameter_names", "contexts",
                                           "template_name", "version", "model_hash") if key not in documented}
    for macros in (template_dir() / "_macros").glob("*.jinja"):
        for name in re.findall(r"\{% macro (\w+)\(", macros.read_text()):
            if name not in documented:
                missing.add(f"{macros.name}: {name}")
    assert not missing, sorted(missing)


def doc_files() -> dict[str, str]:
    """The fenced blocks of docs/templates.md that name a file (```jinja path=...)."""
    found = re.findall(r"^```\w+ path=(\S+)\n(.*?)^```$", DOCS.read_text(), re.M | re.S)
    return dict(found)


def test_the_worked_example_renders_compiles_and_runs(tmp_path):
    files = doc_files()
    assert set(files) == {"my_templates/fixed/{robot}_fixed.h.jinja", "main.c"}
    write_tree(tmp_path, files)
    command = "symdyn generate planar2r --templates my_templates --target c,fixed --out planar2r_fixed"
    assert command in DOCS.read_text()
    result = run_symdyn(*command.split()[1:], "--quiet", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    out = tmp_path / "planar2r_fixed"
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == [
        "c/planar2r_dynamics.c", "c/planar2r_dynamics.h", "c/planar2r_dynamics_batch.c", "fixed/planar2r_fixed.h", "manifest.json"]
    assert "templates_sha256" in json.loads((out / "manifest.json").read_text())
    if not COMPILERS:
        pytest.skip("no C compiler")
    cc = COMPILERS[0]
    build = subprocess.run([cc, *STRICT, "-O2", "-Iplanar2r_fixed/fixed", "-Iplanar2r_fixed/c", "main.c",
                            "planar2r_fixed/c/planar2r_dynamics.c", "-lm", "-o", "main"], cwd=tmp_path, capture_output=True, text=True)
    assert build.returncode == 0 and not build.stderr, build.stderr
    run = subprocess.run([str(tmp_path / "main")], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout
    assert run.stdout.startswith("M11 = ")


@pytest.mark.slow
def test_the_worked_example_follows_the_registry(tmp_path):
    """The example knows no term by name: every exported function gets a field and a function,
    for a robot without parameters too."""
    write_tree(tmp_path, doc_files())
    dynamics = derived("ur5_like")
    files = pipeline.generate_files(dynamics, ["c", "fixed"], "ur5_like", templates=tmp_path / "my_templates")
    header = files["fixed/ur5_like_fixed.h"].decode()
    for term in symdyn.dynamics.registry.TREE_FUNCTIONS:
        assert f"static inline void ur5_like_fixed_{term}(ur5_like_fixed *s)" in header
    assert "double p[" not in header
    if shutil.which("gcc"):
        (tmp_path / "use.c").write_text('#include "ur5_like_fixed.h"\nint main(void) { ur5_like_fixed s = {0}; '
                                        "ur5_like_fixed_update(&s); return s.mass_matrix[0] > 0 ? 0 : 1; }\n")
        for name, content in files.items():
            (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / name).write_bytes(content)
        build = subprocess.run(["gcc", *STRICT, "-O1", "-Ifixed", "-Ic", "use.c", "c/ur5_like_dynamics.c", "-lm", "-o", "use"],
                               cwd=tmp_path, capture_output=True, text=True)
        assert build.returncode == 0 and not build.stderr, build.stderr
        assert subprocess.run([str(tmp_path / "use")]).returncode == 0


def test_report_takes_templates_too(tmp_path):
    shipped = (template_dir() / "latex" / "parameters.tex.jinja").read_text()
    write_tree(tmp_path / "mine", {"latex/parameters.tex.jinja": shipped + "% house style\n"})
    result = run_symdyn("report", "planar2r", "--templates", "mine", "--no-pdf", "--out", "rep", "--quiet", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "rep" / "planar2r_parameters.tex").read_text().endswith("% house style\n")
    assert "templates_sha256" in json.loads((tmp_path / "rep" / "manifest.json").read_text())
