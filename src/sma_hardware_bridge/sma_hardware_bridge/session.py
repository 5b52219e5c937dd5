"""The authenticated, session-bound link between bridge and rig, both ends. No ROS here.

A foreign process must be able neither to drive the rig nor to blind the bridge. Every frame
carries an HMAC over a pre-shared key (`load_key`: a file nobody else may read) and the id of a
session that both ends derive from two fresh nonces at the handshake, so a frame of another
session (a replayed one included) fails. Inside a session each end accepts only sequences newer
than the last authentic one: a replayed frame is refused, and a forged far-ahead sequence cannot
move the window, since only authentic frames move it.

`RigSession` is the rig's end and its watchdog: the reference logic a rig builder implements
(docs/rig.md gives it for a microcontroller). Its output is 0 V without a session and whenever
no valid command came for its watchdog's timeout, whatever the host does; it clamps every
command to the DAQ's output range. A Hello is honoured only while no command is keeping the
output up (a session is "live" from a valid command until its watchdog lapses), so a replayed
Hello cannot cut a running loop.

`BridgeSession` is the bridge's end: it says Hello (again, until an Ack for its latest nonce
comes), refuses a rig whose watchdog is longer than the calibration allows, and seals commands.
"""

from __future__ import annotations

import dataclasses
import hmac
import os
import secrets
import stat
from collections import deque
from collections.abc import Callable
from pathlib import Path

from sma_beam_model.errors import ConfigError

from .protocol import (
    ACK_MAGIC,
    HELLO_MAGIC,
    NONCE_BYTES,
    Ack,
    CommandFrame,
    FrameError,
    Hello,
    SampleFrame,
    magic_of,
    sequence_after,
)

KEY_BYTES_MIN = 16  # 128 bits
KEY_BYTES_WRITTEN = 32
MICROSECONDS = 1_000_000
EARLIER_HELLOS = 64  # 6 s of Hellos, at the bridge's 100 ms
Nonces = Callable[[], bytes]


def session_id(key: bytes, bridge_nonce: bytes, rig_nonce: bytes) -> int:
    """The session both ends derive from the two nonces (never 0: 0 is "no session")."""
    digest = hmac.digest(key, b"sma session" + bridge_nonce + rig_nonce, "sha256")
    return int.from_bytes(digest[:4], "little") or 1


def load_key(path: str | Path) -> bytes:
    """The rig's pre-shared key: hex text (at least 32 digits) in a file that only its owner may
    read or write, as ssh asks of a private key."""
    path = Path(path)
    try:
        mode = path.stat().st_mode
        text = path.read_text().strip()
    except OSError as error:
        raise ConfigError("key_file", f"cannot read it: {error}", path) from None
    if not stat.S_ISREG(mode):
        raise ConfigError("key_file", "not a regular file", path)
    if mode & 0o077:
        raise ConfigError("key_file", f"mode {stat.S_IMODE(mode):04o} lets others read or change the key: "
                          f"chmod 600 {path}", path)
    try:
        key = bytes.fromhex(text)
    except ValueError:
        raise ConfigError("key_file", "must hold the key as hexadecimal digits", path) from None
    if len(key) < KEY_BYTES_MIN:
        raise ConfigError("key_file", f"{len(key)} bytes of key, at least {KEY_BYTES_MIN} are needed", path)
    return key


def write_key(path: Path) -> bytes:
    """A new random key in a new file of mode 0600 (`sma rig-key`, and the virtual rigs of a run)."""
    key = secrets.token_bytes(KEY_BYTES_WRITTEN)
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w") as file:
        file.write(key.hex() + "\n")
    return key


