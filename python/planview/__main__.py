"""``python -m planview``: the command line (``--cmakedir``, ``--includedir``, ``demo``)."""

from .cli import main

raise SystemExit(main())
