"""The niehaus2007 docs page's results block from a study folder (:func:`.analysis.folder_results`): every claim
of ``study.CLAIMS`` judged on the study layer; run from the repository root, so the block names the folders as given.

    python scripts/niehaus2007_results.py FOLDER [CLAIM1_FOLDER] [--write]

Prints the block; ``--write`` puts it into docs/papers/niehaus2007.md between its markers (what
tests/test_niehaus2007_study.py::test_docs_page_holds_the_generated_results_block checks). It walks each forward
seed's robust best once (native, noise-free, about 10 s) for claim 2c's speed.
"""

from __future__ import annotations

import pathlib
import sys

from mjxgait.papers.niehaus2007 import analysis

PAGE = pathlib.Path("docs/papers/niehaus2007.md")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    write = "--write" in argv
    args = [a for a in argv if a != "--write"]
    if not 1 <= len(args) <= 2:
        raise SystemExit(__doc__)
    block = analysis.folder_results(args[0], args[1] if len(args) > 1 else None)
    if write:
        PAGE.write_text(analysis.replace_results_block(PAGE.read_text(), block))
        print(f"wrote the results block of {args[0]} into {PAGE}")
    else:
        print(block)


if __name__ == "__main__":
    main()
