"""Message classes from their type names ("sma_interfaces/msg/VoltageCommand"), as bags name them."""

import importlib


def message_class(msgtype: str) -> type:
    """The generated Python class of a message type named package/msg/Name."""
    package, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)  # type: ignore[no-any-return]
