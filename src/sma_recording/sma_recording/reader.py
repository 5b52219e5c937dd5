"""A run's bag read back into arrays: what the plant measured and what the MPC did, per tick."""

from __future__ import annotations

import contextlib
import json
import math
import struct
import zlib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from mcap.exceptions import EndOfFile, InvalidMagic, McapError
from mcap.records import Metadata
from mcap.stream_reader import CRCValidationError, StreamReader
from mcap.writer import MCAP0_MAGIC
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError
from zstandard import ZstdError

from sma_beam_model.model_file import BeamModels, parse_models
from sma_beam_model.scenario import Scenario, parse_scenario
from sma_beam_model.statespace import Matrix
from sma_common import topics
from sma_common.sensors import SENSOR_FIELDS
from sma_recording.bag_format import (
    MODEL_KEY,
    RECORDER_KEY,
    RUN_KEY,
    RUN_METADATA,
    SCENARIO_KEY,
    stamp_ns,
    typestore,
)
from sma_recording.errors import BagError


@dataclass(frozen=True)
class Series:
    """One topic's messages in bag order: stamps [ns] and the fields asked for."""

    stamp_ns: np.ndarray
    fields: dict[str, Matrix]

    def __len__(self) -> int:
        return int(self.stamp_ns.size)


@dataclass(frozen=True)
class RunBag:
    path: Path
    run: str  # closed_loop or open_loop
    scenario: Scenario
    scenario_text: str
    models: BeamModels
    recorder: dict[str, dict[str, int]]  # topic -> received, dropped
    message_counts: dict[str, int]  # topic -> messages in the bag
    series: dict[str, Series]  # topic -> series

    def get(self, topic: str) -> Series | None:
        """A topic's series, by its name without namespace ("tip_deflection")."""
        return self.series.get(_base_name(topic))


# A field named "name[0]" reads the first element of a sequence (NaN where it is empty).
FIRST_PREDICTED_TEMPERATURE = "predicted_temperature[0]"  # T(k+1) as the MPC predicted it at k
FIELDS: dict[str, tuple[str, ...]] = {
    **SENSOR_FIELDS,
    topics.VOLTAGE_COMMAND: ("voltage",),
    topics.MPC_DIAGNOSTICS: ("status", "solve_time", "tick_time", "iterations", "fallback_active",
                             "floor_yielded", "deadline_misses", "slack_temperature", "slack_power", "planned_voltage",
                             "status_name", "solver_name", "wire_heating_factor", "wire_heating_factor_std",
                             "wire_cooling_factor", "ambient_offset", FIRST_PREDICTED_TEMPERATURE),
    topics.MPC_SETTINGS: ("parameters_json",),
    topics.SHIELD_STATUS: ("samples", "trips", "clamped_commands", "malformed_frames", "sequence_errors",
                           "stale_samples", "device_silences", "link_errors", "forged_frames",
                           "device_watchdog_trips"),
}


def read_run(path: Path) -> RunBag:
    """Read a bag written by the recorder (its metadata holds the scenario and the counts). Messages
    are decoded with the definitions the bag carries, so a bag recorded before a message gained
    fields still reads."""
    with bag_errors(path):
        return _read_run(path)


def _read_run(path: Path) -> RunBag:
    series, counts, recorded = _read_series(path, FIELDS)
    custom = _custom_data(path, recorded)
    text = custom[SCENARIO_KEY]
    return RunBag(path, custom[RUN_KEY], parse_scenario(yaml.safe_load(text)), text,
                  parse_models(yaml.safe_load(custom[MODEL_KEY])), json.loads(custom[RECORDER_KEY]), counts, series)


def read_series(path: Path, fields: Mapping[str, tuple[str, ...]],
                progress: Callable[[float], None] | None = None) -> dict[str, Series]:
    """The `fields` of each topic (by base name) in any bag, sma's or not; `progress` gets the
    fraction of messages read now and then."""
    with bag_errors(path):
        return _read_series(path, fields, progress)[0]


