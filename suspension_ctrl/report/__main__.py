"""``python -m suspension_ctrl.report --output DIR``."""

import sys

from suspension_ctrl.report import main

sys.exit(main())
