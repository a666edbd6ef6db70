"""Moved to :mod:`sim.cycle_bench`; ``python -m hdl.cycle_bench`` forwards to it."""
import sys
from sim.cycle_bench import main
if __name__ == "__main__":
    sys.exit(main())
