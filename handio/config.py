"""Finding and loading the files under ``configs/``.

``configs/`` is data installed inside the wheel as ``handio.configs``; it is found with
:mod:`importlib.resources`, so a normal install works from any directory. A user's own
directory (``HANDIO_CONFIG_DIR`` or an explicit path) is searched first, so a lab can
override one file without copying the rest.
"""

from __future__ import annotations

import difflib
import json
import os
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError

from handio.errors import ConfigError

CONFIG_DIR_ENV = "HANDIO_CONFIG_DIR"

MESSAGE_LIMIT = 280
"""Longest error message, characters: a bad file must not produce a line longer than a screen
(with the command's ``handio: error:`` prefix the printed line stays under 300)."""

_VALUE_LIMIT = 60
"""Longest quoted value inside an error line, characters."""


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


def resolve_config(name_or_path: str | Path, folder: str, suffixes: tuple[str, ...] = (".yaml", ".yml")) -> Path:
    """The one way a ``load_*`` function finds its file: a built-in name or a path.

    * A path (it has a folder part, is absolute, or names an existing file) is used as it is.
    * Otherwise it is a name under ``configs/<folder>/``, with or without its suffix
      (``cyberglove_22`` and ``cyberglove_22.yaml`` are the same layout), looked up in
      ``HANDIO_CONFIG_DIR`` first, then in the built-in configs.

    Args:
        name_or_path: a built-in name or the path of a user's file.
        folder: the folder below ``configs/`` that holds the named files, e.g. ``"hands"``.
        suffixes: the file suffixes a name may have, the first the one tried first.

    Raises:
        ConfigError: no such file; for a name, the message lists the names there are.
    """
    text = str(name_or_path)
    path = Path(text)
    if path.is_absolute() or len(path.parts) > 1 or path.is_file():
        if not path.is_file():
            raise ConfigError(one_line(f"config file {text!r} does not exist"))
        return path
    stem = path.stem if path.suffix in suffixes else text
    roots = ([Path(os.environ[CONFIG_DIR_ENV])] if os.environ.get(CONFIG_DIR_ENV) else []) + [builtin_config_dir()]
    for root in roots:
        for suffix in suffixes:
            candidate = root / folder / f"{stem}{suffix}"
            if candidate.is_file():
                return candidate
    known = sorted({f.stem for root in roots for f in (root / folder).glob("*") if f.suffix in suffixes})
    close = difflib.get_close_matches(stem, known, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ConfigError(one_line(f"{folder} config {text!r} not found{hint} (known: {', '.join(known) or 'none'})"))


def one_line(text: str, limit: int = MESSAGE_LIMIT) -> str:
    """``text`` as one line of at most ``limit`` characters (the end replaced by ``...``).

    Runs of whitespace, line breaks included, become one space. The text is cut before it is
    split, so a message of hundreds of megabytes costs no more than a short one.
    """
    text = str(text)
    flat = " ".join(text[: 4 * limit].split())
    if len(flat) <= limit and len(text) <= 4 * limit:
        return flat
    return flat[: limit - 3].rstrip() + "..."


def short_repr(value: Any, limit: int = _VALUE_LIMIT) -> str:
    """``repr(value)`` cut to ``limit`` characters, for quoting a value in an error line.

    A container is summarised before it is printed, so a huge (or deeply shared) value costs
    no more than its first few items.
    """
    if isinstance(value, Mapping) and len(value) > 8:
        return f"<mapping of {len(value)} keys>"
    if isinstance(value, (list, tuple)) and len(value) > 8:
        return f"<list of {len(value)} items>"
    try:
        text = repr(value)
    except RecursionError:
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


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

    ``NaN`` and ``Infinity`` (not JSON, though Python writes them) are refused, and so is a key
    given twice in one object (JSON parsers disagree on which one wins).
    """
    return parse_json(read_text(path, what), str(path))


def parse_json(text: str, source: str) -> Any:
    """Parse JSON text read from ``source`` (see :func:`load_json`).

    Raises:
        ConfigError: one line naming ``source``, the line and column or the duplicate key.
    """

    def refuse_constant(name: str) -> Any:
        raise ConfigError(f"{source}: {name} is not a JSON number")

    def refuse_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in pairs:
            if key in out:
                raise ConfigError(one_line(f"{source}: key {short_repr(key)} is given twice in one object"))
            out[key] = value
        return out

    try:
        return json.loads(text, parse_constant=refuse_constant, object_pairs_hook=refuse_duplicates)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{source}: not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})") from None
    except RecursionError:
        raise ConfigError(f"{source}: not valid JSON: nested too deeply") from None


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing what makes a YAML file mean something other than it says.

    * A key given twice in one mapping: PyYAML keeps the last silently, so a typo'd copy of a
      block would override the real one.
    * An alias (``*name``): anchors and aliases let a file of a few hundred bytes stand for a
      value of billions of items (the "billion laughs"); no handio file needs them.
    """

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise ComposerError(
                None,
                None,
                f"alias *{event.anchor} is not accepted (anchors and aliases are refused: write the value out)",
                event.start_mark,
            )
        return super().compose_node(parent, index)

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        seen: dict[Any, Any] = {}
        if isinstance(node, yaml.MappingNode):
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:
                    continue  # an unhashable key: the base class says so
                if first is not None:
                    raise ConstructorError(
                        None,
                        None,
                        f"key {short_repr(key)} is given twice in one mapping (first on line {first.line + 1})",
                        key_node.start_mark,
                    )
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep)


