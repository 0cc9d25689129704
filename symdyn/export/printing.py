"""Shared helpers of the code exporters: safe identifiers, exact numbers, and programs as statements.

A name taken from a robot description (robot, link, joint, parameter) never reaches generated code
as it is: `identifier` turns it into a valid identifier and `Namer` makes the identifiers of one
scope unique and keeps them off a target's reserved words. The math is printed from the program's
IR (`symdyn.programs.ir.Printer` in a target's `ir.Language`: its function names, MATLAB's
element-wise operators): floats repr-exact (the shortest text that reads back to the same double),
integer powers as products (x*x, not pow(x, 2)), every input and intermediate under its identifier.
`code` turns a `Program` into the pieces a template needs: input loads, statements and outputs
(what does not depend on the target, `analysis`, once per program).
"""

from __future__ import annotations

import functools
import keyword
import re
import unicodedata
import weakref
from collections.abc import Iterable
from dataclasses import dataclass

from ..programs import ir, scheduling
from ..programs.program import Program

__all__ = [
    "C_RESERVED",
    "PYTHON_RESERVED",
    "CPP_RESERVED",
    "MATLAB_RESERVED",
    "identifier",
    "Namer",
    "float_text",
    "Load",
    "Code",
    "code",
    "scheduled",
    "analysis",
    "comment_text",
    "python_string",
    "c_string",
    "trig_of_inputs",
    "trig_names",
]

C_RESERVED = frozenset(
    """auto break case char const continue default do double else enum extern float for goto if inline
    int long register restrict return short signed sizeof static struct switch typedef union unsigned
    void volatile while _Bool _Complex _Imaginary bool true false NULL main errno
    sin cos tan asin acos atan atan2 sinh cosh tanh exp log log10 pow sqrt cbrt fabs floor ceil fmod
    hypot fma fmin fmax copysign round trunc""".split()
)

PYTHON_RESERVED = frozenset(keyword.kwlist) | frozenset(keyword.softkwlist) | frozenset(
    "numpy abs min max sum len range float int None True False self print object type".split()
)


# C++17 keywords and alternative tokens, the names the C++ target's code relies on (std, Eigen, the
# template parameter, the math functions it calls unqualified) on top of C's
CPP_RESERVED = C_RESERVED | frozenset(
    """alignas alignof and and_eq asm bitand bitor catch char16_t char32_t class compl concept
    const_cast constexpr decltype delete dynamic_cast explicit export friend mutable namespace new
    noexcept not not_eq nullptr operator or or_eq private protected public reinterpret_cast requires
    static_assert static_cast template this thread_local throw try typeid typename using virtual
    wchar_t xor xor_eq final override std Eigen Scalar detail abs""".split()
)

# MATLAB/Octave keywords and the functions and constants the generated files call or might shadow
MATLAB_RESERVED = frozenset(
    """break case catch classdef continue else elseif end for function global if otherwise parfor
    persistent return spmd switch try while do until unwind_protect unwind_protect_cleanup
    end_try_catch endfunction endif endfor endwhile endswitch
    ans pi eps e i j inf Inf nan NaN NA true false
    sin cos tan asin acos atan atan2 sinh cosh tanh exp log log10 sqrt abs sign power mod rem floor
    ceil round fix min max sum prod zeros ones size numel reshape isempty error nargin nargout
    varargin varargout isrow iscolumn columns rows double single""".split()
)


_PLAIN = re.compile(r"[A-Za-z](?:_?[A-Za-z0-9])*")


def identifier(text: str, fallback: str = "x") -> str:
    """`text` as a valid C and Python identifier: ASCII letters, digits and single underscores, not
    starting with a digit or an underscore (C reserves `_X` and `__`). Empty results give `fallback`."""
    if isinstance(text, str) and _PLAIN.fullmatch(text):  # already one (every intermediate, x12): as it is
        return text
    ascii_text = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode("ascii")
    name = re.sub(r"[^A-Za-z0-9]+", "_", ascii_text).strip("_")
    if not name:
        name = fallback
    if name[0].isdigit():
        name = f"{fallback}_{name}"
    return name


