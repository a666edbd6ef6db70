"""``python -m gen.sweep``: the resource sweep, kept under its old name.

The sweep lives in :mod:`gen.resources.resource_sweep` (synthesis over W, s,
fill and lanes); it is not the image-quality study's grid
(:mod:`gen.report.study_points`).
"""

import sys

from gen.resources.resource_sweep import *  # noqa: F401,F403 - the old module's names
from gen.resources.resource_sweep import __all__, main  # noqa: F401

if __name__ == "__main__":
    sys.exit(main())
