"""Backends by URL: ``open_hand("mujoco://screw_cap")``, ``open_glove("cyberglove:///dev/ttyUSB0")``.

A backend is a class with a ``from_url(url: BackendURL)`` classmethod, registered under its URL
scheme in the ``handio.backends`` entry-point group (the built-ins in handio's own
``pyproject.toml``, a third-party driver in its own)::

    [project.entry-points."handio.backends"]
    my-hand = "my_package.hand:MyHand"

Classes are imported only when their scheme is opened, so a missing optional dependency only
matters to the user of that backend. :func:`register_backend` adds one at run time (tests,
notebooks).

A backend declares its query options once, as a :class:`URLOptions` model (types, bounds,
defaults), and reads them with ``url.options(MyOptions)``: an unknown option is refused with the
closest known name, a value of the wrong type or outside its bounds with the option and value::

    class MyOptions(URLOptions):
        rate: float = Field(100.0, gt=0, le=10_000, description="Hz")

    @classmethod
    def from_url(cls, url, **overrides):
        return cls(**url.options(MyOptions).model_dump(), **overrides)
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Any, TypeVar
from urllib.parse import parse_qsl, urlsplit

from pydantic import BaseModel, ConfigDict, ValidationError

from handio.errors import BackendNotAvailableError, ConfigError
from handio.interface import GloveInterface, HandInterface, TactileInterface

ENTRY_POINT_GROUP = "handio.backends"

_runtime: dict[str, str] = {}



class URLOptions(BaseModel):
    """Base class of a backend's URL options: one field per option, with its type and bounds.

    Unknown options are refused (``extra="forbid"``) and so are NaN and infinities, so a typo
    or a bad value never silently runs the default. Values arrive as strings and are
    converted by pydantic (``"0.6"`` -> 0.6, ``"yes"`` -> True).
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


OptionsT = TypeVar("OptionsT", bound=URLOptions)


def check_options(model: type[OptionsT], values: Mapping[str, object], where: str) -> OptionsT:
    """Validate backend options (from a URL or a constructor's arguments) against ``model``.

    Backends call this from ``__init__`` too, so that a value given in Python meets the same
    bounds as one given in a URL.

    Args:
        model: the options model.
        values: option name -> value (strings from a URL, or Python values).
        where: what to name in a message: the URL as given, or the class.

    Raises:
        ConfigError: one line naming ``where``, the option and its value.
    """
    known = sorted(model.model_fields)
    unknown = sorted(set(values) - set(known))
    if unknown:
        hints = []
        for key in unknown:
            close = difflib.get_close_matches(key, known, n=1)
            if close:
                hints.append(repr(close[0]) if len(unknown) == 1 else f"{close[0]!r} for {key!r}")
        hint = f"; did you mean {', '.join(hints)}?" if hints else ""
        raise ConfigError(f"{where}: unknown option(s) {unknown}{hint} (known: {', '.join(known) or 'none'})")
    try:
        return model.model_validate(dict(values))
    except ValidationError as exc:
        problems = []
        for err in exc.errors():
            key = str(err["loc"][0]) if err["loc"] else ""
            shown = f"{key}={values[key]!r}" if key in values else key or "options"
            problems.append(f"option {shown}: {err['msg']}")
        raise ConfigError(f"{where}: {'; '.join(problems)}") from None


@dataclass(frozen=True)
class BackendURL:
    """A parsed backend URL ``scheme://netloc/path?key=value``.

    Attributes:
        scheme: the backend name.
        netloc: host part (``mujoco://screw_cap`` puts the scene here).
        path: path part (``cyberglove:///dev/ttyUSB0`` puts the device here).
        query: the ``key=value`` options, as strings.
        text: the URL as given, for error messages.
    """

    scheme: str
    netloc: str
    path: str
    query: dict[str, str] = field(default_factory=dict)
    text: str = ""

    @property
    def target(self) -> str:
        """``netloc`` and ``path`` joined: the thing the URL points at."""
        return self.netloc + self.path

    def options(self, model: type[OptionsT]) -> OptionsT:
        """The query options, checked and converted by the backend's options model.

        Args:
            model: the backend's :class:`URLOptions` subclass (field names are option names).

        Raises:
            ConfigError: an unknown option (with the closest known name), or a value of the
                wrong type or outside its bounds; the message names the URL, option and value.
        """
        return check_options(model, self.query, self.text)


