"""`sim_mpc`: the plant simulator and the MPC in one process, on one executor (`sma run --compose`).

The nodes are the same as in their own processes: the same names, services and lifecycle, their
parameters from one `--params-file` with a section for each. Between two nodes of one process
Fast DDS delivers without a process hop, which lockstep waits on twice a tick: paper-experiment
ran at about 2,000 ticks/s with the recorder beside it, against about 1,100 in two processes.
"""

from __future__ import annotations

from sma_common.node_main import run_nodes
from sma_mpc_controller.mpc_node import MpcNode
from sma_plant_sim.plant_sim_node import PlantSimNode


def main(args: list[str] | None = None) -> None:
    # The simulator first, so that it stops last: the MPC's final 0 V reaches it and the recorder.
    run_nodes([PlantSimNode, MpcNode], args)
