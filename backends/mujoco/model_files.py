"""Where a name map's ``model:`` points, found without running anyone's code.

A name map (``configs/hands/name_maps/*.yaml``) is data, and may come from anywhere: the model it
names is a path, never a reason to import a module. Two forms are understood:

``package:relative/path``
    A file inside an installed top-level package's folder (e.g.
    ``gymnasium_robotics:envs/assets/hand/manipulate_block.xml``). The folder is found with
    :func:`importlib.util.find_spec` on the top-level name, which locates the package without
    executing its ``__init__``; once ``..`` and symlinks are resolved the path must stay inside
    that folder, handio's ``configs/`` or the user's ``HANDIO_CONFIG_DIR``.
``relative/path.xml`` or ``/absolute/path.xml``
    Given in a data file: relative to that file's folder, and it must stay inside that folder,
    handio's ``configs/`` or the user's ``HANDIO_CONFIG_DIR``. Given by the program itself (no
    data file), any path is taken as it is: a path a user typed is theirs to choose.
"""

from __future__ import annotations

import importlib.util
import os
import re
from pathlib import Path

from handio.config import CONFIG_DIR_ENV, builtin_config_dir, short_repr
from handio.errors import BackendNotAvailableError, ConfigError

_PACKAGE_FORM = re.compile(r"^(?P<package>[^:/\\]+):(?P<relative>.*)$", re.DOTALL)
_TOP_LEVEL_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_DRIVE = re.compile(r"^[A-Za-z]:[/\\]")  # C:\models\hand.xml is a Windows path, not package C


def package_folders(package: str, model: str, where: str = "") -> list[Path]:
    """The folders of an installed top-level package, found without importing it.

    Args:
        package: the top-level name (no dots).
        model: the whole ``model`` text, for messages.
        where: ``"FILE: "`` prefix for messages, or ``""``.

    Raises:
        ConfigError: not a top-level identifier, or a plain module rather than a package.
        BackendNotAvailableError: no such package is installed.
    """
    if not _TOP_LEVEL_NAME.match(package):
        raise ConfigError(
            f"{where}model {short_repr(model)}: {package!r} is not a top-level package name "
            "(letters, digits and _; no dots)"
        )
    try:
        # For a top-level name find_spec only asks the path finders where the package lives;
        # it imports no parent and does not execute the package (unlike importlib.resources).
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    if spec is None:
        raise BackendNotAvailableError(f"{where}model {short_repr(model)}: package {package!r} is not installed")
    if not spec.submodule_search_locations:
        raise ConfigError(
            f"{where}model {short_repr(model)}: {package!r} is a module, not a package with a folder of files"
        )
    return [Path(p) for p in spec.submodule_search_locations]


def _inside(path: Path, roots: list[Path]) -> bool:
    return any(path.is_relative_to(root.resolve()) for root in roots)


def config_roots() -> list[Path]:
    """The folders of handio's ``configs/`` and the user's ``HANDIO_CONFIG_DIR`` (if set)."""
    roots = [builtin_config_dir()]
    if user_dir := os.environ.get(CONFIG_DIR_ENV):
        roots.append(Path(user_dir))
    return roots


def resolve_model_file(model: str, data_file: Path | None = None) -> Path:
    """Resolve a name map's ``model`` to an existing file, importing nothing.

    Args:
        model: ``package:relative/path`` or a path.
        data_file: the name map the text came from; its paths are restricted (see the module
            docstring). None: the caller's own path, taken as it is.

    Returns:
        The file, absolute with symlinks resolved.

    Raises:
        ConfigError: a bad package name, a module instead of a package, a path leaving the
            allowed folders, or no such file (one line naming the data file and the value).
        BackendNotAvailableError: the package is not installed.
    """
    where = f"{data_file}: " if data_file is not None else ""
    form = _PACKAGE_FORM.match(model)
    if form and not _DRIVE.match(model):
        package, relative = form["package"], form["relative"]
        roots = package_folders(package, model, where)
        candidates = [(root / relative).resolve() for root in roots]
        path = next((c for c in candidates if c.exists()), candidates[0])
        if not _inside(path, roots + config_roots()):
            raise ConfigError(
                f"{where}model {short_repr(model)}: the path leaves the folder of package {package!r} "
                f"({str(roots[0])!r})"
            )
    elif data_file is not None:
        path = (data_file.resolve().parent / model).resolve()
        if not _inside(path, [data_file.resolve().parent, *config_roots()]):
            raise ConfigError(
                f"{where}model {short_repr(model)} resolves to {str(path)!r}, outside the name map's folder, "
                f"handio's configs and ${CONFIG_DIR_ENV}"
            )
    else:
        path = Path(model).resolve()
    if not path.is_file():
        raise ConfigError(f"{where}model file {str(path)!r} (from {model!r}) does not exist or is not a file")
    return path
