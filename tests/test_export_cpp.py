"""The C++ exporter: the header compiles warning-free under g++ and clang++ (C++17, -Wall -Wextra
-Werror -pedantic) against Debian's Eigen, instantiated with double, float and
Eigen::AutoDiffScalar; its double functions equal the C target's on random states, and its
AutoDiffScalar derivatives equal the CasADi Jacobians."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import sympy as sp

import symdyn
from codegen_helpers import (CXX_COMPILERS, CXX_STRICT, CLibrary, assert_close, compile_shared, derived, eigen_include,
                             outside_strings, states, write)
from conftest import random_chain
from symdyn.dynamics import registry
from symdyn.export import c, context, cpp
from symdyn.export.casadi_export import to_casadi
from test_export_c import bad_robot, call

EIGEN = eigen_include()
pytestmark = [
    pytest.mark.skipif(not CXX_COMPILERS, reason="no C++ compiler (g++ or clang++)"),
    pytest.mark.skipif(EIGEN is None, reason="Eigen 3 headers not found (apt-get install libeigen3-dev)"),
]


def eigen(rows: int, cols: int = 1, scalar: str = "double") -> str:
    return f"Eigen::Matrix<{scalar}, {rows}, {cols}>"


def wrappers(values: dict, header: str) -> str:
    """extern "C" functions `cpp_<function>(const double *inputs..., double *out)` calling the
    header's double instantiation (the overload without f_tip when f_tip is NULL), the result
    stored row-major as the C target does: callable like the C library."""
    lines = [f'#include "{header}"', "", 'extern "C" {']
    for fn in values["functions"]:
        rows, cols = fn["output"]["rows"], fn["output"]["cols"]
        params = ", ".join(f"const double *{a['name']}" for a in fn["inputs"])
        lines.append(f"void cpp_{fn['term']}({params}, double *out)")
        lines.append("{")
        for a in fn["inputs"]:
            lines.append(f"    const {eigen(a['size'])} {a['name']}_ = {eigen(a['size'])}::Map({a['name']} ? {a['name']} : out);")
        call_all = ", ".join(f"{a['name']}_" for a in fn["inputs"])
        call_free = ", ".join(f"{a['name']}_" for a in fn["inputs"] if a["name"] != "f_tip")
        ns = values["namespace"]
        if fn["tip"]:
            lines.append(f"    const {eigen(rows, cols)} r = f_tip ? {ns}::{fn['term']}({call_all}) : {ns}::{fn['term']}({call_free});")
        else:
            lines.append(f"    const {eigen(rows, cols)} r = {ns}::{fn['term']}({call_all});")
        lines.append(f"    for (int i = 0; i < {rows}; ++i)")
        lines.append(f"        for (int j = 0; j < {cols}; ++j)")
        lines.append(f"            out[i * {cols} + j] = r(i, j);")
        lines.append("}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def compile_cpp(files: dict[str, str], folder: Path, cxx: str, sources: dict[str, str], output: str, shared=False,
                optimize="-O2") -> Path:
    """Write `files` and `sources` to `folder` and build `output` from `sources` with `cxx` (strict)."""
    write({**files, **sources}, folder)
    target = folder / output
    flags = ["-shared", "-fPIC"] if shared else []
    command = [cxx, *CXX_STRICT, optimize, *flags, "-I", str(EIGEN), "-I", str(folder), *(str(folder / s) for s in sources), "-o", str(target)]
    run = subprocess.run(command, capture_output=True, text=True)
    assert run.returncode == 0 and not run.stderr, run.stderr[:4000]
    return target


@pytest.fixture(scope="module", params=[pytest.param("ur5_like", marks=pytest.mark.slow), "planar2r"])  # the 6-joint arm in the slow run
def case(request):
    dynamics = derived(request.param)
    return request.param, dynamics, cpp.export(dynamics), cpp.context(dynamics)


def test_one_header_every_function_generic_templates(case):
    name, dynamics, files, values = case
    assert list(files) == [f"{name}_dynamics.hpp"]
    (text,) = files.values()
    assert f"namespace {name} {{" in text and "inline constexpr int dof = " in text
    assert "std::array<std::string_view, dof> joint_names" in text
    for term in registry.TREE_FUNCTIONS:  # every exported function of the registry, whatever it is
        assert re.search(rf"^{re.escape('Eigen::Matrix<Scalar, ')}\d+, \d+> {term}\(", text, re.M), term
    assert [f["term"] for f in values["functions"]] == list(registry.TREE_FUNCTIONS)
    for banned in ("new ", "malloc", "std::vector", "Eigen::Dynamic", "VectorXd", "MatrixXd", "std::sin(", "pow("):
        assert banned not in text
    # the templates know no term: only the generic properties of a function (tip, inputs, output)
    shipped = Path(cpp.__file__).resolve().parent.parent.parent / "templates"
    for template in [shipped / "cpp" / "dynamics.hpp.jinja", shipped / "_macros" / "cpp.jinja",
                     shipped / "matlab" / "function.m.jinja", shipped / "_macros" / "matlab.jinja"]:
        source = template.read_text()
        assert not [t.name for t in registry.REGISTRY if t.name in source], template


AUTODIFF = "Eigen::AutoDiffScalar<Eigen::Matrix<double, 3, 1>>"


def instantiating_program(values: dict, header: str, scalars) -> str:
    """A program calling every function (both overloads of those taking f_tip) with each scalar."""
    ns, n = values["namespace"], values["dof"]
    body = []
    for scalar in scalars:
        body.append("    {")
        body.append(f"        using S = {scalar};")
        for fn in values["functions"]:
            vector = lambda a: f"{eigen(a['size'], 1, 'S')}({eigen(a['size'], 1, 'S')}::Constant(S(0.5)))"  # noqa: E731
            args = ", ".join(vector(a) for a in fn["inputs"])
            free = ", ".join(vector(a) for a in fn["inputs"] if a["name"] != "f_tip")
            body.append(f"        const auto {fn['term']} = {ns}::{fn['term']}({args});")
            body.append(f"        static_cast<void>({fn['term']});")
            if fn["tip"]:
                body.append(f"        static_cast<void>({ns}::{fn['term']}({free}));")
        body.append("    }")
    return "\n".join([
        f'#include "{header}"', "#include <unsupported/Eigen/AutoDiff>", "",
        f"static_assert({ns}::dof == {n}, \"dof\");",
        f"static_assert({ns}::joint_names.size() == {n}, \"joint names\");",
        "int main()", "{", *body, "    return 0;", "}", "",
    ])


@pytest.mark.slow
@pytest.mark.parametrize("cxx", CXX_COMPILERS)
def test_compiles_cleanly_with_double_float_and_autodiff(case, cxx, tmp_path):
    """double and float for both robots; AutoDiffScalar for planar2r here (the UR5's takes 20-30 s
    to compile: the slow test below)."""
    name, dynamics, files, values = case
    scalars = ["double", "float"] + ([AUTODIFF] if name == "planar2r" else [])
    exe = compile_cpp(files, tmp_path, cxx, {"use.cpp": instantiating_program(values, f"{name}_dynamics.hpp", scalars)}, "use")
    assert subprocess.run([str(exe)]).returncode == 0


@pytest.mark.slow
@pytest.mark.parametrize("cxx", CXX_COMPILERS)
def test_ur5_compiles_cleanly_with_autodiff(cxx, tmp_path):
    dynamics = derived("ur5_like")
    values = cpp.context(dynamics)
    source = instantiating_program(values, "ur5_like_dynamics.hpp", [AUTODIFF])
    exe = compile_cpp(cpp.export(dynamics), tmp_path, cxx, {"use.cpp": source}, "use")
    assert subprocess.run([str(exe)]).returncode == 0


@pytest.mark.parametrize("cxx", [cxx if i == 0 else pytest.param(cxx, marks=pytest.mark.slow)
                                 for i, cxx in enumerate(CXX_COMPILERS)])  # the second compiler in the slow run
def test_double_equals_the_c_target(case, cxx, tmp_path_factory):
    name, dynamics, files, values = case
    folder = tmp_path_factory.mktemp(f"cpp_{name}_{cxx.replace('+', 'x')}")
    lib_cpp = CLibrary(compile_cpp(files, folder, cxx, {"wrappers.cpp": wrappers(values, f"{name}_dynamics.hpp")},
                                   "libwrappers.so", shared=True), "cpp", dynamics.robot.dof)
    lib_c = CLibrary(compile_shared(c.export(dynamics), folder, flags=("-O2", f"-D{name.upper()}_LIBM_TRIG")), name,
                     dynamics.robot.dof)  # libm's sines, as the C++ header's std::sin
    rng = np.random.default_rng(11)
    p = rng.uniform(0.5, 2.0, len(dynamics.parameters)) if dynamics.parameters else None
    for q, qd, qdd, tau, f_tip in states(rng, lib_c.n, 10):
        for tip in (None, f_tip):
            state = dict(q=q, qd=qd, qdd=qdd, tau=tau, f_tip=tip)
            for function in context.TREE_FUNCTIONS:
                if function == "tip_wrench" and tip is None:
                    continue  # the one function whose f_tip is not optional
                # the same expressions in the same order: equal to round-off of a few operations
                shape = dynamics.program(function).shape
                assert_close(call(lib_cpp, function, state, p, shape=shape), call(lib_c, function, state, p, shape=shape), rtol=1e-14,
                             what=f"{cxx} {function}")


def autodiff_harness(values: dict, header: str, state: dict) -> str:
    """A program printing, for every function at `state`, each output entry (row-major) with its
    AutoDiffScalar derivatives with respect to all of the function's inputs, stacked in order."""
    ns = values["namespace"]
    number = lambda x: repr(float(x))  # noqa: E731
    lines = [f'#include "{header}"', "#include <cstdio>", "#include <unsupported/Eigen/AutoDiff>", "",
             "int main()", "{"]
    for fn in values["functions"]:
        size = sum(a["size"] for a in fn["inputs"])
        rows, cols = fn["output"]["rows"], fn["output"]["cols"]
        lines.append("    {")
        lines.append(f"        using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, {size}, 1>>;")
        offset, args = 0, []
        for a in fn["inputs"]:
            lines.append(f"        {eigen(a['size'], 1, 'AD')} {a['name']};")
            for i, x in enumerate(state[a["name"]]):
                lines.append(f"        {a['name']}({i}) = AD({number(x)}, {size}, {offset + i});")
            offset += a["size"]
            args.append(a["name"])
        lines.append(f"        const {eigen(rows, cols, 'AD')} r = {ns}::{fn['term']}({', '.join(args)});")
        lines.append(f"        for (int i = 0; i < {rows}; ++i)")
        lines.append(f"            for (int j = 0; j < {cols}; ++j) {{")
        lines.append(f'                std::printf("{fn["term"]} %d %.17g", i * {cols} + j, r(i, j).value());')
        lines.append(f"                for (int k = 0; k < {size}; ++k)")
        lines.append('                    std::printf(" %.17g", r(i, j).derivatives()(k));')
        lines.append('                std::printf("\\n");')
        lines.append("            }")
        lines.append("    }")
    lines += ["    return 0;", "}", ""]
    return "\n".join(lines)


