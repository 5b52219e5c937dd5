"""`sim_mpc`: the plant simulator and the MPC in one process, on one executor (`sma run --compose`).

The nodes are the same as in their own processes: the same names, services and lifecycle, their
parameters from one `--params-file` with a section for each. Between the two, samples and commands
go by direct call (`composition.py`); every message is still published, for the recorder and any
other subscriber. In lockstep the simulator applies each answer in turn, the executor running only
every LOCKSTEP_TICKS_PER_TURN ticks, and Fast DDS publishes from a thread of its own
(RMW_FASTRTPS_PUBLICATION_MODE=ASYNCHRONOUS, which `sma run --compose` sets for this process in
lockstep; export it yourself when starting it otherwise). paper-experiment then ran at 3,230-3,650
ticks/s with the recorder beside it, against 1,410-1,960 with each message sent synchronously and
each command through the executor, and 1,100-1,410 in two processes. In real time the MPC gets each
sample before it goes out on the topics, and the simulator holds each command before it is
published: command latency median 98-99 us, p99 181-237 us, 0.12-0.14 % late, against 150-169 us,
276-281 us and 0.21-0.29 % with the command published first, side by side.
"""

from __future__ import annotations

from sma_bringup.composition import connect
from sma_common.node_main import run_nodes
from sma_mpc_controller.mpc_node import MpcNode
from sma_plant_sim.plant_sim_node import PlantSimNode


def main(args: list[str] | None = None) -> None:
    # The simulator first, so that it stops last: the MPC's final 0 V reaches it and the recorder.
    run_nodes([PlantSimNode, MpcNode], args, connect)
