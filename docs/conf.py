"""Sphinx configuration of the pysed documentation (`make docs`: Doxygen XML, then this, warnings as errors)."""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "_ext"))

import pysed  # noqa: E402  (the installed package: the API reference is built from it)

project = "pysed"
author = "the pysed developers"
copyright = "2026, the pysed developers"
version = release = pysed.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "myst_parser",
    "breathe",
    "pysed_docs",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
myst_enable_extensions = ["colon_fence"]  # equations are plain text: the pages need no script from the web
myst_heading_anchors = 3
exclude_patterns = ["_build", "examples"]
html_theme = "alabaster"
html_theme_options = {"description": "grain-resolved sediment transport", "fixed_sidebar": True}
html_static_path = []

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "undoc-members": False}
napoleon_numpy_docstring = True
nitpicky = False

breathe_projects = {"libsed": os.environ.get("PYSED_DOXYGEN_XML", os.path.join(HERE, "_build", "doxygen", "xml"))}
breathe_default_project = "libsed"
breathe_domain_by_extension = {"hpp": "cpp"}
