"""``python -m mjxgait.papers.hornby2005 [--budget B --out DIR ...]``: ``mjxgait study hornby2005 ...``."""

import sys

from mjxgait.cli import main

if __name__ == "__main__":
    sys.exit(main(["study", "hornby2005", *sys.argv[1:]]))
