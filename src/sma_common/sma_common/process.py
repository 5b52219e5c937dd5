"""One ROS process: DDS discovery kept on this machine, rclpy up, and our own SIGINT/SIGTERM handling."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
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


PR_SET_PDEATHSIG = 1  # linux/prctl.h


def stop_with_parent() -> bool:
    """Have the kernel send this process SIGTERM when its parent dies (Linux; elsewhere nothing):
    a launcher killed or stopped by SIGTERM (`ros2 launch` under systemd or docker, upstream
    launch#666) leaves no node commanding a voltage, each stops safely at 0 V. False when the
    parent died while this was being set (this process was handed to init or a subreaper).
    Under systemd, whose services' parent is PID 1, nothing changes: PID 1 does not die."""
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    return os.getppid() == parent


@contextmanager
def ros_process(args: Sequence[str] | None = None, interrupt: bool = False,
                exiting: bool = False) -> Iterator[threading.Event]:
    """rclpy initialised for this process until the block ends. SIGINT and SIGTERM set the event
    yielded (or, with `interrupt`, raise KeyboardInterrupt in the main thread) instead of rclpy's
    own handler, which would shut the middleware down before a node could publish its last 0 V or
    a recorder close its bag. With `exiting` (a node's process, which ends with the block) they are
    ignored afterwards instead of restored: a second signal while it shuts down (launch sends its
    own SIGINT after the terminal's) would otherwise kill it by signal, exit code -2; and the
    process gets SIGTERM when its parent dies (see `stop_with_parent`)."""
    configure_middleware()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    if exiting and not stop_with_parent():
        stop.set()  # the parent is gone already

    signalled = False

    def on_signal(_signum: int, _frame: FrameType | None) -> None:
        # Once only: a second signal runs this handler inside the first one's stop.set(), whose
        # lock it would then wait for forever (a recorder hung so, after launch's SIGINT and the
        # kernel's SIGTERM); and the stop under way must not be interrupted.
        nonlocal signalled
        if signalled:
            return
        signalled = True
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
