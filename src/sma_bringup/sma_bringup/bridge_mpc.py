"""`bridge_mpc`: the hardware bridge and the MPC in one process, on one executor (`sma run --rig
RIG --compose`).

The nodes are the same as in their own processes: the same names, services, lifecycle and shield,
their parameters from one `--params-file` with a `hardware_bridge` and an `mpc_node` section. The
bridge's I/O thread hands each sample to the MPC, whose tick runs there, and the MPC hands its
command straight to the shield and the device (`composition.py`); every message is still
published, after the write. A rig's sample then reaches the device's answer without crossing the
middleware twice.
"""

from __future__ import annotations

from sma_bringup.composition import connect
from sma_common.node_main import run_nodes
from sma_hardware_bridge.hardware_bridge_node import HardwareBridgeNode
from sma_mpc_controller.mpc_node import MpcNode


def main(args: list[str] | None = None) -> None:
    # The bridge first, so that it stops last: the MPC's final 0 V reaches the device, then the
    # bridge's own.
    run_nodes([HardwareBridgeNode, MpcNode], args, connect)
