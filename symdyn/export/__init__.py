"""Exporters: one module per target (C, C++, NumPy, MATLAB, CasADi, LaTeX), the one Jinja environment, the
manifest, the in-memory runtimes, and `pipeline` (generate_files, write_folder, regenerate `generated/`).

Exporters consume `Program`s and closed forms; they never re-run the recursion. Templates shape the
files, printers produce the math: the code targets' from the programs' IR (`symdyn.programs.ir.Printer`
in each target's `Language`), CasADi's graphs from its nodes, LaTeX's from SymPy (closed forms).
"""
