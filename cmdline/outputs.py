"""Output paths of a command: checked before any long work, written all or nothing.

A command declares its outputs first (:meth:`Outputs.file`,
:meth:`Outputs.folder`); each is checked at once (also against the outputs declared
before it: two outputs of one path, or a file output where an output folder goes, are
refused as a clash), and a hidden staging folder
is made in the nearest existing folder above it, which proves it writable.
The work then writes every file under its staged name (:meth:`Outputs.stage`),
and :meth:`Outputs.commit` renames them all into place at the end. When the
command fails or is interrupted before that, the staging folders are removed:
nothing is left behind, no folder is created.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from .errors import CommandError

__all__ = ["Outputs", "check_path", "replacing"]

_STAGE_PREFIX = ".interpix-staging-"


def _nearest_folder(path: Path, flag: str, shown: str) -> Path:
    """The nearest existing ancestor of ``path`` (``path`` itself excluded); it must be a folder."""
    for q in path.parents:
        if q.exists():
            if not q.is_dir():
                raise CommandError(f"{flag} {shown}: {q} is a file, not a folder")
            return q
    raise CommandError(f"{flag} {shown}: no existing folder above it")  # pragma: no cover


def _locate(text, flag: str, kind: str) -> tuple[Path, Path]:
    """Check one output path; return it (absolute) and the existing folder to stage in."""
    if text is None or str(text) == "":
        raise CommandError(f"{flag} is empty: give a {kind} path")
    shown = str(text)
    p = Path(os.path.abspath(os.fspath(text)))
    if p.exists():
        if kind == "folder":
            if not p.is_dir():
                raise CommandError(f"{flag} {shown}: exists and is not a folder")
            return p, p
        if p.is_dir():
            raise CommandError(f"{flag} {shown}: is a folder; give a file path")
        if not p.is_file():
            raise CommandError(f"{flag} {shown}: is not a regular file (a device or a pipe); "
                               f"give a file path")
    return p, _nearest_folder(p, flag, shown)


def _make_stage(anchor: Path, flag: str, shown: str) -> Path:
    try:
        return Path(tempfile.mkdtemp(prefix=_STAGE_PREFIX, dir=anchor))
    except OSError as exc:
        raise CommandError(f"{flag} {shown}: cannot write in {anchor}: "
                           f"{exc.strerror or exc}") from None


def check_path(text, flag: str, kind: str = "folder") -> Path:
    """Check that ``text`` can be written as a ``kind`` (``"file"`` or ``"folder"``) output.

    The path must not be empty; an existing path must be of that kind (a file
    output a regular file); the nearest existing folder above it must accept
    a new entry (tried, and undone).

    Returns
    -------
    pathlib.Path
        The path as given.

    Raises
    ------
    CommandError
        Naming the flag, the path and what is wrong with it.
    """
    _, anchor = _locate(text, flag, kind)
    shutil.rmtree(_make_stage(anchor, flag, str(text)))
    return Path(text)


class Outputs:
    """All the files one command writes, staged under temporary names, committed together.

    Use it as a context manager; leaving the block without :meth:`commit`
    removes everything staged.
    """

    def __init__(self) -> None:
        self._stages: dict[Path, Path] = {}     # existing folder -> its staging folder
        self._folders: list[Path] = []          # declared output folders (absolute)
        self._declared: list[tuple[Path, Path]] = []   # (absolute output, its anchor)
        self._claimed: dict[Path, tuple] = {}   # every output path so far -> (its flag, kind)
        self.committed = False

    def __enter__(self) -> "Outputs":
        return self

    def __exit__(self, *exc) -> None:
        if not self.committed:
            self.discard()

    def _claim(self, p: Path, flag: str, shown: str, kind: str) -> None:
        """Refuse ``p`` when an output declared before is that path or lies in its way."""
        for other, (owner, other_kind) in self._claimed.items():
            if other == p:
                why = "which writes the same path"
            elif other in p.parents and other_kind == "file":
                why = f"whose file {other} would have to be a folder"
            elif p in other.parents and kind == "file":
                why = f"which writes {other}, so this file would have to be a folder"
            else:
                continue
            raise CommandError(f"{flag} {shown}: clashes with {owner}, {why}; give another path")
        self._claimed[p] = (flag, kind)

    def claim(self, text, flag: str, kind: str = "folder") -> Path:
        """Check an output the command writes in place as it runs (a cache): as
        :func:`check_path`, and against the declared outputs for a clash; it is not staged."""
        check_path(text, flag, kind)
        self._claim(Path(os.path.abspath(os.fspath(text))), flag, str(text), kind)
        return Path(text)

    def _declare(self, text, flag: str, kind: str) -> Path:
        p, anchor = _locate(text, flag, kind)
        self._claim(p, flag, str(text), kind)
        if anchor not in self._stages:
            self._stages[anchor] = _make_stage(anchor, flag, str(text))
        self._declared.append((p, anchor))
        if kind == "folder":
            self._folders.append(p)
        return Path(text)

    def file(self, text, flag: str) -> Path:
        """Declare an output file; check it now (see :func:`check_path`). Returns it as a Path."""
        return self._declare(text, flag, "file")

    def folder(self, text, flag: str, files=()) -> Path:
        """Declare an output folder; everything :meth:`stage` d under it is an output too.

        ``files`` names files the command will write in it; each is checked
        now as a file output (an existing folder of that name is refused).
        """
        out = self._declare(text, flag, "folder")
        for name in files:
            _locate(out / name, flag, "file")
            self._claim(Path(os.path.abspath(out / name)), f"{flag} (its {name})", str(out / name),
                        "file")
        return out

    def _anchor_of(self, p: Path) -> Path:
        for out, anchor in self._declared:
            if p == out or out in p.parents:
                return anchor
        raise ValueError(f"{p} is not under a declared output")

    def stage(self, final, folder: bool = False) -> Path:
        """The temporary path to write ``final`` (a declared file, or a path in a declared folder).

        Its parent folders are created in the staging area; with ``folder``
        the path itself is created as a folder (for tools that write their
        own files into it).
        """
        p = Path(os.path.abspath(os.fspath(final)))
        anchor = self._anchor_of(p)
        staged = self._stages[anchor] / p.relative_to(anchor)
        (staged if folder else staged.parent).mkdir(parents=True, exist_ok=True)
        return staged

    def _moves(self) -> list[tuple[Path, Path]]:
        moves = []
        for anchor, stage in self._stages.items():
            for root, _dirs, files in os.walk(stage):
                for name in sorted(files):
                    src = Path(root) / name
                    moves.append((src, anchor / src.relative_to(stage)))
        return moves

    def commit(self) -> None:
        """Rename every staged file into place, after checking that none of them can fail."""
        moves = self._moves()
        for _, final in moves:
            if final.is_dir():
                raise CommandError(f"cannot write {final}: a folder of that name is in the way")
            for q in final.parents:
                if q.exists():
                    if not q.is_dir():
                        raise CommandError(f"cannot write {final}: {q} is a file, not a folder")
                    break
        for folder in self._folders:
            folder.mkdir(parents=True, exist_ok=True)
        for src, final in moves:
            final.parent.mkdir(parents=True, exist_ok=True)
            os.replace(src, final)
        self.discard()
        self.committed = True

    def discard(self) -> None:
        """Remove the staging folders and everything in them."""
        for stage in self._stages.values():
            shutil.rmtree(stage, ignore_errors=True)
        self._stages.clear()


@contextlib.contextmanager
def replacing(path):
    """A temporary path beside ``path`` to write; renamed onto ``path`` when the block succeeds.

    For a file a command keeps up to date while it runs (a cache, a resumable
    store): a reader never sees half a file, and an error or Ctrl-C in the
    block leaves the previous file as it was.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
