"""Closed forms for reading: `simplify` (entry by entry as trigonometric polynomials), approximate
models, the model's tables and the text of `symdyn show`.
"""
