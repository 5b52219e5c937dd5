"""What `sma replay-controller` calls agreeing: every tick answered, each within the tolerance;
and which bags it can replay at all."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from sma_beam_model.errors import ConfigError
from sma_cli.replay import ReplayResult, recorded_configs
from sma_common import topics
from sma_recording.errors import BagError
from sma_recording.reader import read_run

SHIPPED = Path(__file__).resolve().parents[3] / "bags" / "paper-simulation" / "closed_loop"


def test_a_replay_agrees_only_when_every_tick_is_answered_within_the_tolerance():
    last_bits = ReplayResult(ticks=3, compared=3, identical=2, max_abs_difference_v=5.7e-11)
    assert not last_bits.agrees()  # the default: identical
    assert last_bits.agrees(1e-9) and not last_bits.agrees(1e-12)
    assert ReplayResult(ticks=3, compared=3, identical=3, max_abs_difference_v=0.0).agrees()
    assert not ReplayResult(ticks=3, compared=2, identical=2, max_abs_difference_v=0.0).agrees(1.0)


def test_the_controller_is_rebuilt_from_the_recorded_settings_and_a_bag_without_them_is_refused():
    bag = read_run(SHIPPED)
    ((stamp, config),) = recorded_configs(bag)  # the shipped run never changed its settings
    assert stamp <= bag.get(topics.TIP_DEFLECTION).stamp_ns[0] and config.scenario == bag.scenario
    unset = dataclasses.replace(bag, series={k: v for k, v in bag.series.items() if k != f"/{topics.MPC_SETTINGS}"})
    with pytest.raises(BagError, match="no mpc_settings recorded"):
        recorded_configs(unset)


def test_settings_recorded_before_a_parameter_existed_are_refused_naming_it():
    bag = read_run(SHIPPED)
    name = f"/{topics.MPC_SETTINGS}"
    settings = bag.series[name]
    older = [json.dumps({k: v for k, v in json.loads(text).items() if k != "offset_free"})
             for text in settings.fields["parameters_json"]]
    damaged = dataclasses.replace(bag, series={**bag.series, name: dataclasses.replace(
        settings, fields={"parameters_json": np.array(older)})})
    with pytest.raises(ConfigError, match="mpc_settings: has no parameter offset_free: recorded by an older MPC"):
        recorded_configs(damaged)
