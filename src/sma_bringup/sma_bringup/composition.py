"""How a plant node and the MPC are joined in one process (`sim_mpc`, `bridge_mpc`): samples and
commands by direct call, as rclcpp's intra-process communication would carry them (rclpy has
none), every message still published for the recorder and any other subscriber."""

from __future__ import annotations

from rclpy.node import Node

from sma_hardware_bridge.hardware_bridge_node import HardwareBridgeNode
from sma_mpc_controller.mpc_node import MpcNode
from sma_plant_sim.plant_sim_node import PlantSimNode


def connect(nodes: list[Node]) -> None:
    """`run_nodes`'s connect for [plant, mpc], before either is configured."""
    plant, mpc = nodes
    assert isinstance(plant, PlantSimNode | HardwareBridgeNode) and isinstance(mpc, MpcNode)
    mpc.take_samples_from(plant)
    mpc.hand_commands_to(plant.take_commands_directly())
