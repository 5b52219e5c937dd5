"""A rig's calibration: every raw channel to SI by gain and offset (a YAML file). No ROS here.

    laser:            {gain: 0.002, offset: 0.0}   # sensor V -> tip deflection [m]
    voltage_monitor:  {gain: 2.0, offset: 0.0}     # monitor V -> amplifier output [V]
    current_monitor:  {gain: 1.0, offset: 0.0}     # monitor V -> amplifier current [A]
    temperature:      {gain: 10.0, offset: 0.0}    # optional: channel V -> wire temperature [degC]
    power:            {gain: 1.0, offset: 0.0}     # optional: power transducer V -> wire power [W]
    amplifier_gain: 2.0                            # amplifier output [V] per DAQ output [V]
    output_range_v: 10.0                           # the DAQ's analog output is within ±this [V]
    key_file: rig.key                              # the link's pre-shared key (udp, serial: required)
    device_watchdog_ms: 3.0                        # optional: the rig's watchdog timeout [ms]

The key file (relative to the calibration's folder) holds the key as hex, readable by its owner
only (`sma rig-key FILE` makes one). The rig falls to 0 V by itself when no valid command came
for `device_watchdog_ms`; the bridge refuses a rig that reports a longer one. Without it, the
watchdog is 3 sample periods.

Power is the power channel's where the rig has a power transducer, else the measured voltage
times the measured current. Without a `temperature` entry the
bridge publishes no wire_temperature, and the MPC's estimator predicts it from the power.
A file with a missing, unknown, non-numeric, non-finite or zero-gain field is refused, naming it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from ament_index_python.packages import get_package_share_directory

from sma_beam_model.errors import ConfigError

from .protocol import SampleFrame
from .session import load_key, write_key

CHANNELS = ("laser", "voltage_monitor", "current_monitor", "temperature", "power")
REQUIRED = ("laser", "voltage_monitor", "current_monitor", "amplifier_gain", "output_range_v")
OPTIONAL = ("key_file", "device_watchdog_ms")
DEFAULT_WATCHDOG_PERIODS = 3


@dataclass(frozen=True)
class Linear:
    gain: float
    offset: float

    def __call__(self, raw: float) -> float:
        return self.gain * raw + self.offset


@dataclass(frozen=True)
class CalibratedSample:
    """A rig sample in SI units (a `sma_common.sensors.Readout`)."""

    deflection_m: float
    voltage_v: float
    current_a: float
    power_w: float
    temperature_c: float | None


@dataclass(frozen=True)
class Calibration:
    laser: Linear
    voltage_monitor: Linear
    current_monitor: Linear
    temperature: Linear | None
    power: Linear | None
    amplifier_gain: float
    output_range_v: float
    key: bytes | None = None  # the link's pre-shared key (from key_file)
    device_watchdog_s: float | None = None  # None: DEFAULT_WATCHDOG_PERIODS sample periods

    def watchdog_s(self, sample_time_s: float) -> float:
        """The rig's watchdog timeout at this sample period."""
        return self.device_watchdog_s or DEFAULT_WATCHDOG_PERIODS * sample_time_s

    def calibrated(self, frame: SampleFrame) -> CalibratedSample:
        voltage, current = self.voltage_monitor(frame.voltage_monitor_v), self.current_monitor(frame.current_monitor_v)
        temperature = None
        if self.temperature is not None and frame.temperature_v is not None:
            temperature = self.temperature(frame.temperature_v)
        power = voltage * current
        if self.power is not None and frame.power_v is not None:
            power = self.power(frame.power_v)
        return CalibratedSample(self.laser(frame.laser_v), voltage, current, power, temperature)

    def output_v(self, amplifier_v: float) -> float:
        """The DAQ output that makes the amplifier give `amplifier_v`, within the output range."""
        return min(max(amplifier_v / self.amplifier_gain, -self.output_range_v), self.output_range_v)


def load_calibration(path: str | Path) -> Calibration:
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError("calibration", f"cannot read it: {error}", path) from None
    try:
        return calibration_from_dict(data, Path(path).parent)
    except ConfigError as error:
        raise error if error.source else error.in_file(path) from None


def with_new_key(calibration: Path, folder: Path) -> Path:
    """A copy of `calibration` in `folder` naming a new random key beside it (a virtual rig's run:
    a key file in the repository would be readable by everyone)."""
    data = yaml.safe_load(calibration.read_text())
    write_key(folder / "rig.key")
    copy = folder / "calibration.yaml"
    copy.write_text(yaml.safe_dump({**data, "key_file": "rig.key"}, sort_keys=False))
    return copy


def calibration_from_dict(data: Any, folder: Path | None = None) -> Calibration:
    """The calibration `data` describes; a relative key_file is found in `folder`."""
    if not isinstance(data, dict):
        raise ConfigError("calibration", "must be a mapping of channels")
    unknown = sorted(set(data) - set(CHANNELS) - set(REQUIRED) - set(OPTIONAL))
    if unknown:
        raise ConfigError(unknown[0], f"unknown field (known: {', '.join(CHANNELS + REQUIRED[3:] + OPTIONAL)})")
    for name in REQUIRED:
        if name not in data:
            raise ConfigError(name, "missing")
    amplifier_gain = _number(data, "amplifier_gain")
    output_range = _number(data, "output_range_v")
    if output_range <= 0.0:
        raise ConfigError("output_range_v", f"must be positive, got {output_range}")
    watchdog_s = None
    if "device_watchdog_ms" in data:
        watchdog_s = _number(data, "device_watchdog_ms") * 1e-3
        if watchdog_s <= 0.0:
            raise ConfigError("device_watchdog_ms", f"must be positive, got {data['device_watchdog_ms']}")
    key = None
    if "key_file" in data:
        if not isinstance(data["key_file"], str) or not data["key_file"]:
            raise ConfigError("key_file", f"must be a file name, got {data['key_file']!r}")
        key = load_key((folder or Path.cwd()) / data["key_file"])
    return Calibration(_linear(data, "laser"), _linear(data, "voltage_monitor"), _linear(data, "current_monitor"),
                       _linear(data, "temperature") if "temperature" in data else None,
                       _linear(data, "power") if "power" in data else None, amplifier_gain, output_range,
                       key, watchdog_s)


def _linear(data: dict[str, Any], channel: str) -> Linear:
    entry = data[channel]
    if not isinstance(entry, dict):
        raise ConfigError(channel, "must be a mapping with gain and offset")
    unknown = sorted(set(entry) - {"gain", "offset"})
    if unknown:
        raise ConfigError(f"{channel}.{unknown[0]}", "unknown field (known: gain, offset)")
    if "gain" not in entry:
        raise ConfigError(f"{channel}.gain", "missing")
    return Linear(_number(entry, "gain", channel), _number(entry, "offset", channel) if "offset" in entry else 0.0)


def _number(data: dict[str, Any], key: str, prefix: str = "") -> float:
    field = f"{prefix}.{key}" if prefix else key
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(field, f"must be a number, got {value!r}")
    if not math.isfinite(value):
        raise ConfigError(field, f"must be finite, got {value}")
    if key.endswith("gain") and value == 0.0:
        raise ConfigError(field, "must not be zero")
    return float(value)


def virtual_rig_calibration() -> Path:
    """The virtual rig's own calibration, installed with this package."""
    return Path(get_package_share_directory("sma_hardware_bridge")) / "config" / "virtual_rig.yaml"
