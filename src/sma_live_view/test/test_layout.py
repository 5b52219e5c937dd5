"""The shipped Foxglove layouts: what the generator makes, naming only what the project publishes."""

import json
import re
from pathlib import Path

import pytest

from sma_live_view.forwarding import LIMITS_SCHEMA, LIMITS_TOPIC, SERVED_TOPICS, decimated_topic
from sma_live_view.layout import LAYOUT_FILES, layout, layout_file
from sma_recording.bag_format import typestore

SHIPPED = Path(__file__).resolve().parent.parent / "foxglove"
PATH = re.compile(r"^(?P<topic>/[\w/]+)\.(?P<field>\w+)(\[\d+\])?$")


def _paths(node):
    """Every series' value in a layout's JSON."""
    if isinstance(node, dict):
        if "value" in node and isinstance(node["value"], str):
            yield node["value"]
        for child in node.values():
            yield from _paths(child)
    elif isinstance(node, list):
        for child in node:
            yield from _paths(child)


@pytest.mark.parametrize(("name", "prefix"), LAYOUT_FILES.items())
def test_the_shipped_layout_is_what_the_generator_makes(name, prefix):
    assert json.loads((SHIPPED / name).read_text()) == json.loads(layout(prefix).to_json()), \
        f"run: python -m sma_live_view.layout {SHIPPED}"
    assert layout_file(name).read_text() == (SHIPPED / name).read_text()  # the installed one


@pytest.mark.parametrize("name", LAYOUT_FILES)
def test_the_layout_names_only_served_topics_and_fields_their_messages_have(name):
    store = typestore()
    served = {f"/{topic}": msgtype for topic, msgtype in SERVED_TOPICS.items()}
    served |= {decimated_topic(topic): msgtype for topic, msgtype in list(served.items())}
    paths = list(_paths(json.loads((SHIPPED / name).read_text())))
    assert len(paths) >= 15
    for path in paths:
        match = PATH.match(path)
        assert match, path
        topic, field = match["topic"], match["field"]
        if topic == LIMITS_TOPIC:
            assert field in LIMITS_SCHEMA["properties"], path
        else:
            assert topic in served, path
            assert field in {name for name, _ in store.fielddefs[served[topic]][1]}, path
    topics = {PATH.match(path)["topic"] for path in paths}
    assert {"/tip_deflection", "/voltage_command", "/wire_temperature", "/wire_power", "/mpc_diagnostics",
            "/shield_status"} <= {topic.removeprefix("/decimated") for topic in topics}
