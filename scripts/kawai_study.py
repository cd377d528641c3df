"""The kawai study's runs from the command line (issue 25): ``mjxgait.papers.kawai.study.main``.

    python scripts/kawai_study.py --budget paper --runs notebooks/kawai_runs.npz --part landscapes
    python scripts/kawai_study.py --budget paper --runs notebooks/kawai_runs.npz --part offline
    python scripts/kawai_study.py --budget paper --runs notebooks/kawai_runs.npz --part live

Each part adds its keys to the runs file (``--part all``: the three in turn); ``--backend native``
forces native MuJoCo (the default ``auto`` picks MJX on a GPU).
"""

from mjxgait.papers.kawai.study import main

if __name__ == "__main__":
    main()
