"""``python -m formal``: run the formal checks (see :mod:`formal.runner`)."""

import sys

from .runner import main

__all__ = []

sys.exit(main())