class Namer:
    """Unique identifiers for one scope: each requested name is sanitized; a reserved word gets a
    trailing `_` (`double` -> `double_`), a name already given `_2`, `_3`, ..."""

    def __init__(self, reserved: Iterable[str] = (), fold_case: bool = False):
        self._fold = (lambda s: s.upper()) if fold_case else (lambda s: s)
        self._reserved = {self._fold(r) for r in reserved}
        self._taken: set[str] = set()
        self._given: dict[object, str] = {}

    def __call__(self, key, text: str | None = None, fallback: str = "x") -> str:
        """The identifier of `key` (asked again, the same one); `text` defaults to str(key)."""
        if key in self._given:
            return self._given[key]
        name = identifier(str(key) if text is None else text, fallback)
        if self._fold(name) in self._reserved:
            name += "_"
        base, k = name, 2
        while self._fold(name) in self._taken or self._fold(name) in self._reserved:
            name = f"{base.rstrip('_')}_{k}"
            k += 1
        self._taken.add(self._fold(name))
        self._given[key] = name
        return name


def float_text(value) -> str:
    """The shortest decimal text that reads back as the same IEEE double (repr)."""
    number = float(value)
    if number != number or number in (float("inf"), float("-inf")):
        raise ValueError(f"cannot print the non-finite number {value}")
    return repr(number)


@dataclass(frozen=True)
class Load:
    """One input group of a function: the array's name, its size, and the scalars read from it."""

    group: str
    size: int
    loads: tuple[tuple[str, int], ...]  # (identifier, index)


@dataclass(frozen=True)
class Code:
    """A program as text pieces for a template (all identifiers sanitized, all math printed)."""

    name: str
    doc: str
    inputs: tuple[Load, ...]
    # (identifier, right-hand side, intermediates whose last use this is and that no output needs)
    statements: tuple[tuple[str, str, tuple[str, ...]], ...]
    outputs: tuple[tuple[int, int, int, str], ...]  # (row-major index, row, column, value)
    rows: int
    cols: int
    operations: dict
    # per statement, the outputs that are its identifier alone (`scheduling.stores_after`): a C
    # body stores them right after it, the others after the last statement (`stored_late`)
    stores: tuple[tuple[int, ...], ...]

    @property
    def stored_late(self) -> tuple[tuple[int, int, int, str], ...]:
        """The outputs no statement stores right after itself, in order."""
        early = {entry for entries in self.stores for entry in entries}
        return tuple(o for o in self.outputs if o[0] not in early)


def once_per_object(function):
    """`function(obj)` computed once per live object (by identity, not equality: 1 == 1.0), for
    what every target prints of the same robot or derivation; forgotten when the object is."""
    values: dict[int, object] = {}

    @functools.wraps(function)
    def cached(obj):
        key = id(obj)
        if key not in values:
            values[key] = function(obj)
            try:
                weakref.finalize(obj, values.pop, key, None)
            except TypeError:  # an object without weak references: not kept
                return values.pop(key)
        return values[key]

    return cached


@dataclass(frozen=True)
class _Analysis:
    """What `code` needs of a program whatever the target: the input indices used, the functions
    called, and per assignment the intermediates whose last use it is and that no output needs."""

    used: frozenset
    functions: frozenset
    dead: tuple[tuple[ir.Node, ...], ...]
    names: dict | None  # node index -> identifier of the inputs and intermediates, None if two share one
    dead_names: tuple | None  # `dead` under `names` (what every target's statements list), None with it


_ANALYSES: "weakref.WeakKeyDictionary[ir.Program, _Analysis]" = weakref.WeakKeyDictionary()


def analysis(program: ir.Program) -> _Analysis:
    """`_Analysis` of `program`, once per program for all the code targets (`ir.reads`)."""
    hit = _ANALYSES.get(program)
    if hit is not None:
        return hit
    used, functions, last = ir.reads(program)
    dead: list[list[ir.Node]] = [[] for _ in program.assignments]
    for v in program.assignments:
        position = last.get(v.index)
        if position is not None and position < len(program.assignments):
            dead[position].append(v)
    names = {s.index: identifier(s.a) for _, nodes in program.inputs for s in nodes}
    names.update((v.index, identifier(v.a)) for v in program.assignments)
    unique = len(set(names.values())) == len(names) == sum(len(n) for _, n in program.inputs) + len(program.assignments)
    dead_names = tuple(tuple(names[x.index] for x in d) for d in dead) if unique else None
    hit = _Analysis(used, functions, tuple(tuple(d) for d in dead), names if unique else None, dead_names)
    _ANALYSES[program] = hit
    return hit