def _yaml_message(exc: yaml.YAMLError) -> str:
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        context = f" ({exc.context})" if exc.context and exc.problem else ""
        return f"{where}{exc.problem or exc.context}{context}"
    return str(exc)


def parse_yaml(text: str, source: str) -> Any:
    """Parse YAML text read from ``source`` with the strict safe loader (see :func:`load_yaml`).

    Raises:
        ConfigError: one line naming ``source``, the line and column and the problem.
    """
    loader = _StrictLoader(text)
    try:
        return loader.get_single_data()
    except yaml.YAMLError as exc:
        raise ConfigError(one_line(f"{source}: not valid YAML: {_yaml_message(exc)}")) from None
    except RecursionError:
        raise ConfigError(f"{source}: not valid YAML: nested too deeply") from None
    finally:
        loader.dispose()


def load_yaml(path: Path | str) -> Any:
    """Read a YAML (or JSON) file into plain data, safely.

    Only YAML's plain types are built (a safe load); a key given twice in one mapping and
    aliases (``*name``) are refused.

    Raises:
        ConfigError: one line naming the file: missing, unreadable, not UTF-8, not YAML.
    """
    return parse_yaml(read_text(path, "config file"), str(path))


def load_model(model: type[BaseModel], path: Path | str, *, context: Mapping[str, Any] | None = None) -> Any:
    """Load a YAML file into a pydantic model; validation errors name the file and field.

    Args:
        model: the pydantic model (its ``extra="forbid"`` and constraints do the checking).
        path: the file.
        context: pydantic validation context (validators that need to know more than the file,
            such as the signals a trial has, read it).

    Raises:
        ConfigError: the file is missing, not YAML, or a field has a bad value.
    """
    data = load_yaml(path)
    if data is None:
        raise ConfigError(f"{path}: the file is empty")
    return validate_model(model, data, str(path), context=context)


def validate_model(model: type[BaseModel], data: Any, source: str, *, context: Mapping[str, Any] | None = None) -> Any:
    """Validate plain data read from ``source`` into ``model``.

    Raises:
        ConfigError: one line ``source: field: message (got value)``.
    """
    try:
        return model.model_validate(data, context=dict(context) if context is not None else None)
    except ValidationError as exc:
        raise ConfigError(one_line(f"{source}: {format_validation_error(exc)}")) from None
    except RecursionError:
        raise ConfigError(f"{source}: nested too deeply") from None


def format_validation_error(exc: ValidationError) -> str:
    """One line for all problems: ``field.path: message (got value)``, joined by ``; ``.

    Values are quoted short (:func:`short_repr`) and the line is capped at
    :data:`MESSAGE_LIMIT` characters.
    """
    lines = []
    errors = exc.errors()
    for err in errors[:3]:
        loc = ".".join(str(p) for p in err["loc"]) or "<root>"
        msg = err["msg"].removeprefix("Value error, ")
        value = err.get("input")
        # A validator's own message names its value; quoting the whole list or mapping it
        # was given (or the mapping a missing field was sought in) adds nothing.
        if err["type"] in ("value_error", "missing") and isinstance(value, (Mapping, list, tuple)):
            lines.append(f"{loc}: {msg}")
        else:
            lines.append(f"{loc}: {msg} (got {short_repr(value)})")
    if len(errors) > 3:
        lines.append(f"and {len(errors) - 3} more")
    return one_line("; ".join(lines))
