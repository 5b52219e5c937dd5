"""`play` sends the messages of one time step in the order they were recorded, each step's /clock
first (once per step), never reordered by topic."""

from pathlib import Path

from mcap.reader import make_reader

from sma_recording.play import play

BAG = Path(__file__).resolve().parents[3] / "bags" / "paper-simulation" / "closed_loop"


class Sent:
    """A node whose publishers append (topic, what) to one shared list."""

    def __init__(self):
        self.sent = []

    def create_publisher(self, _msg_type, topic, _qos):
        sent = self.sent

        class Publisher:
            def publish(self, message):
                sent.append((topic, message))

            def get_subscription_count(self):
                return 0

            def wait_for_all_acked(self, _timeout):
                return True

        return Publisher()


def test_messages_sharing_a_stamp_go_out_in_recorded_order_with_the_steps_clock_first():
    with (BAG / "closed_loop.mcap").open("rb") as stream:
        recorded = [(channel.topic, message.log_time)
                    for _, channel, message in make_reader(stream).iter_messages(log_time_order=False)]
    # The file's own order, stably by stamp (the recorder writes as messages arrive), recorded /clock left out.
    expected = [(topic, stamp) for topic, stamp in sorted(recorded, key=lambda item: item[1]) if topic != "/clock"]
    node = Sent()
    assert play(node, BAG, rate=1e6, clock=True) == len(expected)
    sent, clock_ns, clocks = [], None, []
    for topic, message in node.sent:
        if topic == "/clock":
            clock_ns = message.clock.sec * 10**9 + message.clock.nanosec
            clocks.append(clock_ns)
        else:
            sent.append((topic, clock_ns))  # under the clock last sent
    assert sent == expected  # recorded order, each message after its own step's clock
    assert clocks == sorted({stamp for _, stamp in expected})  # once per step, in time order
