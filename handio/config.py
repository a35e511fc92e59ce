"""Finding and loading the files under ``configs/``.

``configs/`` is data installed inside the wheel as ``handio.configs``; it is found with
:mod:`importlib.resources`, so a normal install works from any directory. A user's own
directory (``HANDIO_CONFIG_DIR`` or an explicit path) is searched first, so a lab can
override one file without copying the rest.
"""

from __future__ import annotations

import json
import os
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from handio.errors import ConfigError

CONFIG_DIR_ENV = "HANDIO_CONFIG_DIR"


def builtin_config_dir() -> Path:
    """Return the directory of the configs shipped with handio."""
    return Path(str(resources.files("handio.configs")))


def config_path(*parts: str) -> Path:
    """Resolve a config file: the user's directory first, then the built-in one.

    Args:
        *parts: path components below ``configs/``, e.g. ``("hands", "shadow_e_right.yaml")``.
            An absolute or existing relative path is returned as it is.

    Raises:
        ConfigError: no such file in any searched directory.
    """
    direct = Path(*parts)
    if direct.is_absolute() or (len(parts) == 1 and direct.exists()):
        if not direct.exists():
            raise ConfigError(f"config file {str(direct)!r} does not exist")
        return direct
    searched = []
    user_dir = os.environ.get(CONFIG_DIR_ENV)
    for root in ([Path(user_dir)] if user_dir else []) + [builtin_config_dir()]:
        candidate = root.joinpath(*parts)
        searched.append(str(candidate))
        if candidate.exists():
            return candidate
    raise ConfigError(f"config {'/'.join(parts)!r} not found; searched {searched}")


def read_bytes(path: Path | str, what: str = "file") -> bytes:
    """Read a whole input file; every OS error becomes one :class:`ConfigError` line.

    This is the one place where handio's loaders meet the file system: a missing file, a
    folder, a file without read permission all name the path and the cause.

    Args:
        path: the file.
        what: what the file should be, for the message (``"YAML file"``, ``"recording"``).
    """
    path = Path(path)
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"{what} {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise ConfigError(f"{what} {str(path)!r} is a folder, not a file") from None
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: {exc.strerror or exc}") from None


def read_text(path: Path | str, what: str = "file") -> str:
    """Read a UTF-8 text file (a byte-order mark, as spreadsheets write it, is accepted).

    Raises:
        ConfigError: the file cannot be read, or is not UTF-8 (the message gives the byte offset).
    """
    data = read_bytes(path, what)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start}: {data[exc.start : exc.start + 1]!r})") from None


def load_json(path: Path | str, what: str = "JSON file") -> Any:
    """Read a JSON file into plain data; syntax errors name the file, line and column.

    ``NaN`` and ``Infinity`` (not JSON, though Python writes them) are refused.
    """
    text = read_text(path, what)

    def refuse_constant(name: str) -> Any:
        raise ConfigError(f"{path}: {name} is not a JSON number")

    try:
        return json.loads(text, parse_constant=refuse_constant)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{path}: not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})") from None


def load_yaml(path: Path | str) -> Any:
    """Read a YAML file, turning syntax errors into a :class:`ConfigError` naming the file."""
    text = read_text(path, "config file")
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc


def load_model(model: type[BaseModel], path: Path | str) -> Any:
    """Load a YAML file into a pydantic model; validation errors name the file and field.

    Raises:
        ConfigError: the file is missing, not YAML, or a field has a bad value.
    """
    data = load_yaml(path)
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(f"{path}: {format_validation_error(exc)}") from exc


def format_validation_error(exc: ValidationError) -> str:
    """One line per problem: ``field.path: message (got value)``."""
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"]) or "<root>"
        lines.append(f"{loc}: {err['msg']} (got {err.get('input')!r})")
    return "; ".join(lines)