def parse_url(url: str) -> BackendURL:
    """Split a backend URL into its parts.

    Raises:
        ConfigError: there is no ``scheme://``, or an option is given twice.
    """
    if "://" not in url:
        raise ConfigError(f"backend URL {url!r} has no scheme; expected e.g. 'mujoco://screw_cap'")
    parts = urlsplit(url)
    pairs = parse_qsl(parts.query, keep_blank_values=True)
    query = dict(pairs)
    if len(query) < len(pairs):
        # dict() would keep the last silently; two values for one option are a mistake.
        twice = sorted({k for k, _ in pairs if [p for p, _ in pairs].count(k) > 1})
        raise ConfigError(f"{url}: option(s) {twice} given more than once")
    return BackendURL(scheme=parts.scheme, netloc=parts.netloc, path=parts.path, query=query, text=url)


def register_backend(scheme: str, target: str) -> None:
    """Register ``"module:Class"`` under ``scheme`` for this process (before entry points)."""
    _runtime[scheme] = target


def available_backends() -> dict[str, str]:
    """Scheme -> ``"module:Class"`` of every backend found."""
    found = {ep.name: ep.value for ep in entry_points(group=ENTRY_POINT_GROUP)}
    found.update(_runtime)
    return dict(sorted(found.items()))


def backend_class(scheme: str) -> type:
    """Import and return the class registered for ``scheme``.

    Raises:
        BackendNotAvailableError: unknown scheme ("did you mean"), or its import failed (the
            message names the missing module).
    """
    backends = available_backends()
    if scheme not in backends:
        close = difflib.get_close_matches(scheme, backends, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise BackendNotAvailableError(f"no backend {scheme!r}{hint} (available: {', '.join(backends) or 'none'})")
    module_name, _, class_name = backends[scheme].partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise BackendNotAvailableError(
            f"backend {scheme!r} could not be imported ({exc}); install the dependency it names"
        ) from exc
    try:
        return getattr(module, class_name)
    except AttributeError:
        raise BackendNotAvailableError(
            f"backend {scheme!r}: module {module_name!r} has no class {class_name!r}"
        ) from None


def _open(url: str, kind: type[Any], **overrides: Any) -> Any:
    # ``kind`` is an abstract interface, so it is a plain ``type``; each public opener below
    # states the interface it returns.
    parsed = parse_url(url)
    cls: Any = backend_class(parsed.scheme)
    if not issubclass(cls, kind):
        raise ConfigError(f"{url!r}: backend {parsed.scheme!r} is a {cls.__name__}, not a {kind.__name__}")
    return cls.from_url(parsed, **overrides)


def open_hand(url: str, **overrides: Any) -> HandInterface:
    """Open a hand by URL, e.g. ``mujoco://screw_cap?seed=1`` or ``shadow-can://?channel=can0``.

    Keyword overrides go to the backend's ``from_url`` (e.g. ``safety=SafetyConfig(...)``).
    """
    return _open(url, HandInterface, **overrides)


def open_glove(url: str, **overrides: Any) -> GloveInterface:
    """Open a data-glove by URL, e.g. ``cyberglove:///dev/ttyUSB0?sensors=22``."""
    return _open(url, GloveInterface, **overrides)


def open_tactile(url: str, **overrides: Any) -> TactileInterface:
    """Open fingertip tactile sensors by URL."""
    return _open(url, TactileInterface, **overrides)
