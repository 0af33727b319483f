"""The ECU's control laws alone (no bus): maps, PI, wall-wetting inverse, the
fuel, boost and spark paths, and the calibration file's errors; the ECU node
on a virtual bus: its frames, its DTCs in its log."""

from __future__ import annotations

from pathlib import Path

import pytest

from ecu_stub.common.errors import ConfigError
from ecu_stub.ecu.calibration import Calibration, Map1D
from ecu_stub.ecu.control import PI, Ecu, WallWetting
from ecu_stub.ecu.types import EngineData

ROOT = Path(__file__).resolve().parents[2]
CAL = ROOT / "configs/ecu/ecu_stub.yaml"


def test_a_map_interpolates_and_clamps() -> None:
    m = Map1D((0.0, 10.0, 20.0), (0.0, 5.0, 25.0))
    assert m(5.0) == 2.5 and m(15.0) == 15.0
    assert m(-1.0) == 0.0 and m(99.0) == 25.0
    with pytest.raises(ValueError):
        Map1D((0.0, 0.0), (1.0, 2.0))


def test_pi_stops_integrating_while_saturated() -> None:
    pi = PI(kp=1.0, ki=10.0, lo=-1.0, hi=1.0)
    for _ in range(100):
        assert pi.step(5.0, 0.01) == 1.0
    wound = pi.integral
    assert wound < 0.2  # would be 5.0 without the clamp
    # Coming back, the output leaves saturation at once, not after unwinding.
    assert pi.step(-0.5, 0.01) < 1.0


def x_tau_plant(fraction: float, tau_s: float, film_mg: float = 0.0):
    """The model's film (cylinder.cpp): dM/dt = X mdot_inj - M/tau, fuel in = (1 - X) mdot_inj + M/tau."""
    film = [film_mg]

    def step(inject_mg: float, cycles_per_s: float, dt_s: float) -> float:
        mdot = inject_mg * cycles_per_s
        delivered = (1 - fraction) * mdot + film[0] / tau_s
        film[0] += dt_s * (fraction * mdot - film[0] / tau_s)
        return delivered / cycles_per_s  # mg per cycle

    return step


def test_wall_wetting_compensation_delivers_the_desired_fuel_through_a_step() -> None:
    ww, plant, bare = WallWetting(0.3, 0.2), x_tau_plant(0.3, 0.2), x_tau_plant(0.3, 0.2)
    f_c, dt = 2500 / 120, 0.001
    errors, bare_errors = [], []
    for k in range(2000):
        desired = 15.0 if k < 1000 else 30.0
        errors.append(abs(plant(ww.injection(desired, f_c, dt), f_c, dt) - desired) / desired)
        bare_errors.append(abs(bare(desired, f_c, dt) - desired) / desired)
    assert max(errors[1:]) < 0.01          # compensated: on target from the first step
    assert max(bare_errors[1001:1100]) > 0.1  # without it, the film lags for ~tau


def test_on_a_warm_engine_the_film_estimate_starts_settled() -> None:
    """A run from a saved state starts with the engine's film in balance (M = X m f_c tau): the
    ECU's estimate starts there too, so the fuel delivered is the desired from the first step,
    where a cold estimate injects 1 / (1 - X) of it for ~tau."""
    f_c, dt, desired = 2500 / 120, 0.01, 15.0
    balanced = 0.3 * desired * f_c * 0.2
    warm, cold = WallWetting(0.3, 0.2, settled=True), WallWetting(0.3, 0.2)
    plant_w, plant_c = x_tau_plant(0.3, 0.2, balanced), x_tau_plant(0.3, 0.2, balanced)
    delivered_w = [plant_w(warm.injection(desired, f_c, dt), f_c, dt) for _ in range(50)]
    delivered_c = [plant_c(cold.injection(desired, f_c, dt), f_c, dt) for _ in range(50)]
    assert warm.film_mg == pytest.approx(balanced)
    assert max(abs(d - desired) for d in delivered_w) < 1e-9 * desired
    assert delivered_c[0] > 1.25 * desired  # 1 + X: the balanced film evaporates on top


@pytest.fixture()
def ecu() -> Ecu:
    return Ecu(Calibration.load(CAL))


def engine(lambda_: float = 1.0, boost_kPa: float = 100.0, maf_g_s: float = 19.0) -> EngineData:
    return EngineData(2500.0, 50.0, boost_kPa, maf_g_s, lambda_, 45.0)


