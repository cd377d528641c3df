"""``python -m mjxgait.papers.niehaus2007 run --budget paper --out FILE.npz``: :func:`.study.main`."""

from mjxgait.papers.niehaus2007.study import main

if __name__ == "__main__":
    main()
