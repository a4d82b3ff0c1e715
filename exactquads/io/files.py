"""The one output writer: every file exactquads writes goes through here.

What happens to a target depends on what it is:

- a new path or a regular file is written to a temporary file beside it, which
  is then renamed over it (atomic: readers see the old or the new content);
- a symbolic link is followed, and its final target replaced that way (the
  link stays a link);
- a character device, FIFO or socket (``/dev/null``, a named pipe), and any
  path under ``/dev`` (``/dev/stdout``), is written to directly, never replaced;
- a directory, a missing folder, or a file that is also an input is refused
  with :class:`~exactquads.errors.InputError`.

:class:`Outputs` holds the outputs of one run: it checks all targets when it
is created (before any work), and every :func:`atomic_path` inside its
``with`` block only stages a temporary file.  Leaving the block commits them
all; an exception removes them all, so a run writes all of its outputs or
none.  Commit writes the devices first (the step that can still fail), then
renames.

Examples
--------
>>> import pathlib, tempfile
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> with Outputs([folder / "a.txt", folder / "b.txt"]):
...     write_text_atomic(folder / "a.txt", "first\\n")
...     write_text_atomic(folder / "b.txt", "second\\n")
...     sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))
[]
>>> sorted(p.name for p in folder.iterdir())
['a.txt', 'b.txt']
"""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

from exactquads.errors import InputError

__all__ = ["Outputs", "atomic_path", "check_outputs", "write_text_atomic"]

#: The :class:`Outputs` whose ``with`` block is running (None: write at once).
_ACTIVE: ContextVar[Outputs | None] = ContextVar("exactquads_outputs", default=None)


class _Target:
    """One output path, classified: where its bytes finally go and how."""

    def __init__(self, target: str | Path) -> None:
        self.path = Path(target)
        if not str(target):
            raise InputError("an output file name is empty")
        try:
            info = os.stat(self.path)  # symlinks followed
        except FileNotFoundError:
            info = None
        if info is not None and stat.S_ISDIR(info.st_mode):
            raise InputError(f"{self.path}: is a directory, not a file")
        # /dev/stdout and friends are written through, whatever they point at
        self.special = info is not None and (
            not stat.S_ISREG(info.st_mode) or self.path.absolute().parts[1:2] == ("dev",)
        )
        self.final = self.path if self.special else Path(os.path.realpath(self.path))
        self.mode = None if info is None or self.special else stat.S_IMODE(info.st_mode)
        self.identity = (info.st_dev, info.st_ino) if info is not None else ("new", str(self.final))
        if not self.special and not self.final.parent.is_dir():
            raise InputError(f"{self.path}: folder {self.path.parent} does not exist")

    def temporary(self) -> Path:
        """A new temporary file for this target: beside it (same file system, so
        the rename is atomic), or in the temp folder for a device or FIFO."""
        folder = tempfile.gettempdir() if self.special else self.final.parent
        handle, name = tempfile.mkstemp(
            prefix=f".{self.final.stem}.", suffix=self.path.suffix, dir=folder
        )
        os.close(handle)
        return Path(name)

    def commit(self, temporary: Path) -> None:
        """Move the staged bytes to the target; OS errors name the target."""
        try:
            if self.special:
                descriptor = os.open(self.final, os.O_WRONLY)  # no create, no truncate
                with open(descriptor, "wb") as sink, open(temporary, "rb") as source:
                    shutil.copyfileobj(source, sink)
                return
            if self.mode is None:
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(temporary, 0o666 & ~umask)  # as open() creates, not mkstemp's 0600
            else:
                os.chmod(temporary, self.mode)  # a replaced file keeps its permissions
            os.replace(temporary, self.final)
        except OSError as error:
            if error.filename is None or Path(error.filename) == temporary:
                error.filename = str(self.path)
            raise


def check_outputs(
    targets: Iterable[str | Path | None], *, inputs: Iterable[str | Path | None] = ()
) -> list[_Target]:
    """Refuse, before any work, outputs that cannot or must not be written.

    Raises InputError for a directory, a missing folder, an output that is one
    of `inputs` (same file, also through links) and two outputs that are the
    same file; OSError (with the file name) when a folder cannot be written.
    """
    checked = [_Target(t) for t in targets if t is not None]
    for source in inputs:
        if source is None:
            continue
        try:
            info = os.stat(source)
        except OSError:
            continue  # reading it reports the problem
        for target in checked:
            if target.identity == (info.st_dev, info.st_ino):
                raise InputError(
                    f"{target.path}: is the input file {source}; refusing to overwrite it"
                )
    seen: dict[object, Path] = {}
    for target in checked:
        if target.identity in seen and not target.special:
            raise InputError(f"{seen[target.identity]} and {target.path} are the same output file")
        seen[target.identity] = target.path
        if not target.special:
            target.temporary().unlink()  # the folder is writable (EACCES, EROFS, ENOSPC)
    return checked


class Outputs:
    """All outputs of one run, checked now and written together at the end.

    Inside ``with Outputs(...)``, :func:`atomic_path` (hence every writer of the
    package) stages its file; leaving the block without an exception commits
    every staged file, an exception removes them and writes none.  Targets not
    named up front (a folder of figures) are checked when they are staged.
    """

    def __init__(
        self,
        targets: Iterable[str | Path | None] = (),
        *,
        inputs: Iterable[str | Path | None] = (),
    ) -> None:
        self._inputs = [i for i in inputs if i is not None]
        check_outputs(targets, inputs=self._inputs)
        self._staged: dict[Path, tuple[_Target, Path]] = {}
        self._token = None

    def stage(self, target: str | Path) -> Path:
        """A temporary file to write `target`'s content into (committed later)."""
        checked = check_outputs([target], inputs=self._inputs)[0]
        previous = self._staged.pop(checked.final, None)
        if previous is not None:
            previous[1].unlink(missing_ok=True)
        temporary = checked.temporary()
        self._staged[checked.final] = (checked, temporary)
        return temporary

    def __enter__(self) -> Outputs:
        self._token = _ACTIVE.set(self)
        return self

    def __exit__(self, kind, error, trace) -> None:
        _ACTIVE.reset(self._token)
        try:
            if kind is None:
                # devices first: writing them can still fail, a rename hardly
                for target, temporary in sorted(
                    self._staged.values(), key=lambda item: not item[0].special
                ):
                    target.commit(temporary)
        finally:
            for _, temporary in self._staged.values():
                temporary.unlink(missing_ok=True)
            self._staged.clear()


@contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path to write `target`'s content into.

    On success the content reaches `target` as the module docstring says: at
    once, or when the enclosing :class:`Outputs` block ends.  On error the
    temporary file is removed and `target` is untouched.
    """
    try:
        active = _ACTIVE.get()
        if active is not None:
            yield active.stage(target)
            return
        with Outputs([target]) as outputs:
            yield outputs.stage(target)
    except OSError as error:
        if error.filename is None:  # a write to the temporary file: name the target
            error.filename = str(target)
        raise


def write_text_atomic(target: str | Path, text: str) -> None:
    """Write `text` (UTF-8) to `target` through :func:`atomic_path`."""
    with atomic_path(target) as temporary:
        temporary.write_text(text, encoding="utf-8")
