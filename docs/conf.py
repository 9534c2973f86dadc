"""Sphinx configuration: the toolkit's documentation, built by ``make docs``."""

from importlib.metadata import version as _version

project = "transmissibility"
author = "the transmissibility developers"
copyright = "2026, the transmissibility developers"
release = _version("transmissibility")
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "api/generated/*.md"]
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
autosummary_generate = True
autodoc_typehints = "none"  # the numpydoc Parameters sections carry the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
html_theme = "pydata_sphinx_theme"
html_title = "transmissibility"
html_theme_options = {"navigation_depth": 2}
nitpicky = False
