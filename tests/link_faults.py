"""A test helper for the shadow-can link tests in and across processes."""

from handio.errors import DeviceTimeout, HandOperationError
from handio.interface import HandInterface
from handio.testing import eventually


def error_after(hand: HandInterface, fault) -> tuple[Exception, float]:
    """The error ``fault()`` makes ``hand.read`` raise, and the seconds on the hand's clock from
    the send of the newest answered cycle to the read that raised it.
    """
    last = [hand.read(1.0).time]
    caught: list[tuple[Exception, float]] = []

    def failed() -> bool:
        try:
            last[0] = hand.read(timeout=0).time
        except (DeviceTimeout, HandOperationError) as exc:
            caught.append((exc, hand.clock.now()))
            return True
        return False

    fault()
    assert eventually(failed, timeout=5.0), "the fault never surfaced"
    exc, at = caught[0]
    return exc, at - last[0]
