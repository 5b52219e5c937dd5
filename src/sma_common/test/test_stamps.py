from sma_common.stamps import from_nanoseconds, to_nanoseconds


def test_stamps_round_trip_through_nanoseconds():
    for nanoseconds in (0, 1, 999_999_999, 1_000_000_000, 12_345_678_901_234):
        assert to_nanoseconds(from_nanoseconds(nanoseconds)) == nanoseconds

