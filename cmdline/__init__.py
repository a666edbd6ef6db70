"""Command-line support shared by every ``python -m ...`` of the project.

One place for what each command line needs and none of the libraries may
import: argument types with their ranges (:mod:`cmdline.args`), the parser
whose errors are one ``error: ...`` line with exit status 2 and the wrapper
that turns a :class:`CommandError` or an ``OSError`` into the same
(:mod:`cmdline.errors`), outputs checked before any long work and written
under temporary names, renamed into place only when the command succeeds
(:mod:`cmdline.outputs`), and PNG writing (:mod:`cmdline.png`).
"""

from .errors import EXIT_USAGE, CommandError, ArgumentParser, guarded
from .args import int_in, real_in, size, int_list, name_list, address
from .outputs import Outputs, check_path
from .png import write_png

__all__ = [
    "EXIT_USAGE", "CommandError", "ArgumentParser", "guarded",
    "int_in", "real_in", "size", "int_list", "name_list", "address",
    "Outputs", "check_path", "write_png",
]
