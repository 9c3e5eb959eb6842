"""Sphinx configuration of the dobadrc documentation.

Build (warnings are errors): ``sphinx-build -W -b html docs docs/_build/html`` after
``pip install -e '.[docs]'``.  The gallery (``examples/plot_*.py``) is executed by
sphinx-gallery at every build, so a broken example fails the build; the configuration file
reference (``guide/config_reference``) is generated from the schema the parsers use.
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

import dobadrc  # noqa: E402

project = "dobadrc"
author = "the dobadrc developers"
copyright = "2026, the dobadrc developers"  # noqa: A001
version = release = dobadrc.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "config_reference",
]

templates_path = ["_templates"]
exclude_patterns = ["_build", "**/sg_execution_times.rst"]
root_doc = "index"
default_role = "literal"
nitpicky = False

# autodoc / autosummary: one page per public name, generated at build time
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": False}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks = set()

#: the gallery's scripts (the repository's examples/); a test building a copy of docs/
#: elsewhere points here with DOBADRC_EXAMPLES
EXAMPLES = os.environ.get(
    "DOBADRC_EXAMPLES", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples")
)

sphinx_gallery_conf = {
    "examples_dirs": EXAMPLES,
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"plot_",
    "ignore_pattern": r"__init__\.py",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "show_memory": False,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "write_computation_times": True,
}

html_theme = "pydata_sphinx_theme"
html_title = f"dobadrc {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_static_path = []
html_show_sourcelink = False