@contextlib.contextmanager
def bag_errors(path: Path) -> Iterator[None]:
    """A bag that cannot be read, as one BagError naming it and the cause."""
    try:
        yield
    except (AnyReaderError, ReaderError, yaml.YAMLError, ZstdError, UnicodeDecodeError) as error:
        raise BagError(f"{path}: cannot read the bag: {' '.join(str(error).split())}{RECOVER_HINT}") from None


PROGRESS_EVERY = 50_000  # messages


RECOVER_HINT = " (`sma recover` rebuilds the bag from what is intact)"
FOOTER_BYTES = 1 + 8 + 20 + 8  # the footer record (opcode, length, two offsets, the CRC) and the magic


def check_integrity(path: Path) -> dict[str, str]:
    """The bag's MCAP files read through against their CRCs (every chunk, the data section as a
    whole, and the summary section; a bag written without CRCs, 0, passes): a flipped bit is a
    BagError, not a wrong number in a report. Returns the run's own record (scenario, model,
    phase; empty when the file has none), which only these CRCs protect."""
    recorded: dict[str, str] = {}
    check_metadata_file(path)
    for mcap_file in sorted(path.glob("*.mcap")):
        with mcap_file.open("rb") as stream:
            starts_as_mcap = stream.read(len(MCAP0_MAGIC)) == MCAP0_MAGIC
        if not starts_as_mcap:
            raise BagError(f"{mcap_file}: corrupt: it does not start as an MCAP file does (damaged magic bytes)"
                           f"{RECOVER_HINT}")
        try:
            with mcap_file.open("rb") as stream:
                for record in StreamReader(stream, validate_crcs=True).records:
                    if isinstance(record, Metadata) and record.name == RUN_METADATA:
                        recorded = dict(record.metadata)
            _check_summary_crc(mcap_file)
        except (EndOfFile, InvalidMagic, struct.error):
            raise BagError(f"{mcap_file}: truncated: its recorder never finalised it{RECOVER_HINT}") from None
        except UnicodeDecodeError:
            raise BagError(f"{mcap_file}: corrupt: a record's text is not UTF-8 (a damaged byte)"
                           f"{RECOVER_HINT}") from None
        except (McapError, CRCValidationError, ZstdError, RuntimeError) as error:
            raise BagError(f"{mcap_file}: corrupt: {' '.join(str(error).split())}{RECOVER_HINT}") from None
    return recorded


