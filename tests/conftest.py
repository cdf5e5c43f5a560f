import sys
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def repo_root():
    """The repository root, put on ``sys.path`` so that ``import symbolic`` works.

    ``symbolic/`` is not installed (only ``suspension_ctrl`` is), and plain ``pytest``
    does not put the working directory on ``sys.path`` (``python -m pytest`` does).
    """
    root = Path(__file__).resolve().parent.parent
    added = str(root) not in sys.path
    if added:
        sys.path.insert(0, str(root))
    yield root
    if added:
        sys.path.remove(str(root))
