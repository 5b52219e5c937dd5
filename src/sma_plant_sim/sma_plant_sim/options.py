"""How `plant_sim_node` is run: its parameters, each declared once. No ROS here."""

from __future__ import annotations

from dataclasses import dataclass

from sma_beam_model.settings import check_ranges, setting
from sma_common import published_counts


@dataclass(frozen=True, kw_only=True)
class SimulatorOptions:
    scenario: str = setting("paper-simulation", "Shipped scenario name or scenario YAML file", read_only=True)
    model_file: str = setting("", "Model YAML file or shipped model; empty: the scenario's", read_only=True)
    plant_kind: str = setting("", "Simulated plant: linear (eq. 29) or physical (Joule heating through the "
                              "rectifier); empty: the scenario's plant.kind", read_only=True)
    lockstep: bool = setting(True, "Lockstep with the controller on /clock (true) or real time on a wall timer "
                             "(false)", read_only=True)
    open_loop: bool = setting(False, "Ignore commands: u = 0, or the scenario's chirp", read_only=True)
    autostart: bool = setting(False, "Start as soon as every measurement topic has expected_subscribers "
                              "subscribers, instead of waiting for ~/start", read_only=True)
    stats_file: str = setting("", "Where to write the run's statistics (JSON); empty: nowhere", read_only=True)
    published_counts_file: str = setting("", published_counts.DESCRIPTION, read_only=True)
    expected_subscribers: int = setting(0, "~/start and autostart wait until every measurement topic has this "
                                        "many subscribers", low=0, high=1000, read_only=True)
    open_loop_period_s: float = setting(0.0005, "Lockstep open loop: wall time between samples (nothing to "
                                        "wait for, so paced)", unit="s", low=1e-6, high=10.0, read_only=True)

    def __post_init__(self) -> None:
        check_ranges(self)