def friction_chain() -> symdyn.Robot:
    """A random 3-joint chain (one prismatic joint) with viscous and asymmetric Coulomb friction
    and geared rotors: sign(qd) and every kind of constant, small enough to compile with
    AutoDiffScalar in a few seconds."""
    robot = random_chain(21, n=3, prismatic=(1,))
    links = [link.replace(viscous=0.2 + 0.1 * i, coulomb_pos=0.3, coulomb_neg=-0.25, motor_inertia=2e-5, gear_ratio=50)
             for i, link in enumerate(robot.links)]
    return robot.replace(name="chain3", links=tuple(links))


@pytest.fixture(scope="module", params=["planar2r", pytest.param("chain3", marks=pytest.mark.slow),
                                                pytest.param("ur5_like", marks=pytest.mark.slow)])
def ad_case(request):
    """The robots of the AutoDiffScalar test: a UR5 takes about a minute to compile (slow)."""
    dynamics = symdyn.derive(friction_chain()) if request.param == "chain3" else derived(request.param)
    return request.param, dynamics, cpp.export(dynamics), cpp.context(dynamics)


def test_autodiff_derivatives_equal_the_casadi_jacobians(ad_case, tmp_path):
    """Eigen::AutoDiffScalar through every function (all inputs seeded, f_tip and p included)
    against casadi.jacobian of symdyn's CasADi functions, on one random state."""
    name, dynamics, files, values = ad_case
    rng = np.random.default_rng(12)
    q, qd, qdd, tau, f_tip = next(states(rng, dynamics.robot.dof, 1))
    state = dict(q=q, qd=qd, qdd=qdd, tau=tau, f_tip=f_tip, p=rng.uniform(0.5, 2.0, len(dynamics.parameters)))
    # clang++ compiles AutoDiffScalar's expression templates two to three times faster than g++
    cxx = "clang++" if "clang++" in CXX_COMPILERS else CXX_COMPILERS[0]
    exe = compile_cpp(files, tmp_path, cxx, {"ad.cpp": autodiff_harness(values, f"{name}_dynamics.hpp", state)}, "ad",
                      optimize="-O0")
    run = subprocess.run([str(exe)], capture_output=True, text=True, check=True)
    printed: dict[str, dict[int, np.ndarray]] = {}
    for line in run.stdout.splitlines():
        term, index, *numbers = line.split()
        printed.setdefault(term, {})[int(index)] = np.array(numbers, float)
    functions = to_casadi(dynamics)
    assert set(printed) == set(registry.TREE_FUNCTIONS)
    for fn in values["functions"]:
        f = functions[fn["term"]]
        assert list(f.name_in()) == [a["name"] for a in fn["inputs"]]
        symbols = [ca.SX.sym(a["name"], a["size"]) for a in fn["inputs"]]
        out = f(*symbols)
        jacobian = ca.Function("J", symbols, [ca.vec(out), ca.jacobian(ca.vec(out), ca.vertcat(*symbols))])
        value, J = (np.array(x) for x in jacobian(*[state[a["name"]] for a in fn["inputs"]]))
        rows, cols = fn["output"]["rows"], fn["output"]["cols"]
        for r in range(rows):
            for col in range(cols):
                got = printed[fn["term"]][r * cols + col]
                k = col * rows + r  # casadi.vec is column-major
                assert_close(got[:1], value[k], rtol=1e-12, what=f"{fn['term']}[{r},{col}] value")
                assert_close(got[1:], J[k], rtol=1e-9, what=f"{fn['term']}[{r},{col}] derivatives")


