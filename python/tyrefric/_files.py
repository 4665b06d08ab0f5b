"""File hygiene shared by the command line and the calibration writers.

The rules (issue 14): an input is never overwritten (same path, symlink or hard link are
all caught by comparing device and inode); a missing parent folder is an error, not
silently created; an output appears complete or not at all (written to a temporary file in
the target's folder and renamed over it, removed on any failure); a new file gets the
permissions the umask gives (``0666 & ~umask``, as ``open(..., "w")`` would), a replaced
file keeps its own mode.

Every check raises :class:`FileProblem`, a ``ValueError`` whose message is one line
naming the argument, the path and the problem.
"""

from __future__ import annotations

import contextlib
import errno
import os
import pathlib
import stat
import tempfile
from typing import Callable, Iterator, List, Optional, Sequence, Tuple, Union

PathLike = Union[str, "os.PathLike[str]"]


class FileProblem(ValueError):
    """A file argument is unusable (missing, a directory, would overwrite an input, ...)."""


def _label(what: str, path: PathLike) -> str:
    return f"{what} '{os.fspath(path)}'" if what else f"'{os.fspath(path)}'"


def input_file(path: PathLike, what: str = "") -> pathlib.Path:
    """``path`` as a readable regular file (or FIFO/character device, e.g. /dev/stdin)."""
    p = pathlib.Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise FileProblem(f"{_label(what, path)}: no such file") from None
    except OSError as err:
        raise FileProblem(f"{_label(what, path)}: cannot read: {err.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise FileProblem(f"{_label(what, path)}: is a directory, expected a file")
    if not os.access(p, os.R_OK):
        raise FileProblem(f"{_label(what, path)}: not readable (permission denied)")
    return p


def same_file(a: PathLike, b: PathLike) -> bool:
    """True when ``a`` and ``b`` are one file (identical path, symlink or hard link)."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def output_file(path: PathLike, what: str, inputs: Sequence[Tuple[str, PathLike]] = (),
                overwrite: bool = True) -> pathlib.Path:
    """Check that ``path`` can be written as a new or replaced file, before any work is done.

    ``inputs`` are (argument, path) pairs the output must not be; ``overwrite=False``
    refuses an existing file too."""
    p = pathlib.Path(path)
    for name, other in inputs:
        if other is not None and (p.exists() or os.path.lexists(p)) and same_file(p, other):
            raise FileProblem(f"{_label(what, path)}: is the input {_label(name, other)}; refusing to overwrite it")
    if p.is_dir():
        raise FileProblem(f"{_label(what, path)}: is a directory, expected a file name")
    if p.exists() and not overwrite:
        raise FileProblem(f"{_label(what, path)}: exists; refusing to overwrite it (choose another name or delete it)")
    _writable_parent(p, what, path)
    if p.exists() and not os.access(p, os.W_OK):
        raise FileProblem(f"{_label(what, path)}: not writable (permission denied)")
    return p


def output_dir(path: PathLike, what: str) -> pathlib.Path:
    """A folder for several outputs: an existing folder, or a new one in an existing parent."""
    p = pathlib.Path(path)
    if p.exists() and not p.is_dir():
        raise FileProblem(f"{_label(what, path)}: exists and is not a folder")
    if p.is_dir():
        _writable_parent(p / "x", what, path)
        return p
    _writable_parent(p, what, path)
    return p


def _writable_parent(p: pathlib.Path, what: str, path: PathLike) -> None:
    parent = p.parent if str(p.parent) else pathlib.Path(".")
    if not parent.exists():
        raise FileProblem(f"{_label(what, path)}: folder '{parent}' does not exist (it is not created for you)")
    if not parent.is_dir():
        raise FileProblem(f"{_label(what, path)}: '{parent}' is not a folder")
    # Try it: access() says yes to root everywhere and knows nothing of /proc or read-only mounts.
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".probe", dir=str(parent))
    except OSError as err:
        reason = "permission denied" if err.errno in (errno.EACCES, errno.EPERM) else err.strerror
        raise FileProblem(f"{_label(what, path)}: cannot create files in '{parent}' ({reason})") from None
    os.close(fd)
    os.unlink(probe)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def new_file_mode(target: PathLike) -> int:
    """The mode ``open(target, "w")`` would leave: the existing file's, else 0666 & ~umask."""
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        return 0o666 & ~_umask()


class StagedOutputs:
    """Temporary files beside their targets, renamed into place together by :meth:`commit`.

    Use as a context manager: leaving it without a commit (an exception) removes every
    temporary file, so nothing half-written is left behind."""

    def __init__(self) -> None:
        self._staged: List[Tuple[str, pathlib.Path, int]] = []
        self._done = False

    def stage(self, target: PathLike, what: str = "") -> str:
        """A temporary path in ``target``'s folder to write instead of ``target``."""
        t = pathlib.Path(target)
        parent = t.parent if str(t.parent) else pathlib.Path(".")
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{t.name}.", suffix=".tmp" + t.suffix, dir=str(parent))
        except OSError as err:
            raise FileProblem(f"{_label(what, target)}: cannot create a file in '{parent}': {err.strerror}") from None
        os.close(fd)
        self._staged.append((tmp, t, new_file_mode(t)))
        return tmp

    def commit(self) -> None:
        for tmp, _target, mode in self._staged:
            os.chmod(tmp, mode)
        for tmp, target, _ in self._staged:
            os.replace(tmp, target)
        self._done = True

    def discard(self) -> None:
        for tmp, _, _ in self._staged:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        self._staged.clear()

    def __enter__(self) -> "StagedOutputs":
        return self

    def __exit__(self, *exc) -> None:
        if not self._done:
            self.discard()


@contextlib.contextmanager
def atomic_output(target: PathLike, what: str = "") -> Iterator[str]:
    """``with atomic_output(path) as tmp: write(tmp)``: ``path`` appears only on success."""
    with StagedOutputs() as staged:
        tmp = staged.stage(target, what)
        yield tmp
        staged.commit()


def write_text_atomic(target: PathLike, text: str, what: str = "",
                      check: Optional[Callable[[str], None]] = None) -> pathlib.Path:
    """Write ``text`` to ``target`` atomically; ``check(tmp_path)`` may refuse it (raise)
    before the rename, e.g. the estimator's loader on a config."""
    with atomic_output(target, what) as tmp:
        with open(tmp, "w", encoding="utf-8") as handle:
            handle.write(text)
        if check is not None:
            check(tmp)
    return pathlib.Path(target)


def write_csv(frame, path: PathLike, float_format: str) -> None:
    """``frame.to_csv(path, index=False, float_format=float_format)``, byte for byte, several times
    faster for an all-numeric frame (pandas formats each value through Python twice over: the
    demo's CSVs took as long as half its figures); any other frame goes to pandas."""
    text = _numeric_csv(frame, float_format)
    if text is None:
        frame.to_csv(path, index=False, float_format=float_format)
        return
    with open(path, "w", newline="") as f:
        f.write(text)


def _numeric_csv(frame, float_format: str) -> Optional[str]:
    names = [str(name) for name in frame.columns]
    if any(ch in name for name in names for ch in ',"\r\n') or len(set(names)) != len(names) or not names:
        return None  # quoting, duplicate or no columns: pandas' rules
    columns = []
    for name in frame.columns:
        values = frame[name].to_numpy()
        kind = values.dtype.kind
        if kind == "f":
            columns.append(["" if x != x else float_format % x for x in values.tolist()])  # NaN -> ""
        elif kind in "iu":
            columns.append([str(x) for x in values.tolist()])
        elif kind == "b":
            columns.append(["True" if x else "False" for x in values.tolist()])
        else:
            return None
    lines = [",".join(names)]
    lines.extend(",".join(row) for row in zip(*columns))
    return os.linesep.join(lines) + os.linesep
