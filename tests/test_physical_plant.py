"""Against physics its linear thermal model does not know (Joule heating u^2/R, 58 W at 8 V where
the model's power is bounded by 1 W), the controller's safety layer keeps the wire near its cutoff."""

import json

from conftest import sma
from rosbags.rosbag2 import Reader

from sma_bringup.bag_format import typestore

CUTOFF_C = 60.0  # paper-simulation: upper limit 55 degC + 5 K
RELEASE_C = 55.0


def test_over_temperature_cutoff_holds_the_physical_wire(ros_env, tmp_path):
    out = tmp_path / "physical"
    result = sma("run", "paper-simulation", "--set", "plant.kind=physical", "--set", "duration_s=5.0",
                 "--out", str(out), env=ros_env)
    assert result.returncode == 0, result.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["temperature_c"]["max"] < CUTOFF_C + 1.0  # one period of 58 W past the cutoff at most
    store, temperature, zero_for_heat = typestore(), None, []
    with Reader(out / "closed_loop") as reader:
        for connection, _, raw in reader.messages():
            msg = store.deserialize_cdr(raw, connection.msgtype)
            if connection.topic == "/wire_temperature":
                temperature = msg.temperature
            elif connection.topic == "/mpc_diagnostics" and msg.safety_action == msg.SAFETY_ZERO_OVER_TEMPERATURE:
                zero_for_heat.append((temperature, msg.voltage))
    assert zero_for_heat, "the cutoff never acted"
    assert all(voltage == 0.0 for _, voltage in zero_for_heat)
    assert all(t >= RELEASE_C for t, _ in zero_for_heat)  # latched only until back below the limit
