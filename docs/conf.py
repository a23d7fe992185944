"""Sphinx configuration of the airfoil-cosim documentation.

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html`` (after
``python -m pip install '.[docs]'``). The pages are Markdown (MyST); the pages with code cells are
executed during the build (myst-nb) and the validation figures are made by the scripts in
``docs/figures/`` (matplotlib's plot directive), so what the site shows is what this checkout computes.
"""
import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path[:0] = [str(ROOT), str(DOCS / "_ext")]
# The executed pages share one working folder (their FMUs are built there once): a hidden first cell
# of each page changes into it.
RUN_DIR = ROOT / "build" / "docs-run"
RUN_DIR.mkdir(parents=True, exist_ok=True)
os.environ["AFC_DOCS_RUN"] = str(RUN_DIR)

project = "airfoil-cosim"
author = "the airfoil-cosim developers"
copyright = "2026, the airfoil-cosim developers"  # noqa: A001 (Sphinx's name)
release = version = "0.1.0"

extensions = [
    "myst_nb",                          # Markdown pages; code cells executed at build
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",                         # the docstrings are numpydoc
    "sphinx.ext.mathjax",
    "matplotlib.sphinxext.plot_directive",
    "internal_links",                   # docs/_ext: every link inside the site resolves
]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb"}
exclude_patterns = ["_build", "figures/README.md"]
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# Executed pages: always run (no cache: the site shows this checkout's results); a failing cell fails
# the build.
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_execution_show_tb = True
nb_merge_streams = True

# Validation figures: docs/figures/*.py, each runnable on its own (`python docs/figures/NAME.py`).
plot_working_directory = str(ROOT)
plot_include_source = False
plot_html_show_source_link = True
plot_html_show_formats = False
plot_formats = [("png", 110)]
plot_rcparams = {"figure.figsize": (7.0, 4.2), "savefig.bbox": "tight"}

autosummary_generate = True
# Every cross-reference must resolve (-W makes a miss an error); Dask's classes are outside this site.
nitpicky = True
nitpick_ignore = [("py:class", "distributed.LocalCluster"), ("py:class", "distributed.Client")]
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"          # numpydoc's Parameters sections carry types and units
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

html_theme = "furo"
html_title = "airfoil-cosim"
html_static_path = []
