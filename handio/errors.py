"""Errors raised by handio and its backends.

The tree is shallow and split by phase, in the manner of python-can::

    HandIOError
    ├── ConfigError (also a ValueError)       bad config file or argument value
    ├── BackendNotAvailableError              unknown backend name or missing extra
    │                                         (also a NotImplementedError)
    ├── HandInitializationError               a device could not be opened or configured
    ├── HandOperationError                    a call failed on an open device, or after close()
    │   ├── ProtocolError                     bytes or frames that break the wire format
    │   └── SafetyViolation                   a command the safety filter refused
    └── DeviceTimeout (also a TimeoutError)   a read or an answer did not arrive in time

Every message names the field and quotes the bad value, so a user can fix the input
without reading the source.
"""

from __future__ import annotations


class HandIOError(Exception):
    """Base class of every error raised by handio."""


class ConfigError(HandIOError, ValueError):
    """A configuration file or argument has a bad field or value."""


class BackendNotAvailableError(HandIOError, NotImplementedError):
    """No backend is registered under a name, or its optional dependency is missing."""


class HandInitializationError(HandIOError):
    """A device could not be opened or configured."""


class HandOperationError(HandIOError):
    """An operation on an open device failed, or the device was already closed."""


class ProtocolError(HandOperationError):
    """Received bytes or frames that do not follow the wire format."""


class SafetyViolation(HandOperationError):
    """The safety filter refused a command (for example a target beyond a limit in reject mode)."""


class DeviceTimeout(HandIOError, TimeoutError):
    """A read or an expected answer did not arrive within its timeout."""