class RigSession:
    """The rig's end: answers Hellos, applies authentic new commands, and falls to 0 V by itself."""

    def __init__(self, key: bytes, watchdog_s: float, output_range_v: float,
                 nonces: Nonces = lambda: secrets.token_bytes(NONCE_BYTES)) -> None:
        self._key, self.watchdog_s, self.output_range_v = key, watchdog_s, output_range_v
        self._nonces = nonces
        self.session = 0  # none yet
        self._commanded_v = 0.0
        self._last_command: int | None = None
        self._last_valid_s = float("-inf")
        self.answers = 0  # the sample the held command answers
        self.dropped: dict[str, int] = {}  # frames refused, by reason
        self.clamped = 0

    def take(self, data: bytes, now_s: float) -> tuple[bytes | None, CommandFrame | None]:
        """A frame from the bridge: (an Ack to send back, the command applied), either or neither."""
        try:
            if magic_of(data) == HELLO_MAGIC:
                return self._hello(Hello.decode(data, self._key), now_s), None
            session, command = CommandFrame.decode(data, self._key)
            if session != self.session or not self.session:
                raise FrameError("session", f"session {session:#x}, this rig's is {self.session:#x}")
            if self._last_command is not None and not sequence_after(command.sequence, self._last_command):
                raise FrameError("sequence", f"command {command.sequence} is not newer than {self._last_command}")
        except FrameError as error:
            self.dropped[error.reason] = self.dropped.get(error.reason, 0) + 1
            return None, None
        bounded = min(max(command.output_v, -self.output_range_v), self.output_range_v)
        self.clamped += bounded != command.output_v
        self._commanded_v, self._last_command, self._last_valid_s = bounded, command.sequence, now_s
        self.answers = command.answers
        return None, command

    def _hello(self, hello: Hello, now_s: float) -> bytes | None:
        if self.live(now_s):
            self.dropped["hello_while_live"] = self.dropped.get("hello_while_live", 0) + 1
            return None
        rig_nonce = self._nonces()
        self.session = session_id(self._key, hello.bridge_nonce, rig_nonce)
        self._commanded_v, self._last_command, self._last_valid_s = 0.0, None, float("-inf")
        return Ack(self.session, hello.bridge_nonce, rig_nonce, round(self.watchdog_s * MICROSECONDS)).encode(self._key)

    def live(self, now_s: float) -> bool:
        """Whether a valid command came within the watchdog's timeout."""
        return now_s - self._last_valid_s <= self.watchdog_s

    def output_v(self, now_s: float) -> float:
        """What the DAQ output must be now: the held command, or 0 V once the watchdog has lapsed."""
        return self._commanded_v if self.live(now_s) else 0.0

    def seal_sample(self, frame: SampleFrame, now_s: float) -> bytes | None:
        """The sample as the bridge may read it (flagged when the watchdog holds 0 V); None
        without a session: a rig nobody opened a session with sends nothing."""
        if not self.session:
            return None
        return dataclasses.replace(frame, watchdog=not self.live(now_s)).encode(self.session, self._key)


class BridgeSession:
    """The bridge's end: the handshake, the samples' window, and the commands' sequence."""

    def __init__(self, key: bytes, longest_watchdog_s: float,
                 nonces: Nonces = lambda: secrets.token_bytes(NONCE_BYTES)) -> None:
        self._key, self.longest_watchdog_s, self._nonces = key, longest_watchdog_s, nonces
        self.session = 0
        self.rig_watchdog_s = 0.0
        self._nonce = b""
        # Hellos said before the latest: a rig that starts late answers each that waited for it
        self._earlier_nonces: deque[bytes] = deque(maxlen=EARLIER_HELLOS)
        self._last_sample: int | None = None
        self._commands = 0

    @property
    def established(self) -> bool:
        return self.session != 0

    def hello(self) -> bytes:
        """A new Hello: only an Ack to this one opens the next session (the current one holds
        until then, so a rig that only stalled goes on in it)."""
        if self._nonce:
            self._earlier_nonces.append(self._nonce)
        self._nonce = self._nonces()
        return Hello(self._nonce).encode(self._key)

    def open(self, data: bytes) -> SampleFrame | None:
        """An authentic new sample of this session; None for the Ack that opened it. FrameError
        (by reason) for anything else, and the window moves only on an authentic new sample."""
        if magic_of(data) == ACK_MAGIC:
            self._ack(Ack.decode(data, self._key))
            return None
        session, frame = SampleFrame.decode(data, self._key)
        if not self.session or session != self.session:
            raise FrameError("session", f"session {session:#x}, the bridge's is {self.session:#x}")
        if self._last_sample is not None and not sequence_after(frame.sequence, self._last_sample):
            raise FrameError("sequence", f"sample {frame.sequence} is not newer than {self._last_sample}")
        self._last_sample = frame.sequence
        return frame

    def _ack(self, ack: Ack) -> None:
        if ack.bridge_nonce in self._earlier_nonces:
            raise FrameError("sequence", "an Ack to an earlier Hello of this bridge's (the rig answered late)")
        if not self._nonce or not hmac.compare_digest(ack.bridge_nonce, self._nonce) \
                or ack.session != session_id(self._key, self._nonce, ack.rig_nonce):
            raise FrameError("session", "an Ack to no Hello of this bridge's (replayed, or for another bridge)")
        watchdog_s = ack.watchdog_us / MICROSECONDS
        if not 0.0 < watchdog_s <= self.longest_watchdog_s:
            raise FrameError("watchdog", f"the rig's watchdog is {watchdog_s * 1e3:g} ms, the calibration allows "
                             f"at most {self.longest_watchdog_s * 1e3:g} ms: not driving it")
        self.session, self.rig_watchdog_s, self._nonce = ack.session, watchdog_s, b""
        self._last_sample, self._commands = None, 0

    def seal(self, answers: int, output_v: float) -> bytes:
        """The next command of this session."""
        self._commands += 1
        return CommandFrame(self._commands, answers, output_v).encode(self.session, self._key)
