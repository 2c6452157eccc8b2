"""Output paths checked before any work, and files written whole or not at all.

- `check_file` / `check_folder`: a path a command will write is refused (one-line SceneError)
  before the command starts working, if it is a directory where a file is meant (or a file where
  a folder is), if it is one of the command's inputs, or if it cannot be created or written.
- `write_whole`: a file is written to a temporary file in the same folder, flushed, fsynced and
  moved over the target with `os.replace`, so a reader sees the old file or the new one, never a
  part. A failing file system (full disk, read-only, permission) becomes a one-line SceneError
  naming the path; the temporary file is removed and what was at the path before is kept.

Imports: the standard library, `fdm.errors` and `fdm.validate` only.
"""
from __future__ import annotations

import contextlib
import os
import stat
import tempfile

from .errors import SceneError
from .validate import show


def _name(path):
    return show(str(path), 200)


def _same(path, other):
    """True if `path` and `other` name the same file (or would: same absolute path)."""
    try:
        if os.path.exists(path) and os.path.exists(other):
            return os.path.samefile(path, other)
    except OSError:
        pass
    return os.path.realpath(path) == os.path.realpath(other)


def _creatable(path, what):
    """SceneError unless the nearest existing folder above `path` is a writable folder (so that
    `path` and the folders between can be made)."""
    up = os.path.dirname(os.path.abspath(path))
    while not os.path.lexists(up):
        up = os.path.dirname(up)
    if not os.path.isdir(up):
        raise SceneError(f"{what} {_name(path)} cannot be created: {_name(up)} is a file, not a folder")
    if not os.access(up, os.W_OK | os.X_OK):
        raise SceneError(f"{what} {_name(path)} is not writable (permission denied on {_name(up)})")


def _taken(path, what, inputs):
    """SceneError if `path` is one of `inputs`: paths, or (label, path) pairs that say what the
    path already is (default: an input of the command)."""
    for src in inputs:
        label, src = src if isinstance(src, tuple) else ("an input of the command", src)
        if src and _same(path, src):
            raise SceneError(f"{what} {_name(path)} is {label} ({_name(src)}); writing it would destroy that: "
                             "give another name")


def check_file(path, what, inputs=(), make_folder=False):
    """SceneError unless `path` can be written as a file: not a directory, not one of `inputs`
    (paths or (label, path) pairs), its folder exists (or, with `make_folder`, can be made) and
    is writable."""
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise SceneError(f"{what} must be a file path, got {show(path)}")
    _taken(path, what, inputs)
    if os.path.isdir(path):
        raise SceneError(f"{what} {_name(path)} is a directory; give a file name")
    folder = os.path.dirname(os.path.abspath(path))
    if make_folder:
        _creatable(path, what)
    elif not os.path.isdir(folder):
        raise SceneError(f"{what} {_name(path)}: the folder {_name(folder)} does not exist")
    if os.path.isdir(folder) and not os.access(folder, os.W_OK | os.X_OK) \
            or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise SceneError(f"{what} {_name(path)} is not writable (permission denied)")


def check_folder(path, what, inputs=()):
    """SceneError unless `path` is a writable folder or can be made: not a file, not one of
    `inputs` (as in `check_file`)."""
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise SceneError(f"{what} must be a folder path, got {show(path)}")
    _taken(path, what, inputs)
    if os.path.lexists(path) and not os.path.isdir(path):
        raise SceneError(f"{what} {_name(path)} is a file, not a folder")
    if os.path.isdir(path):
        if not os.access(path, os.W_OK | os.X_OK):
            raise SceneError(f"{what} {_name(path)} is not writable (permission denied)")
    else:
        _creatable(path, what)


def fs_error(exc, path, what="cannot write", kept="nothing written there; what was there before is kept"):
    """The one-line SceneError of a file-system failure `exc` on `path` (`kept`: what the
    failure left as it was)."""
    why = exc.strerror or str(exc) or type(exc).__name__
    return SceneError(f"{what} {_name(path)}: {why} ({kept})")


#: the process's umask (a new file gets the permissions a plain open would give it; a replaced
#: file keeps its own)
_UMASK = os.umask(0)
os.umask(_UMASK)


def _temp_beside(path, suffix=".tmp"):
    """A new empty temporary file in the folder of `path` (hidden, named after it)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.", suffix=suffix,
                               dir=os.path.dirname(os.path.abspath(path)))
    os.close(fd)
    return tmp


def _permissions(tmp, path):
    """Give `tmp` the permissions of the `path` it replaces, or those a plain open would give."""
    os.chmod(tmp, stat.S_IMODE(os.stat(path).st_mode) if os.path.isfile(path) else 0o666 & ~_UMASK)


def write_whole(path, write, binary=False, newline=None):
    """Write the file `path` whole or not at all: ``write(f)`` fills an open temporary file in the
    same folder, which then replaces `path`. `write` may also be a str (or bytes) to write;
    `newline` is that of `open` (text files). OSError becomes a one-line SceneError naming
    `path`; returns `path`."""
    return write_many([(path, write)], binary=binary, newline=newline)[0]


def write_many(items, binary=False, newline=None):
    """`write_whole` of several files [(path, write), ...] that belong together: every one is
    written to its temporary file and fsynced first, and they are moved into place only when all
    are whole (a full disk on the last leaves every old file as it was)."""
    mode = "wb" if binary else "w"
    tmps, path = [], None
    try:
        for path, write in items:
            tmp = _temp_beside(path)
            tmps.append(tmp)
            with open(tmp, mode) if binary else open(tmp, mode, encoding="utf-8", newline=newline) as f:
                if callable(write):
                    write(f)
                else:
                    f.write(write)
                f.flush()
                os.fsync(f.fileno())
            _permissions(tmp, path)
        for (path, _), tmp in zip(items, tmps):
            os.replace(tmp, path)
    except OSError as exc:
        raise fs_error(exc, path) from None
    finally:
        for tmp in tmps:
            with contextlib.suppress(OSError):
                os.remove(tmp)
    return [p for p, _ in items]


def write_whole_by_path(path, write):
    """`write_whole` for a writer that takes a path, not an open file (meshio): ``write(tmp)``
    writes the temporary path `tmp` in the same folder, whose name ends like `path`'s (so a
    writer that reads the format from the extension gets it right); `tmp` is fsynced and then
    replaces `path`. OSError becomes a one-line SceneError naming `path`; returns `path`."""
    tmp = None
    try:
        tmp = _temp_beside(path, os.path.splitext(path)[1] or ".tmp")
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        _permissions(tmp, path)
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise fs_error(exc, path) from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.remove(tmp)
    return path
