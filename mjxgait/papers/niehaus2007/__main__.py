"""``python -m mjxgait.papers.niehaus2007 [--budget B --out DIR ...]``: ``mjxgait study niehaus2007 ...``."""

import sys

from mjxgait.cli import main

if __name__ == "__main__":
    sys.exit(main(["study", "niehaus2007", *sys.argv[1:]]))