# The languages differ in their functions' names and in the operators of products and quotients
# (MATLAB's `.*` and `./`): a program is printed once for all of them in `_SHARED`, whose functions
# and those two operators are private-use characters (identifiers are ASCII), then translated per
# language. A power above 8 (each language's own text) marks the print as not shared.
_SENTINELS = {f: chr(0xE000 + k) for k, f in enumerate(ir.FUNCTIONS)}
_TIMES, _OVER, _POWER = chr(0xE0FD), chr(0xE0FE), chr(0xE0FF)
_SHARED = ir.Language("shared", _SENTINELS, times=_TIMES, over=_OVER, power=_POWER + "{0}{1}")
_TEXTS: "weakref.WeakKeyDictionary[ir.Program, dict]" = weakref.WeakKeyDictionary()


def _texts(p: ir.Program, names: dict[int, str], language: ir.Language) -> tuple[list[str], list[str]]:
    """The right-hand sides of `p`'s assignments and its outputs (row-major) in `language`."""
    def printed(lang):
        printer = ir.Printer(p.graph, names, lang, schedule=True)
        return ([printer.assignment(v) for v in p.assignments],
                [printer.expr(x) for row in p.outputs for x in row])

    if language.exact:
        return printed(language)
    key = tuple(names[s.index] for _, nodes in p.inputs for s in nodes) + tuple(names[v.index] for v in p.assignments)
    shared = _TEXTS.setdefault(p, {})
    hit = shared.get(key)
    if hit is None:  # the texts joined by newlines (which no text holds), translated at once per language
        statements, outputs = printed(_SHARED)
        text = "\n".join(statements + outputs)
        hit = shared[key] = (None if _POWER in text else text, len(statements), len(statements) + len(outputs))
    text, count, total = hit
    if text is None:
        return printed(language)
    if not total:
        return [], []
    for f, c in _SENTINELS.items():
        if c in text:
            text = text.replace(c, language.functions[f])
    lines = text.replace(_TIMES, language.times).replace(_OVER, language.over).split("\n")
    return lines[:count], lines[count:]


def code(program: Program, language: ir.Language, reserved: Iterable[str]) -> Code:
    """Print `program` in `language`: every input and intermediate gets a unique identifier kept
    off `reserved` (input groups' array names should be in it)."""
    p = scheduled(program.ir)
    facts = analysis(p)
    reserved = reserved if isinstance(reserved, (set, frozenset)) else set(reserved)
    if facts.names is not None and reserved.isdisjoint(facts.names.values()):
        names = facts.names  # what the Namer gives when no identifier is reserved or taken twice
    else:
        namer = Namer(reserved)
        names = {}
        for _, nodes in p.inputs:
            for s in nodes:
                names[s.index] = namer(s.index, s.a)
        for v in p.assignments:
            names[v.index] = namer(v.index, v.a)
    values, results = _texts(p, names, language)
    loads = tuple(
        Load(group, len(nodes), tuple((names[s.index], i) for i, s in enumerate(nodes) if s.index in facts.used))
        for group, nodes in p.inputs
    )
    dead = (facts.dead_names if names is facts.names
            else tuple(tuple(names[x.index] for x in d) for d in facts.dead))
    statements = tuple((names[v.index], value, d) for v, value, d in zip(p.assignments, values, dead))
    rows, cols = p.shape
    outputs = tuple((r * cols + c, r, c, results[r * cols + c]) for r in range(rows) for c in range(cols))
    return Code(program.name, program.doc, loads, statements, outputs, rows, cols, program.operations(),
                scheduling.stores_after(p))


_SCHEDULED: "weakref.WeakKeyDictionary[ir.Program, ir.Program]" = weakref.WeakKeyDictionary()


