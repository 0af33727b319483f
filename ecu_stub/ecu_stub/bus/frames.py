"""The frame contract (configs/engine.dbc) from Python: cantools encodes and
decodes; this module adds what every frame carries besides its signals, the
4-bit rolling Counter and the Checksum in byte 7 (CRC-8 SAE J1850 over the
frame ID's low byte and data bytes 0..6), exactly as can_bridge/src/dbc.cpp
computes them."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import cantools

from ..common.yaml_file import ConfigError

COUNTER, CHECKSUM = "Counter", "Checksum"


def frame_checksum(frame_id: int, data: bytes) -> int:
    """CRC-8 SAE J1850 (poly 0x1D, init 0xFF, final XOR 0xFF) of the ID's low byte and data[0:7]."""
    crc = 0xFF
    for byte in bytes([frame_id & 0xFF]) + bytes(data[:7]):
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


@dataclass(frozen=True)
class Decoded:
    name: str
    values: dict[str, float]  # payload signals, physical units
    counter: int
    checksum_ok: bool


class FrameCodec:
    """Encodes and decodes the DBC's frames with their counter and checksum."""

    def __init__(self, dbc_path: str | Path) -> None:
        self.path = Path(dbc_path)
        expected = "expected the CAN database of the bus's frames, as configs/engine.dbc"
        try:
            self.db = cantools.database.load_file(str(dbc_path), database_format="dbc")
        except OSError as e:
            raise ConfigError(f"{self.path}: cannot read the DBC file: {e.strerror} ({expected})") from None
        except (cantools.database.Error, ValueError) as e:
            # The parser's error (cantools wraps it) knows where the text stops being a DBC.
            parse = getattr(e, "e_dbc", None)
            where = f":{parse.line}:{parse.column}" if hasattr(parse, "line") else ""
            what = "invalid syntax" if where else str(e)
            raise ConfigError(f"{self.path}{where}: not a DBC file ({expected}): {what}") from None

    def payload_signals(self, name: str) -> list[str]:
        return [s.name for s in self.db.get_message_by_name(name).signals if s.name not in (COUNTER, CHECKSUM)]

    def encode(self, name: str, values: Mapping[str, float], counter: int) -> bytes:
        """Physical values (every payload signal) to the 8 data bytes, counter and checksum filled in."""
        message = self.db.get_message_by_name(name)
        signals = {**values, COUNTER: counter & 0x0F, CHECKSUM: 0}
        # The checksum covers the packed bytes 0..6: pack, sum, pack again.
        first = message.encode(signals, scaling=True, strict=True)
        signals[CHECKSUM] = frame_checksum(message.frame_id, first)
        return bytes(message.encode(signals, scaling=True, strict=True))

    def decode(self, frame_id: int, data: bytes) -> Decoded:
        message = self.db.get_message_by_frame_id(frame_id)
        raw = message.decode(bytes(data), decode_choices=False, scaling=True)
        values = {k: float(v) for k, v in raw.items() if k not in (COUNTER, CHECKSUM)}
        return Decoded(message.name, values, int(raw[COUNTER]), int(raw[CHECKSUM]) == frame_checksum(frame_id, data))
