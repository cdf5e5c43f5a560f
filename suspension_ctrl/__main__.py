"""``python -m suspension_ctrl``: the command line."""

from suspension_ctrl.cli import main

raise SystemExit(main())
