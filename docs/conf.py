"""Sphinx configuration of symdyn's documentation site: `python -m sphinx -W --keep-going docs docs/_build`.

Sphinx, because the API reference comes from the docstrings (autodoc) and the command-line
reference from the parser itself (sphinx-argparse), MyST keeps the pages Markdown, and `-W` turns
every warning, a broken reference included, into a failed build. The math is rendered at build
time (imgmath, dvipng), so the site needs no network to show it. The gallery (sphinx-gallery)
executes every example when the site is built: a broken example fails the build.
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.abspath(".."))  # a source checkout documents itself

import symdyn  # noqa: E402

project = "symdyn"
author = "the symdyn developers"
copyright = "the symdyn developers"  # noqa: A001 - Sphinx's name; no year, so builds are reproducible
release = version = symdyn.__version__

extensions = [
    "myst_nb",  # MyST Markdown pages, and the notebooks executed at build time
    "sphinx.ext.autodoc",
    "sphinx.ext.imgmath",
    "sphinxarg.ext",
    "sphinx_gallery.gen_gallery",
]
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
nb_execution_mode = "force"  # every build runs the notebooks and the pages' code cells: a broken one fails it
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_execution_in_temp = True  # the examples write files (samples.csv, ...): into a temporary folder
nb_mime_priority_overrides = [("html", "text/latex", 0)]  # a term's closed form as math, rendered at build time
root_doc = "index"
exclude_patterns = ["_build", "gallery_src/README.md", "gallery/*.ipynb", "**/*.py.md5", "**/*.codeobj.json"]

imgmath_image_format = "png"
imgmath_font_size = 12
# imgmath's template loads anyfontsize (TeX Live's latex-extra); a stand-in in _tex/ serves, the
# math being set at 12 pt, a size the standard fonts have
os.environ["TEXINPUTS"] = os.pathsep.join([os.path.abspath("_tex"), os.environ.get("TEXINPUTS", "")])

autodoc_default_options = {"members": False}
autodoc_typehints = "none"  # the signatures carry them; the docstrings say what the arguments mean
autodoc_docstring_signature = True

html_theme = "furo"
html_title = f"symdyn {release}"
html_last_updated_fmt = None
html_show_sourcelink = False

sphinx_gallery_conf = {
    "examples_dirs": "gallery_src",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "show_memory": False,
    "show_signature": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
}
