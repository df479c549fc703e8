"""``python -m ladderjax``: the ``ladderjax`` command line (:func:`ladderjax.cli.main`)."""

from ladderjax.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