def scheduled(p: ir.Program) -> ir.Program:
    """`p` in the register-pressure order (`scheduling.register_order`), once per program for every
    printed target (their texts are one print)."""
    hit = _SCHEDULED.get(p)
    if hit is None:  # () when p keeps its order (a value holding its key would keep it alive)
        ordered = scheduling.register_order(p)
        hit = _SCHEDULED[p] = () if ordered is p else (ordered,)
    return hit[0] if hit else p


def _quoted(codes, escaped: str, other) -> str:
    """A double-quoted literal of the character or byte `codes`: printable ASCII as is but the
    characters of `escaped` after a backslash, every other code as `other(code)` writes it."""
    out = []
    for code in codes:
        ch = chr(code)
        out.append("\\" + ch if ch in escaped else ch if 0x20 <= code < 0x7F else other(code))
    return '"' + "".join(out) + '"'


def python_string(text: str) -> str:
    """`text` as a Python string literal in double quotes, ASCII only: `"` and `\\` escaped, every
    other character outside printable ASCII as \\x, \\u or \\U (a model file's name, verbatim)."""
    return _quoted(map(ord, str(text)), '"\\',
                   lambda o: f"\\x{o:02x}" if o < 0x100 else f"\\u{o:04x}" if o < 0x10000 else f"\\U{o:08x}")


def c_string(text: str) -> str:
    """`text` as a C99 (and C++) string literal of its UTF-8: `"`, `\\` and `?` (no trigraphs)
    escaped, every byte outside printable ASCII in three-digit octal."""
    return _quoted(str(text).encode("utf-8"), '"\\?', lambda byte: f"\\{byte:03o}")


def comment_text(text: str) -> str:
    """`text` safe inside a C block comment and a Python docstring: one line, no comment delimiter,
    no triple quote, no backslash."""
    text = " ".join(str(text).split())
    return text.replace("*/", "* /").replace("/*", "/ *").replace('"""', "'''").replace("\\", "/")


_WORD = re.compile(r"[A-Za-z_]\w*")


def _trig_statements(code: Code, language: ir.Language) -> tuple[dict, dict, list]:
    """The loads (identifier -> group, size, index), the angles (load -> [sine, cosine]
    identifiers) and the names of `trig_of_inputs`."""
    loads = {name: (group.group, group.size, index) for group in code.inputs for name, index in group.loads}
    pattern = re.compile(r"(%s|%s)\((\w+)\)" % (re.escape(language.functions["sin"]), re.escape(language.functions["cos"])))
    which = {language.functions["sin"]: 0, language.functions["cos"]: 1}
    angles: dict[str, list] = {}
    names = []
    for name, value, _ in code.statements:
        match = pattern.fullmatch(value)
        if match and match.group(2) in loads:
            angles.setdefault(match.group(2), [None, None])[which[match.group(1)]] = name
            names.append(name)
    return loads, angles, names


def trig_names(code: Code, language: ir.Language) -> list[str]:
    """`trig_of_inputs(code, language)["names"]`, without reading the other statements."""
    return _trig_statements(code, language)[2]


def trig_of_inputs(code: Code, language: ir.Language) -> dict:
    """The statements of `code` that are the sine or cosine of an input, which the batched
    targets compute apart from the rest: `angles` lists the inputs they read, in order, as (group,
    group size, index, the load's identifier, identifier of the sine or None, of the cosine or
    None); `names` the statements' identifiers in program order; `hoisted` those and the loads only
    they read.

    The C `_batch` functions compute them per block of states ahead of the body, with the source's
    branch-free sincos, so that both loops vectorize; the scalar functions compute them by
    `<prefix>_trig_all` (that sincos for all of a function's angles at once; libm's under
    `<PREFIX>_LIBM_TRIG`). The JAX module materializes
    them in one array (XLA otherwise fuses them into every output's kernel and computes each
    several times)."""
    loads, angles, names = _trig_statements(code, language)
    texts = [value for name, value, _ in code.statements if name not in names] + [v for *_, v in code.outputs]
    read = set(_WORD.findall(" ".join(texts)))
    return dict(angles=[(*loads[load], load, sin, cos) for load, (sin, cos) in angles.items()], names=names,
                hoisted=set(names) | {n for n in loads if n not in read})
