"""The C codec generated from configs/engine.dbc (through build/tests/dbc_codec_tool)
against Python cantools with ecu_stub.bus.frames, for every signal of every frame at
its minimum, its maximum and random values: what one side encodes, the other
decodes within half a quantum, and both sides produce the same bytes."""

from __future__ import annotations

import os
import random
import subprocess
from collections.abc import Iterator
from pathlib import Path

import cantools
import pytest

from ecu_stub.bus.frames import FrameCodec, frame_checksum

ROOT = Path(__file__).resolve().parents[2]
DBC = ROOT / "configs/engine.dbc"


class CCodec:
    """The compiled codec, one command per line."""

    def __init__(self) -> None:
        tool = Path(os.environ.get("HILSIM_BUILD_DIR", ROOT / "build")) / "tests/dbc_codec_tool"
        if not tool.exists():
            pytest.fail(f"{tool} is not built: run tools/setup.sh")
        self.proc = subprocess.Popen([tool], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def ask(self, line: str) -> str:
        assert self.proc.stdin and self.proc.stdout
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        return self.proc.stdout.readline().strip()

    def frames(self) -> dict[str, list[str]]:
        """Frame name -> payload signal names, as compiled."""
        lines = [self.ask("list")]
        assert self.proc.stdout
        while lines[-1] != "end":
            lines.append(self.proc.stdout.readline().strip())
        return {ln.split()[0]: ln.split()[5:] for ln in lines[:-1]}

    def encode(self, frame: str, counter: int, values: list[float]) -> bytes:
        return bytes.fromhex(self.ask(f"encode {frame} {counter} " + " ".join(repr(v) for v in values)))

    def decode(self, frame: str, data: bytes) -> tuple[str, int, list[float]]:
        check, counter, *values = self.ask(f"decode {frame} {data.hex()}").split()
        return check, int(counter), [float(v) for v in values]

    def close(self) -> None:
        assert self.proc.stdin
        self.proc.stdin.close()
        self.proc.wait(timeout=10)


@pytest.fixture(scope="module")
def c_codec() -> Iterator[CCodec]:
    codec = CCodec()
    yield codec
    codec.close()


def cases(message: cantools.database.can.Message, rng: random.Random) -> list[dict[str, float]]:
    """Each payload signal at its min and max (others mid-range), then random values."""
    signals = [s for s in message.signals if s.name not in ("Counter", "Checksum")]

    def on_grid(s: cantools.database.can.Signal, x: float) -> float:
        return s.offset + round((x - s.offset) / s.scale) * s.scale

    mid = {s.name: on_grid(s, (s.minimum + s.maximum) / 2) for s in signals}
    out = []
    for s in signals:
        out += [{**mid, s.name: on_grid(s, s.minimum)}, {**mid, s.name: on_grid(s, s.maximum)}]
    for _ in range(20):
        out.append({s.name: rng.uniform(s.minimum, s.maximum) for s in signals})
    # On-grid values may fall a rounding error outside the range.
    return [{s.name: min(max(c[s.name], s.minimum), s.maximum) for s in signals} for c in out]


def test_the_c_table_has_every_frame_and_signal_of_the_dbc(c_codec: CCodec) -> None:
    py = FrameCodec(DBC)
    assert c_codec.frames() == {m.name: py.payload_signals(m.name) for m in py.db.messages}


def test_c_and_python_agree_on_every_signal_at_min_max_and_random_values(c_codec: CCodec) -> None:
    py = FrameCodec(DBC)
    rng = random.Random(20261214)
    checked = 0
    for message in py.db.messages:
        names = py.payload_signals(message.name)
        scale = {s.name: s.scale for s in message.signals}
        for i, values in enumerate(cases(message, rng)):
            counter = i % 16
            ordered = [values[n] for n in names]
            c_bytes = c_codec.encode(message.name, counter, ordered)
            py_bytes = py.encode(message.name, values, counter)
            assert c_bytes == py_bytes, (message.name, values)
            # C encodes, Python decodes.
            d = py.decode(message.frame_id, c_bytes)
            assert d.checksum_ok and d.counter == counter
            for n in names:
                assert abs(d.values[n] - values[n]) <= scale[n] / 2 * (1 + 1e-9), (message.name, n)
            # Python encodes, C decodes.
            check, c_counter, c_values = c_codec.decode(message.name, py_bytes)
            assert (check, c_counter) == ("ok", counter)
            for n, v in zip(names, c_values):
                assert abs(v - values[n]) <= scale[n] / 2 * (1 + 1e-9), (message.name, n)
            checked += len(names)
    assert checked > 500


def test_both_sides_reject_a_corrupted_checksum(c_codec: CCodec) -> None:
    py = FrameCodec(DBC)
    data = bytearray(py.encode("ECU_Fuel", {f"FuelMassCyl{c}": 15.4 for c in range(1, 5)}, 3))
    data[2] ^= 0x10
    assert not py.decode(0x202, bytes(data)).checksum_ok
    assert c_codec.decode("ECU_Fuel", bytes(data))[0] == "bad_checksum"
    assert frame_checksum(0x202, bytes(data)) != data[7]


def test_the_docs_frame_table_matches_the_dbc() -> None:
    """docs/can.md's contract table is written by hand: it must not drift from the DBC."""
    import re

    rows = re.findall(r"^\| (\w+) \| 0x([0-9A-F]+) \| (\d+) ms \| (\w+) \|", (ROOT / "docs/can.md").read_text(), re.M)
    db = cantools.database.load_file(str(DBC))
    assert {(m.name, m.frame_id, m.cycle_time, m.senders[0]) for m in db.messages} == \
        {(n, int(i, 16), int(c), s) for n, i, c, s in rows}
