"""Writing output files safely: atomically, and never over a command's own input.

Every file handio writes whole (plans, JSON, checkpoints, logs rewritten whole, trial
records) goes through :func:`atomic_write`: the bytes go to a temporary file in the same
folder, are flushed to disk, and replace the target in one ``os.replace``. A reader, or a
process killed half-way, sees either the old file or the new one, never a torn one.

:func:`check_output` is the one check every command makes on a path it is told to write:
it refuses a path that is one of the command's inputs, a folder, or in a folder that does not
exist, with one line naming the option and the value.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from handio.errors import ConfigError

# The process's umask, read once (os.umask can only be read by setting it).
_UMASK = os.umask(0)
os.umask(_UMASK)


def atomic_write(path: str | Path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` so that the file is always whole.

    Args:
        path: the file to write; its folder must exist.
        data: bytes, or text written as UTF-8.

    Returns:
        The path written.
    """
    path = Path(path)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        # mkstemp makes the file 0600; the result should carry the mode a plain open() gives
        # (or the replaced file's own), so that a plan written here is readable as before.
        os.fchmod(fd, _mode_for(path))
        with os.fdopen(fd, "wb") as f:
            f.write(payload)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    # The rename itself is durable only once the folder's entry is on disk.
    with contextlib.suppress(OSError):
        dir_fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
    return path


def _mode_for(path: Path) -> int:
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        return 0o666 & ~_UMASK


def atomic_write_json(path: str | Path, obj: Any, *, indent: int | None = 2) -> Path:
    """Write ``obj`` as JSON through :func:`atomic_write` (NaN refused: JSON has none)."""
    return atomic_write(path, json.dumps(obj, indent=indent, allow_nan=False) + "\n")


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def check_output(
    path: str | Path,
    option: str,
    *,
    inputs: Iterable[str | Path] = (),
    folder: bool = False,
) -> Path:
    """Refuse an output path that would destroy an input or cannot be written.

    Args:
        path: where the command is told to write.
        option: the option or argument that named it, for the message (e.g. ``"--out"``).
        inputs: the command's input files; the output may be none of them.
        folder: the output is a folder (created if missing) rather than a file.

    Returns:
        ``path`` as a :class:`~pathlib.Path`.

    Raises:
        ConfigError: one line naming ``option`` and the value.
    """
    out = Path(path)
    for item in inputs:
        if _same_file(out, Path(item)) or out.resolve() == Path(item).resolve():
            raise ConfigError(f"{option} {str(out)!r}: is the input {str(item)!r}; it would be overwritten")
    if folder:
        if out.exists() and not out.is_dir():
            raise ConfigError(f"{option} {str(out)!r}: is a file, not a folder")
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(f"{option} {str(out)!r}: cannot create the folder ({exc.strerror})") from None
        if not os.access(out, os.W_OK):
            raise ConfigError(f"{option} {str(out)!r}: the folder is not writable")
        return out
    if out.is_dir():
        raise ConfigError(f"{option} {str(out)!r}: is a folder, not a file")
    parent = out.parent
    if not parent.is_dir():
        raise ConfigError(f"{option} {str(out)!r}: the folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK) or (out.exists() and not os.access(out, os.W_OK)):
        raise ConfigError(f"{option} {str(out)!r}: not writable")
    return out
