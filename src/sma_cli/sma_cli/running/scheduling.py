"""How a real-time run's processes are scheduled by `sma run`. No ROS here.

In real time the recorder and the live view run niced (RECORDER_NICE), so that they yield the CPU
to the control path: the recorder's deep queues let it catch up, and its counts show it if it
could not; the live view loses its own samples. With `--rt-priority N` the control path (simulator
or virtual rig, bridge, MPC) runs under SCHED_FIFO at priority N, where the system allows it
(root, CAP_SYS_NICE or an rtprio limit); where it does not, the run refuses to start and says so.
Lockstep runs are scheduled as usual (they are paced by the graph, and the recorder must keep up
with it).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass

from sma_cli.errors import RunError

RECORDER_NICE = 10
NICED = ("recorder", "live_view")  # what only reads the graph, and may fall behind
CONTROL_PATH = ("mpc_node", "plant_sim", "sim_mpc", "hardware_bridge", "bridge_mpc", "virtual_rig")  # *_mpc: composed


@dataclass(frozen=True)
class Scheduling:
    realtime: bool
    rt_priority: int | None = None

    def command(self, name: str, command: list[str]) -> list[str]:
        """`command` of the run's process `name` ("PHASE-NODE"), under its scheduling."""
        if not self.realtime:
            return command
        node = name.split("-", 1)[-1]
        if node in NICED:
            return ["nice", "-n", str(RECORDER_NICE), *command]
        if self.rt_priority is not None and node in CONTROL_PATH:
            return ["chrt", "--fifo", str(self.rt_priority), *command]
        return command


def check_rt_priority(priority: int) -> None:
    """RunError unless processes started from here may run under SCHED_FIFO at `priority`."""
    low, high = os.sched_get_priority_min(os.SCHED_FIFO), os.sched_get_priority_max(os.SCHED_FIFO)
    if not low <= priority <= high:
        raise RunError(f"--rt-priority {priority}: SCHED_FIFO priorities are {low} to {high}")
    if shutil.which("chrt") is None:
        raise RunError("--rt-priority: the chrt command (util-linux) is not installed")
    probe = subprocess.run(["chrt", "--fifo", str(priority), "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        raise RunError(f"--rt-priority {priority}: this system does not allow real-time scheduling "
                       f"({probe.stderr.strip()}); run as root, grant CAP_SYS_NICE or an rtprio limit "
                       "(ulimit -r, /etc/security/limits.conf), or leave --rt-priority out")
