"""Sphinx configuration of the mjxgait documentation (``make docs``).

Pages are MyST Markdown; the committed notebooks (``notebooks/*.ipynb``) are rendered from their stored
outputs by myst-nb, never executed. Before the build this file generates, under ``docs/`` (ignored by git):

- ``notebooks/``: copies of the committed notebooks (Sphinx reads sources inside ``docs/`` only);
- ``_generated/figures/``: every figure a notebook stores, one file each, and ``NAME.md`` per notebook
  (each figure with the heading of its notebook section as caption), included by the paper pages;
- ``_generated/cli.md``: ``--help`` of the ``mjxgait`` command and of each subcommand, from the parser
  in ``mjxgait/cli.py``;
- ``api.rst``: the API reference, every public module of the package; ``api/``: a page per module
  (autosummary, from the docstrings).
"""

import argparse
import base64
import io
import os
import pathlib
import re
import shutil
import sys

DOCS = pathlib.Path(__file__).resolve().parent
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MUJOCO_GL", "egl")

project = "mjxgait"
author = "the mjxgait authors"
copyright = "the mjxgait authors"  # noqa: A001 (Sphinx's name)

extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.autosummary"]
exclude_patterns = ["_build", "**.ipynb_checkpoints", "_generated/**"]
templates_path = ["_templates"]
html_theme = "furo"
html_title = "mjxgait"

nb_execution_mode = "off"  # the notebooks' stored outputs, as committed
myst_heading_anchors = 3  # GitHub-style anchors (#the-pipeline) for headings down to ###
myst_enable_extensions = ["colon_fence"]
# a docstring's :mod:`claims` names both mjxgait.study.claims and mjxgait.papers.kawai.claims: Sphinx links
# the first and says so; every other warning (a missing page, a broken link or anchor) fails the build
suppress_warnings = ["ref.python"]

autosummary_generate = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # signatures as written; the docstrings say the shapes and units
autodoc_mock_imports = ["ray"]


def _copy_notebooks() -> list[pathlib.Path]:
    """The committed notebooks, copied under ``docs/notebooks/`` (stale copies removed)."""
    out = DOCS / "notebooks"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    copies = []
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        copies.append(pathlib.Path(shutil.copy2(nb, out / nb.name)))
    return copies


def _figures(notebook: pathlib.Path) -> str:
    """Every stored figure of ``notebook`` written to ``_generated/figures/`` and a Markdown block showing
    them in order, each captioned by the heading of the notebook section it belongs to."""
    import nbformat

    nb = nbformat.read(notebook, as_version=4)
    figures = GENERATED / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    heading, k, blocks = notebook.stem, 0, []
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("#"):
                    heading = line.lstrip("#").strip()
        for output in cell.get("outputs", []):
            for mime, ext in (("image/png", "png"), ("image/gif", "gif")):
                if mime in output.get("data", {}):
                    k += 1
                    name = f"{notebook.stem}-{k}.{ext}"
                    (figures / name).write_bytes(base64.b64decode(output["data"][mime]))
                    blocks.append(f":::{{figure}} /_generated/figures/{name}\n:alt: {heading}\n\n"
                                  f"{heading} (`notebooks/{notebook.name}`)\n:::\n")
    return "\n".join(blocks) if blocks else f"`notebooks/{notebook.name}` stores no figure.\n"


def _cli_reference() -> str:
    """``--help`` of ``mjxgait`` and of each subcommand, as the parser prints it (100 columns)."""
    os.environ["COLUMNS"] = "100"
    from mjxgait.cli import _parser

    parser = _parser()
    parts = ["## mjxgait\n", "```text", parser.format_help().rstrip(), "```\n"]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                parts += [f"## mjxgait {name}\n", "```text", sub.format_help().rstrip(), "```\n"]
    return "\n".join(parts)


API_INTRO = """API reference
=============

Generated from the docstrings by autosummary: one page per module of the package. The pipeline's
names are re-exported at the top level (``mg.run``, ``mg.ParamSpace``, ``mg.Problem``, ...); each is
documented in the module that defines it. A docstring that is not valid reStructuredText is shown
as written.

"""


def _api_list() -> str:
    """The API reference page: the autosummary of every public module of the package, one page each."""
    import pkgutil

    import mjxgait

    names = ["mjxgait"] + sorted(m.name for m in pkgutil.walk_packages(mjxgait.__path__, "mjxgait.")
                                 if not any(part.startswith("_") for part in m.name.split(".")))
    return API_INTRO + ".. autosummary::\n   :toctree: api\n\n" + "".join(f"   {name}\n" for name in names)


def _generate() -> None:
    shutil.rmtree(GENERATED, ignore_errors=True)
    GENERATED.mkdir()
    for copy in _copy_notebooks():
        (GENERATED / f"{copy.stem}.md").write_text(_figures(copy))
    (GENERATED / "cli.md").write_text(_cli_reference())
    (DOCS / "api.rst").write_text(_api_list())


_generate()


# --- docstrings that are not valid reStructuredText are shown verbatim ---------------------------------

_ROLE = re.compile(r":(?:py:)?[a-z]+:`([^`]*)`")


def _rst_problems(text: str) -> bool:
    """Whether docutils reports a warning or error for ``text`` (Sphinx roles replaced by literals)."""
    from docutils.core import publish_doctree

    probe = _ROLE.sub(lambda m: f"``{m.group(1).lstrip('~')}``", text)
    stream = io.StringIO()
    publish_doctree(probe, settings_overrides={"report_level": 2, "halt_level": 5, "warning_stream": stream})
    return bool(stream.getvalue())


def _verbatim_if_invalid(app, what, name, obj, options, lines) -> None:
    """A docstring docutils cannot parse cleanly becomes a literal block (its text unchanged), so that
    ``-W`` fails only on the site's own pages, not on a docstring's plain-text layout."""
    if lines and _rst_problems("\n".join(lines)):
        lines[:] = ["::", ""] + ["    " + line for line in lines]


def setup(app):
    app.connect("autodoc-process-docstring", _verbatim_if_invalid)