def test_part_load_pedal_gives_the_calibrated_throttle_and_no_boost_control(ecu: Ecu) -> None:
    c = ecu.step(engine(), 20.0, 0.01)
    assert c.throttle_pct == 12.0
    assert c.wastegate_pct == 100.0 and ecu.internals.boost_target_kPa == 0.0
    assert c.spark_deg == [25.0] * 4  # spark map at 50 kPa


def test_the_spark_offset_moves_the_whole_map(tmp_path: Path) -> None:
    text = CAL.read_text().replace("offset_deg: 0.0", "offset_deg: -4.0")
    assert "offset_deg: -4.0" in text
    (tmp_path / "cal.yaml").write_text(text)
    trimmed = Ecu(Calibration.load(tmp_path / "cal.yaml"))
    assert trimmed.step(engine(), 20.0, 0.01).spark_deg == [21.0] * 4  # the map's 25 deg at 50 kPa, 4 deg later


def test_a_lean_lambda_raises_the_fuel(ecu: Ecu) -> None:
    for _ in range(300):  # settle the film at lambda 1
        ecu.step(engine(1.0), 20.0, 0.01)
    at_one = ecu.step(engine(1.0), 20.0, 0.01).fuel_mg[0]
    for _ in range(50):
        lean = ecu.step(engine(1.1), 20.0, 0.01).fuel_mg[0]
    assert lean > at_one * 1.05
    assert ecu.internals.lambda_trim > 0.05


def test_boost_below_target_closes_the_wastegate(ecu: Ecu) -> None:
    first = ecu.step(engine(boost_kPa=100.0), 100.0, 0.01).wastegate_pct
    for _ in range(100):
        last = ecu.step(engine(boost_kPa=100.0), 100.0, 0.01).wastegate_pct
    assert ecu.internals.boost_target_kPa == 160.0
    assert last == 0.0 and first < 25.0  # feed-forward 25 %, minus the PI


def test_rising_boost_is_not_taken_for_cylinder_air(ecu: Ecu) -> None:
    """The volume between compressor and throttle fills through the MAF: the air estimate excludes it."""
    for _ in range(100):
        ecu.step(engine(boost_kPa=120.0, maf_g_s=60.0), 100.0, 0.01)
    steady = ecu.internals.air_mg
    for k in range(50):  # boost rising 20 kPa/s, the same MAF
        ecu.step(engine(boost_kPa=120.0 + 0.2 * (k + 1), maf_g_s=60.0), 100.0, 0.01)
    assert ecu.internals.air_mg < steady * 0.97


def test_calibration_errors_name_file_line_and_key(tmp_path: Path) -> None:
    bad = tmp_path / "cal.yaml"
    bad.write_text(CAL.read_text().replace("kp: 0.2", "kp: high"))
    with pytest.raises(ConfigError, match=r"cal\.yaml:\d+: 'lambda\.kp': expected a number"):
        Calibration.load(bad)
    bad.write_text(CAL.read_text().replace("  throttle_pct: [0, 6, 12, 18, 35, 70, 100]", "  throttle_pct: [0, 6]"))
    with pytest.raises(ConfigError, match=r"'throttle\.throttle_pct': a map needs as many y as x"):
        Calibration.load(bad)
    bad.write_text(CAL.read_text() + "extra: 1\n")
    with pytest.raises(ConfigError, match=r"'extra': unknown key"):
        Calibration.load(bad)


# A typo in each section of the calibration: (the line as shipped, as mistyped, the key's path, the key meant).
TYPOS = [("  cylinders: 4", "  cylindrs: 4", "engine.cylindrs", "cylinders"),
         ("  offset_deg: 0.0", "  ofset_deg: 0.0", "spark.ofset_deg", "offset_deg"),
         ("  throttle_pct: [0, 6", "  throtle_pct: [0, 6", "throttle.throtle_pct", "throttle_pct"),
         ("  kp_pct_per_kPa: 0.8", "  kp_pct_per_kpa: 0.8", "boost.kp_pct_per_kpa", "kp_pct_per_kPa"),
         ("  ki_per_s: 4.0", "  ki_per_sec: 4.0", "lambda.ki_per_sec", "ki_per_s"),
         ("  intake_deg: [0", "  intake_dg: [0", "cams.intake_dg", "intake_deg"),
         ("  fuel_mg: 0.0", "  fuel_mgs: 0.0", "safe_state.fuel_mgs", "fuel_mg")]


