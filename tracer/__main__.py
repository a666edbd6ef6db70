"""``python -m tracer``: see :mod:`tracer.cli`."""

import sys

from tracer.cli import main

sys.exit(main())
