"""``python -m mjxgait.papers.hornby2005 --budget gpu --out FILE``: the study's command line
(:func:`mjxgait.papers.hornby2005.study.main`)."""

from mjxgait.papers.hornby2005.study import main

raise SystemExit(main())
