"""`sma bench-recorder`: what the recorder's bag writer costs over a long run, without ROS.

A 1 kHz run's messages (the six topics of a lockstep closed loop, each of the size the project's
messages have) are written for a given span of bag time through the recorder's own `BagWriter`
(50 ms chunks, zstd, CRCs). Printed: the writer's memory (traced Python allocations) at a few
moments and its growth per second of bag time, which is the summary's chunk index (one entry a
chunk, with an offset per channel, that the mcap writer keeps until the file is finalised, the
index a reader seeks by). Tracing slows the writer, so no write cost is given here.
"""

from __future__ import annotations

import tempfile
import tracemalloc
from dataclasses import dataclass
from pathlib import Path

from sma_common import topics
from sma_recording.writer import FLUSH_PERIOD_S, BagWriter

RATE_HZ = 1000
# Topic, type and CDR size [bytes] of what a lockstep closed loop records each tick.
TOPICS = (("/tip_deflection", "sma_interfaces/msg/TipDeflection", 56),
          ("/wire_temperature", "sensor_msgs/msg/Temperature", 56),
          ("/wire_power", "sma_interfaces/msg/WirePower", 64),
          ("/clock", "rosgraph_msgs/msg/Clock", 12),
          ("/voltage_command", "sma_interfaces/msg/VoltageCommand", 32),
          ("/mpc_diagnostics", "sma_interfaces/msg/MpcDiagnostics", 200))


@dataclass(frozen=True)
class RecorderBench:
    seconds: int
    memory_mb: dict[int, float]  # second of bag time -> traced MB
    growth_kb_per_s: float  # after the first 10 s
    chunks_per_s: float


def bench_recorder(seconds: int) -> RecorderBench:
    marks = sorted({10, seconds // 4, seconds // 2, seconds} - {0})
    memory: dict[int, float] = {}
    with tempfile.TemporaryDirectory() as folder:
        writer = BagWriter(Path(folder) / "bench", {"sma.run": "bench"})
        keys = [(writer.add_topic(name, msgtype, topics.STREAM_QOS), bytes(size)) for name, msgtype, size in TOPICS]
        tracemalloc.start()
        try:
            for second in range(1, seconds + 1):  # bag time: a second of messages, written flat out
                for tick in range((second - 1) * RATE_HZ, second * RATE_HZ):
                    stamp_ns = tick * (10**9 // RATE_HZ)
                    for key, data in keys:
                        writer.write(key, stamp_ns, data, tick)
                if second in marks:
                    memory[second] = tracemalloc.get_traced_memory()[0] / 1e6
        finally:
            tracemalloc.stop()
        writer.close({})
    first, last = min(memory), max(memory)
    growth = (memory[last] - memory[first]) * 1e3 / (last - first) if last > first else 0.0
    return RecorderBench(seconds, memory, growth, 1 / FLUSH_PERIOD_S)


def as_table(result: RecorderBench) -> str:
    lines = [f"bag writer over {result.seconds} s of a 1 kHz run ({len(TOPICS)} topics, "
             f"{result.chunks_per_s:.0f} chunks per s of bag time):"]
    lines += [f"  memory at {second:5d} s: {mb:7.2f} MB" for second, mb in sorted(result.memory_mb.items())]
    lines.append(f"  growth: {result.growth_kb_per_s:.1f} kB per s of bag time "
                 f"({result.growth_kb_per_s / result.chunks_per_s * 1e3:.0f} bytes a chunk: the summary's chunk index)")
    return "\n".join(lines)
