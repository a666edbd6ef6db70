"""``python -m gen.report``: see :mod:`gen.report.cli`."""

import sys

from gen.report.cli import main

sys.exit(main())
