"""builtin_interfaces/Time <-> nanoseconds (int)."""

from builtin_interfaces.msg import Time

NANOSECONDS_PER_SECOND = 1_000_000_000


def to_nanoseconds(stamp: Time) -> int:
    return int(stamp.sec) * NANOSECONDS_PER_SECOND + int(stamp.nanosec)


def from_nanoseconds(nanoseconds: int) -> Time:
    seconds, remainder = divmod(int(nanoseconds), NANOSECONDS_PER_SECOND)
    return Time(sec=seconds, nanosec=remainder)
