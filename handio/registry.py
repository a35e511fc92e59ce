"""Backends by URL: ``open_hand("mujoco://screw_cap")``, ``open_glove("cyberglove:///dev/ttyUSB0")``.

A backend is a class with a ``from_url(url: BackendURL)`` classmethod, registered under its URL
scheme in the ``handio.backends`` entry-point group (the built-ins in handio's own
``pyproject.toml``, a third-party driver in its own)::

    [project.entry-points."handio.backends"]
    my-hand = "my_package.hand:MyHand"

Classes are imported only when their scheme is opened, so a missing optional dependency only
matters to the user of that backend. :func:`register_backend` adds one at run time (tests,
notebooks).
"""

from __future__ import annotations

import difflib
import importlib
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Any, TypeVar
from urllib.parse import parse_qsl, urlsplit

from handio.errors import BackendNotAvailableError, ConfigError
from handio.interface import GloveInterface, HandInterface, TactileInterface

ENTRY_POINT_GROUP = "handio.backends"

_runtime: dict[str, str] = {}

T = TypeVar("T")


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

    def option(self, key: str, default: T, kind: type[T] = str) -> T:  # type: ignore[assignment]
        """A query option converted to ``kind``.

        Raises:
            ConfigError: the value does not convert; the message names the option.
        """
        if key not in self.query:
            return default
        raw = self.query[key]
        try:
            if kind is bool:
                if raw.lower() not in ("1", "0", "true", "false", "yes", "no"):
                    raise ValueError(raw)
                return raw.lower() in ("1", "true", "yes")  # type: ignore[return-value]
            return kind(raw)  # type: ignore[call-arg]
        except ValueError:
            raise ConfigError(
                f"{self.text}: option {key}={raw!r} is not a valid {kind.__name__}"
            ) from None


def parse_url(url: str) -> BackendURL:
    """Split a backend URL into its parts.

    Raises:
        ConfigError: there is no ``scheme://``.
    """
    if "://" not in url:
        raise ConfigError(f"backend URL {url!r} has no scheme; expected e.g. 'mujoco://screw_cap'")
    parts = urlsplit(url)
    return BackendURL(
        scheme=parts.scheme,
        netloc=parts.netloc,
        path=parts.path,
        query=dict(parse_qsl(parts.query, keep_blank_values=True)),
        text=url,
    )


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
        raise BackendNotAvailableError(
            f"no backend {scheme!r}{hint} (available: {', '.join(backends) or 'none'})"
        )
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


def _open(url: str, kind: type[T], **overrides: Any) -> T:
    parsed = parse_url(url)
    cls = backend_class(parsed.scheme)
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
