"""The documentation site (docs/conf.py): built by Sphinx with warnings as errors, the gallery's
examples, the notebook and the code cells of the getting-started and guides pages (the README's
former examples) executed, then its pages opened in a headless Chromium (Debian's `chromium`): they load
without script errors, every image (the math, rendered at build time; the gallery's figures)
decodes, and the index, an API page and a gallery page show what they should.

Skipped without the docs extra (`pip install -e '.[docs]'`) or without latex and dvipng; the browser
part without Chromium.
"""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cli_helpers import REPO

pytest.importorskip("sphinx")
pytest.importorskip("myst_parser")
pytest.importorskip("myst_nb")
pytest.importorskip("sphinx_gallery")
pytest.importorskip("sphinxarg")
pytestmark = [pytest.mark.skipif(shutil.which("latex") is None or shutil.which("dvipng") is None,
                                 reason="the site's math needs latex and Debian's dvipng"),
              pytest.mark.slow]  # the build executes the gallery: half a minute, in CI's slow step

# run in the page after it loads: how many images, which did not decode, and the script errors
PROBE = """<script>
const errors = [];
window.addEventListener('error', event => errors.push(String(event.message)));
window.addEventListener('load', () => {
  const broken = [...document.images].filter(i => !i.complete || i.naturalWidth === 0).map(i => i.getAttribute('src'));
  document.body.setAttribute('data-probe', JSON.stringify({images: document.images.length, broken, errors}));
});
</script>"""


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site built from a copy of docs/ (the gallery writes beside its sources) into `html/`."""
    root = tmp_path_factory.mktemp("site")
    shutil.copytree(REPO / "docs", root / "docs", ignore=shutil.ignore_patterns("_build", "gallery", "sg_execution_times.rst"))
    shutil.copy(REPO / "README.md", root / "README.md")
    run = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", "docs", "html"],
                         cwd=root, capture_output=True, text=True, timeout=900, check=False)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return root / "html"


def test_the_site_builds_with_every_page_and_the_gallery_executed(site):
    for page in ("index", "getting-started", "guides", "concepts", "mjcf", "templates", "reference/api", "reference/cli",
                 "gallery/index"):
        assert (site / f"{page}.html").is_file(), page
    api = (site / "reference" / "api.html").read_text()
    for name in ("symdyn.load", "symdyn.derive", "symdyn.identify", "symdyn.Robot", "symdyn.Dynamics"):
        assert f'id="{name}"' in api, name
    cli = html.unescape(re.sub(r"<[^>]+>", "", (site / "reference" / "cli.html").read_text()))
    assert "--target" in cli and "--tip" in cli and "simulate" in cli
    for example in ("plot_1_mass_matrix_in_latex", "plot_2_simulation", "plot_3_identification", "plot_4_generated_c"):
        assert (site / "gallery" / f"{example}.html").is_file(), example
    assert (site / "_images" / "sphx_glr_plot_2_simulation_001.png").stat().st_size > 10_000
    text = html.unescape(re.sub(r"<[^>]+>", "", (site / "gallery" / "plot_4_generated_c.html").read_text()))
    assert "void planar2r_mass_matrix(" in text  # the generated C, printed by the executed example
    notebook = (site / "notebooks" / "jupyter.html").read_text()  # executed: the displays of a Robot, a Dynamics, a term
    assert "<td>joint1</td><td>revolute</td>" in notebook and "<td>mass_matrix</td>" in notebook
    assert 'alt="\\displaystyle \\operatorname{mass\\_matrix}(q, p) = \\left[\\begin{matrix}l_{1}^{2} m_{1}' in notebook
    assert "too long to read here" in notebook  # the PUMA's M
    started = html.unescape(re.sub(r"<[^>]+>", " ", (site / "getting-started.html").read_text()))
    assert "l2**2*m2" in started and "[[2.5685" in started  # the examples ran: their outputs are on the page
    guides = html.unescape(re.sub(r"<[^>]+>", " ", (site / "guides.html").read_text()))
    assert "58 (ZZ1R, Fv1, Fc1)" in guides and "(10000, 6)" in guides
    index = (site / "index.html").read_text()
    (math,) = re.findall(r'<img src="(_images/math/[0-9a-f]+\.png)" alt="\\tau = M\(q\)', index)
    assert (site / math).stat().st_size > 500


@pytest.mark.skipif(shutil.which("chromium") is None, reason="Debian's chromium is not installed")
@pytest.mark.parametrize("page", ["index", "reference/api", "gallery/plot_2_simulation", "notebooks/jupyter"])
def test_pages_load_in_a_browser_with_their_math_and_figures(site, page, tmp_path):
    source = site / f"{page}.html"
    probe = source.with_name(f"probe_{source.name}")  # beside the page: the same relative links
    probe.write_text(source.read_text().replace("</body>", PROBE + "</body>"))
    run = subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                          "--disable-background-networking", "--disable-component-update", "--disable-sync",
                          f"--user-data-dir={tmp_path / 'profile'}", "--allow-file-access-from-files",
                          "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                         capture_output=True, text=True, timeout=120, check=False)
    probe.unlink()
    assert run.returncode == 0, run.stderr[-2000:]
    (found,) = re.findall(r'data-probe="([^"]*)"', run.stdout)
    result = json.loads(html.unescape(found))
    assert result["broken"] == [] and result["errors"] == [], result
    assert result["images"] >= {"index": 1, "reference/api": 0, "gallery/plot_2_simulation": 1, "notebooks/jupyter": 3}[page], result
    text = html.unescape(re.sub(r"<[^>]+>", " ", run.stdout))
    expected = {"index": "How-to guides", "reference/api": "symdyn.derive", "gallery/plot_2_simulation": "energy imbalance",
                "notebooks/jupyter": "each term displays its closed form"}
    assert expected[page] in text
