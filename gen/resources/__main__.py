"""``python -m gen.resources``: see :mod:`gen.resources.cli`."""

import sys

from gen.resources.cli import main

sys.exit(main())