@pytest.mark.parametrize("shipped, typo, key, meant", TYPOS, ids=[t[2] for t in TYPOS])
def test_a_typo_inside_a_section_is_named_with_its_line_and_the_key_meant(tmp_path: Path, shipped: str, typo: str,
                                                                         key: str, meant: str) -> None:
    text = CAL.read_text()
    assert text.count(shipped) == 1, shipped
    bad = tmp_path / "cal.yaml"
    bad.write_text(text.replace(shipped, typo))
    line = text[:text.index(shipped)].count("\n") + 1
    with pytest.raises(ConfigError) as e:
        Calibration.load(bad)
    message = str(e.value)
    assert message.startswith(f"{bad}:{line}: '{key}': unknown key; expected one of: "), message
    assert message.endswith(f"; did you mean '{meant}'?"), message


def test_the_ecu_node_waits_for_every_signal_it_reads_then_sends_its_commands_and_diagnostics() -> None:
    """On python-can's in-process virtual bus (beside the guest's real vcan0 tests)."""
    import can

    from ecu_stub.bus.frames import FrameCodec
    from ecu_stub.ecu.node import EcuNode

    codec = FrameCodec(ROOT / "configs/engine.dbc")
    engine_bus = can.Bus(interface="virtual", channel="ecu-test", receive_own_messages=False)
    ecu_bus = can.Bus(interface="virtual", channel="ecu-test", receive_own_messages=False)
    log: list[str] = []
    node = EcuNode(ecu_bus, codec, Calibration.load(CAL), 1.0, log.append)

    def send(name: str, values: dict[str, float]) -> None:
        m = codec.db.get_message_by_name(name)
        engine_bus.send(can.Message(arbitration_id=m.frame_id, data=codec.encode(name, values, 0), is_extended_id=False))

    try:
        send("ENG_Speed", {"EngineSpeed": 2500, "CrankAngle": 0})
        node.step(0.0)
        assert node.state == "waiting" and engine_bus.recv(timeout=0.05) is None  # no MAP yet: nothing sent
        send("ENG_Intake", {"MAP": 50, "BoostPressure": 100, "MAF": 19})
        send("ENG_Lambda", {"Lambda": 1.0, "AFR": 14.6, "TurboSpeed": 50000})
        send("ENG_Exhaust", {"ExhaustPressure": 105, "ExhaustTemp": 700, "IntakeAirTemp": 45})
        send("BENCH_Pedal", {"PedalPos": 20})
        node.step(0.0)
        got = {codec.decode(m.arbitration_id, bytes(m.data)).name: codec.decode(m.arbitration_id, bytes(m.data))
               for m in iter(lambda: engine_bus.recv(timeout=0.05), None)}
        assert set(got) == {"ECU_Airpath", "ECU_Ignition", "ECU_Fuel", "ECU_Diag"}
        assert all(d.checksum_ok for d in got.values())
        assert got["ECU_Airpath"].values["ThrottleCmd"] == 12.0
        assert got["ECU_Diag"].values["DtcCount"] == 0.0
        assert node.state == "running" and log == ["engine frames seen: running"]
    finally:
        engine_bus.shutdown()
        ecu_bus.shutdown()


