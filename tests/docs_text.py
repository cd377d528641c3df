"""The documentation pages' text for the tests that check what a page quotes (a helper module, not a
test file): a paper's results block, claims and numbers live on its page, ``docs/papers/PAPER.md``."""

import pathlib

DOCS = pathlib.Path(__file__).resolve().parent.parent / "docs"


def page(name: str) -> str:
    """The Markdown source of ``docs/NAME.md``, e.g. ``page("papers/kawai")``."""
    path = DOCS / f"{name}.md"
    if not path.is_file():
        raise FileNotFoundError(f"no documentation page {path}")
    return path.read_text()
