"""A loopback virtual CAN bus over the socketcand protocol (``handio vcan-server``).

See :mod:`backends.vcan.server`.
"""

from backends.vcan.server import ServerStats, SocketcandServer, format_frame, parse_send

__all__ = ["ServerStats", "SocketcandServer", "format_frame", "parse_send"]