def test_hostile_names_compile(tmp_path):
    """Robot, joint and parameter names that are C++ keywords, array names or comment breakers."""
    dynamics = symdyn.derive(bad_robot())
    files = cpp.export(dynamics)
    (text,) = files.values()
    text = outside_strings(text)  # the names stand verbatim in joint_names only
    assert "bad name" not in text and "*/ x" not in text and "#define x" not in text
    values = cpp.context(dynamics)
    assert values["namespace"] == "bad_name_define"
    exe = compile_cpp(files, tmp_path, CXX_COMPILERS[0], {"wrappers.cpp": wrappers(values, "bad_name_define_dynamics.hpp"),
                                                          "main.cpp": "int main() { return 0; }\n"}, "bad")
    assert exe.exists()


def test_namespace_keeps_off_reserved_words():
    robot = symdyn.load("planar2r").replace(name="std")
    values = cpp.context(symdyn.derive(robot))
    assert values["namespace"] == "std_" and values["guard"] == "STD_DYNAMICS_HPP"


def test_printer_calls_unqualified_functions_and_the_sign_helper():
    from symdyn.export.printing import code
    from symdyn.programs.program import Program

    x, y = sp.symbols("x y", real=True)
    program = Program("f", (("q", (x,)),), ((y, sp.sin(x) + sp.Abs(x)),), sp.ImmutableMatrix([[sp.sign(x) * y**-2], [sp.sqrt(y)]]))
    printed = code(program, cpp.LANGUAGE, cpp.LOCAL_NAMES)
    assert printed.statements == (("y", "abs(x) + sin(x)", ()),)
    assert [value for *_, value in printed.outputs] == ["detail::sign(x)/(y*y)", "sqrt(y)"]


