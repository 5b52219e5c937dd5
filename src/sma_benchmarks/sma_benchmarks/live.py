"""`sma bench-live`: does a Foxglove client of the live view disturb the 1 kHz loop? In one sitting,
`sma run paper-experiment --realtime` (composed, then two processes) without a live view, with
`--live` and a client reading every whole topic, with one reading only the 50 Hz /decimated/...
copies (a slow link's), and with one that subscribes to every whole topic and then never reads
(its socket's receive buffer capped, so the server's queue for it fills at once). The figures are
the simulator's command latencies, as `sma bench-graph`'s, and what each reading client received.
A client connects as soon as the view serves, which is before the closed loop's first sample."""

from __future__ import annotations

import asyncio
import threading
from dataclasses import asdict
from typing import Any

from websockets.exceptions import ConnectionClosed

from sma_benchmarks.graph import PERIOD_S, SCENARIO, GraphFigures, realtime
from sma_live_view.client import STALLED_RECEIVE_BUFFER, connect, free_port
from sma_live_view.forwarding import SERVED_TOPICS, WHOLE_ONLY, decimated_topic

LAYOUTS = {"composed": ["--compose"], "project": []}
CLIENTS = ("none", "reading", "decimated", "stalled")
WHOLE_TOPICS = [f"/{name}" for name in SERVED_TOPICS]
# What each client subscribes to, and whether it reads.
SUBSCRIBED = {"reading": (WHOLE_TOPICS, True), "stalled": (WHOLE_TOPICS, False),
              "decimated": ([decimated_topic(topic) for topic in WHOLE_TOPICS if topic[1:] not in WHOLE_ONLY], True)}
RETRY_S = 0.1


class _Client(threading.Thread):
    """A client of ws://127.0.0.1:PORT subscribed to `topics`, connecting until the view serves; one
    that is `reading` counts every message, one that is not never reads."""

    def __init__(self, port: int, topics: list[str], reading: bool) -> None:
        super().__init__(daemon=True)
        self.url, self.topics, self.reading = f"ws://127.0.0.1:{port}", topics, reading
        self.received = 0
        self._stop_event = threading.Event()

    def run(self) -> None:
        asyncio.run(self._session())

    def stop(self) -> None:
        self._stop_event.set()
        self.join(timeout=30)

    async def _session(self) -> None:
        while not self._stop_event.is_set():
            try:
                client = await connect(self.url, self.topics,
                                       receive_buffer=None if self.reading else STALLED_RECEIVE_BUFFER)
                break
            except OSError:
                await asyncio.sleep(RETRY_S)
        else:
            return
        try:
            while not self._stop_event.is_set():
                if self.reading:
                    self.received += await client.next_message(RETRY_S) is not None
                else:
                    await asyncio.sleep(RETRY_S)
        except ConnectionClosed:  # the run is over: its live view has stopped
            return
        await client.close()


def _run(seconds: float, layout: list[str], client: str) -> tuple[GraphFigures, int | None]:
    if client == "none":
        return realtime(seconds, layout), None
    port = free_port()
    topics, reading = SUBSCRIBED[client]
    viewer = _Client(port, topics, reading)
    viewer.start()
    try:
        figures = realtime(seconds, [*layout, "--live", f"127.0.0.1:{port}"])
    finally:
        viewer.stop()
    return figures, viewer.received if reading else None


def bench_live(seconds: float) -> dict[str, Any]:
    result: dict[str, Any] = {"seconds": seconds, "period_s": PERIOD_S}
    for layout, arguments in LAYOUTS.items():
        for client in CLIENTS:
            figures, received = _run(seconds, arguments, client)
            result[f"{layout}_{client}"] = {**asdict(figures), "late_fraction": figures.late / max(figures.answered, 1),
                                             "client_received": received}
    return result


def as_table(result: dict[str, Any]) -> str:
    header = (f"{'':18} {'latency med us':>14} {'p99':>8} {'max':>8} | {'late':>12} | {'fallbacks':>9} {'lost':>5} | "
              f"{'client received':>15}")
    lines = [header, "-" * len(header)]
    for layout in LAYOUTS:
        for client in CLIENTS:
            f = result[f"{layout}_{client}"]
            received = "-" if f["client_received"] is None else str(f["client_received"])
            latency = f["latency_us"]
            lines.append(f"{layout + ' ' + client:18} {latency['median']:>14.0f} {latency['p99']:>8.0f} "
                         f"{latency['max']:>8.0f} | {f['late']:>5}/{f['answered']:<6} | {f['fallbacks']:>9} "
                         f"{f['lost']:>5} | {received:>15}")
    lines.append(f"sma run {SCENARIO} --realtime for {result['seconds']:g} s, composed (--compose) and in two "
                 f"processes: none without a live view; reading: --live with a client reading every whole topic; "
                 f"decimated: one reading the /decimated/... copies; stalled: one subscribed to every whole topic "
                 f"that never reads")
    return "\n".join(lines)
