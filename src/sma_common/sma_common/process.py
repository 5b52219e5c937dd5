"""One ROS process: DDS discovery kept on this machine, rclpy up, and our own SIGINT/SIGTERM handling."""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

import rclpy
from rclpy.signals import SignalHandlerOptions

DISCOVERY_RANGE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
# Where Fast DDS looks for an XML profile file: 2.x (Jazzy) reads the first, 3.x the second.
FASTDDS_PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
FASTDDS_PROFILE = Path(__file__).with_name("fastdds_profile.xml")


def configure_middleware() -> None:
    """DDS discovery stays on loopback unless the user chose otherwise (a multi-host rig sets
    SUBNET), and Fast DDS takes this project's writer defaults (see the profile) unless the user
    has a profile file of their own. Before rclpy.init: the middleware reads both then."""
    os.environ.setdefault(DISCOVERY_RANGE, "LOCALHOST")
    if not any(os.environ.get(name) for name in FASTDDS_PROFILE_VARIABLES):
        for name in FASTDDS_PROFILE_VARIABLES:
            os.environ[name] = str(FASTDDS_PROFILE)


@contextmanager
def ros_process(args: Sequence[str] | None = None, interrupt: bool = False,
                exiting: bool = False) -> Iterator[threading.Event]:
    """rclpy initialised for this process until the block ends. SIGINT and SIGTERM set the event
    yielded (or, with `interrupt`, raise KeyboardInterrupt in the main thread) instead of rclpy's
    own handler, which would shut the middleware down before a node could publish its last 0 V or
    a recorder close its bag. With `exiting` (a node's process, which ends with the block) they are
    ignored afterwards instead of restored: a second signal while it shuts down (launch sends its
    own SIGINT after the terminal's) would otherwise kill it by signal, exit code -2."""
    configure_middleware()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()

    def on_signal(_signum: int, _frame: FrameType | None) -> None:
        stop.set()
        if interrupt:
            raise KeyboardInterrupt

    previous = {signum: signal.signal(signum, on_signal) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_IGN if exiting else handler)
        rclpy.try_shutdown()