def test_the_ecu_node_sets_a_dtc_logs_it_with_its_fallback_and_sends_it() -> None:
    """Lock-step on a virtual bus: the engine's frames each tick, MAP reading 5 kPa (a broken
    sensor): MAP_OUT_OF_RANGE after its 0.1 s debounce, in the log and in ECU_Diag."""
    import can

    from ecu_stub.bus.frames import FrameCodec
    from ecu_stub.ecu.node import EcuNode

    codec = FrameCodec(ROOT / "configs/engine.dbc")
    engine_bus = can.Bus(interface="virtual", channel="ecu-dtc-test", receive_own_messages=False)
    ecu_bus = can.Bus(interface="virtual", channel="ecu-dtc-test", receive_own_messages=False)
    log: list[str] = []
    clock = [0.0]
    node = EcuNode(ecu_bus, codec, Calibration.load(CAL), 1.0, log.append, lockstep=True, sim_clock=lambda: clock[0])

    def send(name: str, values: dict[str, float], counter: int) -> None:
        m = codec.db.get_message_by_name(name)
        engine_bus.send(can.Message(arbitration_id=m.frame_id, data=codec.encode(name, values, counter), is_extended_id=False))

    try:
        diag = None
        for tick in range(15):
            clock[0] = tick * 0.01
            send("ENG_Speed", {"EngineSpeed": 2500, "CrankAngle": (150 * tick) % 720}, tick)
            send("ENG_Torque", {"TorqueBrake": 50, "TorqueIndicated": 70, "TorqueBrakeInst": 40}, tick)
            send("ENG_Intake", {"MAP": 5, "BoostPressure": 101, "MAF": 20}, tick)
            send("ENG_Lambda", {"Lambda": 1.0, "AFR": 14.6, "TurboSpeed": 50000}, tick)
            if tick % 2 == 0:
                send("ENG_Exhaust", {"ExhaustPressure": 105, "ExhaustTemp": 700, "IntakeAirTemp": 53}, tick // 2)
            send("BENCH_Pedal", {"PedalPos": 20}, tick)
            node.step(0.0)
            for m in iter(lambda: engine_bus.recv(timeout=0), None):
                if m.arbitration_id == 0x210:
                    diag = codec.decode(m.arbitration_id, bytes(m.data))
        assert log == ["engine frames seen: running", "DTC MAP_OUT_OF_RANGE set at t = 0.100 s, fallback: "
                       "MAP from the MAF (speed density) for the spark and cam maps"]
        assert diag is not None and diag.checksum_ok and diag.counter == 14
        assert diag.values["DtcMapOutOfRange"] == 1.0 and diag.values["DtcCount"] == 1.0
        assert node.diagnostics.first_set_s == {"MAP_OUT_OF_RANGE": pytest.approx(0.1)}
        assert node.view.faults == {}  # every counter stepped by one
        assert len(node.diagnostics.crank) == 15  # one crank sample a tick, ENG_Speed and ENG_Torque paired
    finally:
        engine_bus.shutdown()
        ecu_bus.shutdown()


def test_lock_step_waits_until_the_frames_this_process_sent_are_back_on_the_bus() -> None:
    """SentFrames on python-can's virtual bus: a frame that comes back late is waited for, a
    stranger's frame read meanwhile is kept, and a frame that never comes back ends the wait at
    its timeout with the frame still pending; the ECU node tells it of every frame it sends."""
    import threading

    import can

    from ecu_stub.bus.frames import FrameCodec
    from ecu_stub.bus.lockstep import SentFrames
    from ecu_stub.ecu.node import EcuNode

    buses = [can.Bus(interface="virtual", channel="sent-test", receive_own_messages=False) for _ in range(3)]
    sender, stranger, recorder = buses
    try:
        sent, taken = SentFrames(), []
        first, late = (can.Message(arbitration_id=i, data=bytes([i & 0xFF]), is_extended_id=False)
                       for i in (0x300, 0x301))
        sent.send(sender, first)
        stranger.send(can.Message(arbitration_id=0x100, data=b"\x07", is_extended_id=False))
        sent.pending.append((late.arbitration_id, bytes(late.data)))  # sent, but it comes late:
        threading.Timer(0.3, sender.send, (late,)).start()
        assert sent.wait(recorder, taken.append, timeout_s=10.0) == 0
        assert [(m.arbitration_id, bytes(m.data)) for m in taken] == [(0x300, b"\x00"), (0x100, b"\x07"), (0x301, b"\x01")]
        assert sent.pending == []

        sent.pending.append((0x302, b""))  # sent, and lost
        stranger.send(can.Message(arbitration_id=0x101, data=b"", is_extended_id=False))
        assert sent.wait(recorder, taken.append, timeout_s=0.2) == 1
        assert sent.pending == [] and taken[-1].arbitration_id == 0x101

        codec = FrameCodec(ROOT / "configs/engine.dbc")
        node = EcuNode(sender, codec, Calibration.load(CAL), 1.0, lambda line: None, lockstep=True, sent=SentFrames())
        node.send(node.ecu.safe_commands())
        names = [codec.db.get_message_by_frame_id(i).name for i, _ in node.sent.pending]
        assert names == ["ECU_Airpath", "ECU_Ignition", "ECU_Fuel", "ECU_Diag"]
        assert node.sent.wait(recorder, lambda msg: None, timeout_s=10.0) == 0
    finally:
        for bus in buses:
            bus.shutdown()