def check_metadata_file(path: Path) -> None:
    """BagError, in words of its own, for a bag whose metadata.yaml is missing, empty, not YAML or
    not rosbag2's (the readers' own messages name their internals)."""
    metadata = path / "metadata.yaml"
    if not metadata.is_file():
        raise BagError(f"{path}: no metadata.yaml: its recorder never finalised the bag{RECOVER_HINT}")
    try:
        content = yaml.safe_load(metadata.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        where = getattr(error, "problem_mark", None)
        line = f" (line {where.line + 1})" if where is not None else ""
        raise BagError(f"{metadata}: damaged: not YAML{line}{RECOVER_HINT}") from None
    if content is None:
        raise BagError(f"{metadata}: damaged: empty{RECOVER_HINT}")
    information = content.get("rosbag2_bagfile_information") if isinstance(content, dict) else None
    if not isinstance(information, dict):
        raise BagError(f"{metadata}: damaged: not rosbag2 bag metadata (no rosbag2_bagfile_information)"
                       f"{RECOVER_HINT}")
    missing = _missing_metadata_key(information)
    if missing:
        raise BagError(f"{metadata}: damaged: incomplete (no {missing}){RECOVER_HINT}")


# What a reader needs of rosbag2's metadata, and of each topic's entry in it.
METADATA_KEYS = ("version", "storage_identifier", "relative_file_paths", "duration", "starting_time",
                 "message_count", "topics_with_message_count")
TOPIC_KEYS = ("name", "type", "serialization_format")


def _missing_metadata_key(information: dict[str, Any]) -> str | None:
    """The first key of rosbag2's metadata that a cut-short file lacks, dotted; None if none."""
    for key in METADATA_KEYS:
        if key not in information:
            return key
    for index, entry in enumerate(information["topics_with_message_count"] or ()):
        topic = entry.get("topic_metadata") if isinstance(entry, dict) else None
        if not isinstance(topic, dict):
            return f"topics_with_message_count[{index}].topic_metadata"
        for key in TOPIC_KEYS:
            if key not in topic:
                return f"topics_with_message_count[{index}].topic_metadata.{key}"
    return None


def _check_summary_crc(mcap_file: Path) -> None:
    """The summary section (the indexes and counts readers seek by) against the footer's CRC,
    which the mcap library's stream reader does not check."""
    data = mcap_file.read_bytes()
    footer = len(data) - FOOTER_BYTES
    summary_start, _summary_offset_start, summary_crc = struct.unpack_from("<QQI", data, footer + 9)
    if summary_start and summary_crc and zlib.crc32(data[summary_start:footer + 9 + 16]) != summary_crc:
        raise McapError("crc validation failed in the summary section")


def _read_series(path: Path, fields: Mapping[str, tuple[str, ...]], progress: Callable[[float], None] | None = None
                 ) -> tuple[dict[str, Series], dict[str, int], dict[str, str]]:
    """Each topic's series, the messages read per topic, and the run's own record."""
    recorded = check_integrity(path)
    with AnyReader([path], default_typestore=typestore()) as reader:
        wanted = {_base_name(name): names for name, names in fields.items()}
        columns: dict[str, dict[str, list[Any]]] = {topic: {f: [] for f in names} for topic, names in wanted.items()}
        stamps: dict[str, list[int]] = {topic: [] for topic in wanted}
        counts: dict[str, int] = {}
        total = max(reader.message_count, 1)
        for read, (connection, _, raw) in enumerate(reader.messages(), start=1):
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
            if progress is not None and read % PROGRESS_EVERY == 0:
                progress(read / total)
            topic = _base_name(connection.topic)  # a beam's bag in a namespace reads the same
            names = wanted.get(topic)
            if names is None:
                continue
            msg = reader.deserialize(raw, connection.msgtype)
            stamps[topic].append(stamp_ns(raw))
            for name in names:
                columns[topic][name].append(_field(msg, name))
    series = {topic: Series(np.array(stamps[topic], dtype=np.int64),
                            {name: np.array(values) for name, values in columns[topic].items()
                             if not values or values[0] is not None})
              for topic in wanted if stamps[topic]}
    return series, counts, recorded


def _field(msg: Any, name: str) -> Any:
    """A message's field, or a sequence's first element for "name[0]"; None where the bag's definition
    lacks it (recorded before the message gained it)."""
    if not name.endswith("[0]"):
        return getattr(msg, name, None)
    sequence = getattr(msg, name[:-3], None)
    if sequence is None:
        return None
    return float(sequence[0]) if len(sequence) else math.nan


def _base_name(topic: str) -> str:
    """"/beam2/tip_deflection" and "tip_deflection" -> "/tip_deflection"."""
    return "/" + topic.rsplit("/", 1)[-1]


def _custom_data(path: Path, recorded: dict[str, str]) -> dict[str, str]:
    """The run's data as its CRC-protected MCAP record has it (metadata.yaml adds the recorder's
    counts); a metadata.yaml that says otherwise is damaged, and is reported, not believed."""
    custom = _metadata_custom_data(path)
    missing = [key for key in (SCENARIO_KEY, MODEL_KEY, RUN_KEY, RECORDER_KEY) if key not in {**custom, **recorded}]
    if missing:
        raise BagError(f"{path}: not a bag of `sma run` (metadata lacks {', '.join(missing)})")
    disagreeing = metadata_disagreements(path, recorded)
    if disagreeing:
        raise BagError(f"{path}: metadata.yaml disagrees with the bag's own record on {', '.join(disagreeing)}: "
                       f"it is damaged{RECOVER_HINT}")
    return {**custom, **recorded}


def metadata_disagreements(path: Path, recorded: dict[str, str]) -> list[str]:
    """The keys of the run's own record on which metadata.yaml's custom data says otherwise."""
    custom = _metadata_custom_data(path)
    return [key for key, value in recorded.items() if key in custom and custom[key] != value]


def _metadata_custom_data(path: Path) -> dict[str, str]:
    metadata = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return dict(metadata.get("custom_data") or {})
