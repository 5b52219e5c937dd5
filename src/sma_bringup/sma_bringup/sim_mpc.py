"""`sim_mpc`: the plant simulator and the MPC in one process, on one executor (`sma run --compose`).

The nodes are the same as in their own processes: the same names, services and lifecycle, their
parameters from one `--params-file` with a section for each. Between the two, samples and commands
go by direct call (`composition.py`); every message is still published, for the recorder and any
other subscriber. In lockstep the simulator applies each answer in turn, the executor running only
every LOCKSTEP_TICKS_PER_TURN ticks, and Fast DDS publishes from a thread of its own
(RMW_FASTRTPS_PUBLICATION_MODE=ASYNCHRONOUS, which `sma run --compose` sets for this process in
lockstep; export it yourself when starting it otherwise). In real time the MPC gets each sample
before it goes out on the topics, and the simulator holds each command before it is published.
What each of these gains: docs/performance.md, "The loop".
"""

from __future__ import annotations

from sma_bringup.composition import connect
from sma_common.node_main import run_nodes
from sma_mpc_controller.mpc_node import MpcNode
from sma_plant_sim.plant_sim_node import PlantSimNode


def main(args: list[str] | None = None) -> None:
    # The simulator first, so that it stops last: the MPC's final 0 V reaches it and the recorder.
    run_nodes([PlantSimNode, MpcNode], args, connect)
