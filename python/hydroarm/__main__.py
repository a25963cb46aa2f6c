"""``python -m hydroarm …``: the same as the ``hydroarm`` command."""

from .cli import main

raise SystemExit(main())
