"""The emulator's ``link`` path: a symlink to its current pty, and never anything else.

A user names the path (``handio glove-emulator --link /tmp/glove``). The emulator replaces it
only while it is a symlink (or absent), and removes it at the end only while it is still the very
symlink the emulator made (same inode, change time and target: a freed inode number is soon
reused): a file or link someone else put there, before or meanwhile, is theirs and is left alone.
"""

from __future__ import annotations

import itertools
import os
import stat
from pathlib import Path

from handio.errors import ConfigError


def check_link_path(path: Path) -> None:
    """Refuse a link path that exists and is not a symlink.

    Raises:
        ConfigError: one line naming the path.
    """
    if os.path.lexists(path) and not path.is_symlink():
        kind = "a folder" if path.is_dir() else "a file"
        raise ConfigError(
            f"--link {str(path)!r} exists and is {kind}, not a symlink; the emulator replaces only its own links"
        )


class PtyLink:
    """A symlink at ``path`` pointing at the current pty slave.

    Args:
        path: where the link lives.

    Raises:
        ConfigError: ``path`` exists and is not a symlink.
    """

    def __init__(self, path: Path) -> None:
        check_link_path(path)
        self.path = path
        self._made: tuple[int, int, int, str] | None = None  # dev, inode, ctime, target of ours

    def place(self, target: str) -> None:
        """Point the link at ``target`` in one rename, so it never dangles half-made.

        Raises:
            ConfigError: the path became a file or folder meanwhile (nothing is touched).
        """
        tmp = self._fresh_symlink(target)
        try:
            check_link_path(self.path)  # again, just before the rename: the path may be newer
            os.replace(tmp, self.path)
        except BaseException:
            os.unlink(tmp)  # ours: made above under a name nobody else had
            raise
        self._made = self._identity()

    def remove(self) -> None:
        """Remove the link if it is still the symlink :meth:`place` made; safe to repeat."""
        made, self._made = self._made, None
        if made is not None and self._identity() == made:
            os.unlink(self.path)

    def _identity(self) -> tuple[int, int, int, str] | None:
        """What tells our symlink from another at the path; None: no symlink there."""
        try:
            st = os.lstat(self.path)
            if not stat.S_ISLNK(st.st_mode):
                return None
            return (st.st_dev, st.st_ino, st.st_ctime_ns, os.readlink(self.path))
        except FileNotFoundError:
            return None

    def _fresh_symlink(self, target: str) -> str:
        """A new symlink to ``target`` beside the link, under a name that did not exist."""
        for n in itertools.count():
            tmp = str(self.path.with_name(f".{self.path.name}.{os.getpid()}.{n}.tmp"))
            try:
                os.symlink(target, tmp)  # fails, touching nothing, if the name is taken
            except FileExistsError:
                continue
            return tmp
        raise AssertionError("unreachable")  # pragma: no cover
