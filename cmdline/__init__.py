"""Command-line support shared by every ``python -m ...`` of the project.

One place for what each command line needs and none of the libraries may
import: argument types with their ranges (:mod:`cmdline.args`), the parser
whose errors are one ``error: ...`` line with exit status 2 and the wrapper
that turns a :class:`CommandError` or an ``OSError`` into the same
(:mod:`cmdline.errors`; Ctrl-C is the one line ``interrupted``, exit status
130), inputs checked before any long work (:mod:`cmdline.inputs`), outputs
checked before it (two outputs on one path included) and written under
temporary names, renamed into place only when the command succeeds
(:mod:`cmdline.outputs`), and PNG writing (:mod:`cmdline.png`).
"""

from .errors import (EXIT_INTERRUPTED, EXIT_USAGE, CommandError, ArgumentParser, guarded,
                     ignore_interrupts)
from .args import int_in, real_in, size, size_list, int_list, name_list, address, endpoint
from .inputs import check_reachable, read_json
from .outputs import Outputs, check_path, replacing
from .png import write_png

__all__ = [
    "EXIT_USAGE", "EXIT_INTERRUPTED", "CommandError", "ArgumentParser", "guarded",
    "ignore_interrupts",
    "int_in", "real_in", "size", "size_list", "int_list", "name_list", "address", "endpoint",
    "check_reachable", "read_json", "Outputs", "check_path", "replacing", "write_png",
]
