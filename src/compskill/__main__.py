"""``python -m compskill``: the ``compskill`` command."""

from compskill.cli import main

raise SystemExit(main())
