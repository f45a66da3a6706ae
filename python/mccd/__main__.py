"""``python -m mccd``: the same command line as the ``mccd`` console script."""

from mccd.cli import main

raise SystemExit(main())
