"""Sphinx configuration of the fdm documentation.

Build (from the checkout root):

    .venv/bin/pip install -e '.[docs]'
    .venv/bin/sphinx-build -W -b html docs docs/_build/html      # the site
    .venv/bin/sphinx-build -W -b doctest docs docs/_build/doctest  # its examples, run

Four pages are generated at every build into ``docs/_generated/`` (not committed) from the
code itself, so that they cannot drift from it: the CLI reference from `fdm.cli.parser`, the
file-format reference from `fdm.options`, the table of named particle descriptions from
`fdm.description.DESCRIPTIONS`, and "Choosing settings for an accuracy" from the stored
report data (`reporting.pages.settings_guide`, the same call as ``fdm report settings``).
"""
from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, HERE)

project = "fdm"
author = "the fdm developers"
copyright = "2026, the fdm developers"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_ivar = True
# `name` in the docstrings is the project's convention for a code name, not a cross-reference
default_role = "code"

doctest_global_setup = "import fdm"

html_theme = "alabaster"
html_title = "fdm: rigid disks in Stokes flow on a fixed grid"
html_static_path = []


def _generate(app):
    from generate import write_generated

    write_generated(os.path.join(HERE, "_generated"))


def setup(app):
    app.connect("builder-inited", _generate)