@pytest.mark.slow
@pytest.mark.parametrize("robot", symdyn.robots.NAMES)
def test_generated_headers_equal_the_generated_c(robot, tmp_path):
    """generated/<robot>/: the checked-in C++ header against the checked-in C, on random states."""
    from symdyn.export.pipeline import generated_dir

    folder = generated_dir() / robot
    files = {p.name: p.read_text() for p in [*(folder / "c").iterdir(), *(folder / "cpp").iterdir()] if p.suffix in (".h", ".c", ".hpp")}
    dynamics = symdyn.derive(symdyn.load(robot))
    values = cpp.context(dynamics)
    lib_cpp = CLibrary(compile_cpp({k: v for k, v in files.items() if k.endswith(".hpp")}, tmp_path, CXX_COMPILERS[0],
                                   {"wrappers.cpp": wrappers(values, f"{robot}_dynamics.hpp")}, "libwrappers.so", shared=True),
                       "cpp", dynamics.robot.nv)
    lib_c = CLibrary(compile_shared({k: v for k, v in files.items() if not k.endswith(".hpp")}, tmp_path,
                                    flags=("-O2", f"-D{robot.upper()}_LIBM_TRIG")), robot, dynamics.robot.nv)  # std::sin's
    rng = np.random.default_rng(13)
    p = rng.uniform(0.5, 2.0, len(dynamics.parameters)) if dynamics.parameters else None
    elastic = len(dynamics.robot.elastic_coordinates())
    motors = {g: rng.normal(size=elastic) * scale for g, scale in (("theta", 50), ("thetad", 20), ("thetadd", 100))}
    for q, qd, qdd, tau, f_tip in states(rng, lib_c.n, 3, nq=dynamics.robot.nq, ntips=len(dynamics.robot.tips)):
        for tip in (None, f_tip):
            state = dict(q=q, qd=qd, qdd=qdd, tau=tau, f_tip=tip, baumgarte=np.array([3.0, 4.0]),  # a closed chain's gains
                         **motors)  # an elastic arm's motor angles
            for function in context.exported(dynamics):  # a floating base leaves some out
                if function == "tip_wrench" and tip is None:
                    continue  # f_tip is not optional there
                shape = dynamics.program(function).shape
                assert_close(call(lib_cpp, function, state, p, shape=shape), call(lib_c, function, state, p, shape=shape), rtol=1e-14, what=function)
