"""
The PUMA 560's mass matrix in LaTeX
===================================

``symdyn generate puma560 --target latex`` writes the closed forms of the terms, each entry of M
simplified as a trigonometric polynomial (Craig's notation, c2 = cos q2, c23 = cos(q2 + q3)).
Here the report's mass-matrix page is compiled by pdflatex and its first page drawn.
"""

import shutil
import subprocess
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import symdyn
from symdyn.export import latex

dynamics = symdyn.derive(symdyn.load("puma560"), ["M", "G"])
files = latex.export(dynamics)
print(files["puma560_M.tex"][:1200])

# %%
# The fragment compiled on its own page, drawn from the PDF.
folder = Path(tempfile.mkdtemp())
for name, text in files.items():
    (folder / name).write_text(text)
page = ("\\documentclass{article}\\usepackage{amsmath,booktabs,graphicx}\\usepackage[margin=1cm]{geometry}"
        "\\pagestyle{empty}\\begin{document}\\input{puma560_M.tex}\\end{document}\n")
(folder / "page.tex").write_text(page)
subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "page.tex"], cwd=folder, check=True,
               capture_output=True)
subprocess.run(["pdftoppm", "-png", "-r", "110", "-f", "1", "-l", "1", "page.pdf", "page"], cwd=folder, check=True)
image = plt.imread(next(folder.glob("page*.png")))
ink = np.argwhere(image[..., :3].min(axis=2) < 0.9)  # the printed part of the page
(top, left), (bottom, right) = ink.min(axis=0) - 10, ink.max(axis=0) + 10
fig, ax = plt.subplots(figsize=(8, 8 * (bottom - top) / (right - left)))
ax.imshow(image[top:bottom, left:right])
ax.set_axis_off()
shutil.rmtree(folder)
