"""What Jupyter shows: a `Robot` as its tables, a `Dynamics` as its terms, a term (a `Program`) as its
closed form, or as its size and operation count when that is too long to read.

`Robot._repr_html_` and `Dynamics._repr_html_` call `robot_html` and `dynamics_html` here (on call:
the model and dynamics layers never load this one by themselves); `Program._repr_latex_` is
`program_latex`'s work for a program alone. Every name comes from a model file: it is escaped
(`html.escape`, `latex_text`), never markup.
"""

from __future__ import annotations

import html

import sympy as sp

from .tables import Table, model_tables

__all__ = ["robot_html", "dynamics_html", "table_html"]



def _cell(value) -> str:
    if isinstance(value, tuple):
        return html.escape("(" + ", ".join(sp.sstr(v) for v in value) + ")" if value else "-")
    return html.escape(value if isinstance(value, str) else sp.sstr(value))


def table_html(table: Table) -> str:
    """One table of `symdyn.closed_forms.tables` as an HTML table, its title and note as a caption."""
    head = "".join(f"<th>{html.escape(c.text)}</th>" for c in table.columns)
    rows = "".join("<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in row) + "</tr>" for row in table.rows)
    note = f" ({html.escape(table.note)})" if table.note else ""
    return (f"<table><caption style='text-align:left'><b>{html.escape(table.title)}</b>{note}</caption>"
            f"<thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")


def robot_html(robot) -> str:
    """The robot as `symdyn show` prints it: its line, the joint table, the inertial table and the
    drives (when not all defaults)."""
    tables = [t for t in model_tables(robot) if not t.trivial]
    return f"<p>{html.escape(repr(robot))}</p>" + "".join(table_html(t) for t in tables)


def dynamics_html(dynamics) -> str:
    """The derived terms: letter, function, size, operations (mul, add, functions) and the seconds it took."""
    from ..dynamics import registry

    rows = []
    for name, program in dynamics.programs.items():
        rows_, cols = program.shape
        ops = program.operations()
        seconds = dynamics.seconds.get(name)
        cells = (registry.term(name).letter, program.name, f"{rows_} x {cols}", ops["mul"], ops["add"], ops["fn"],
                 f"{seconds:.2f}" if seconds is not None else "")
        rows.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
    head = "".join(f"<th>{h}</th>" for h in ("term", "function", "size", "mul", "add", "fn", "s"))
    robot = dynamics.robot
    title = (f"Dynamics of {robot.name!r}: {robot.dof} joints, method {dynamics.method!r}; "
             "each term displays its closed form (dynamics.M, dynamics['G'], ...)")
    return (f"<table><caption style='text-align:left'>{html.escape(title)}</caption><thead><tr>{head}</tr></thead>"
            f"<tbody>{''.join(rows)}</tbody></table>")
