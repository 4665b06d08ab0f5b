"""Other log formats and streaming: a drive's candump log (frames encoded with cantools, as
in test_replay.py) is written again by python-can's own writers as ASC, BLF, TRC and MF4;
`tyrefric replay` on each gives the same estimates as on the candump log, with the numbered
channels mapped onto the configured buses from the config alone. The streaming form gives
the same rows on a generator, stops cleanly on an endless one and runs on python-can's
`virtual` bus; error frames survive the python-can path."""

from __future__ import annotations

import itertools
import threading

import can as pycan
import cantools
import numpy as np
import pandas as pd
import pytest

import tyrefric
from test_replay import encode_log, sensor_frame
from tyrefric.can import DBC_DIR, _can
from tyrefric.cli import main
from tyrefric.pipeline import default_channels, log_format

FORMATS = [".asc", ".blf", ".trc", ".mf4"]


@pytest.fixture(scope="module")
def config():
    return tyrefric.load_config()


@pytest.fixture(scope="module")
def drive(config, tmp_path_factory):
    dbs = {name: cantools.database.load_file(str(DBC_DIR / f"{name}.dbc"))
           for name in ("vehicle_esc", "correvit_s350", "bk5150_canopen", "arm_angle_adc")}
    folder = tmp_path_factory.mktemp("formats")
    path = folder / "drive.log"
    encode_log(sensor_frame(config, n=300), config, dbs, path)
    return path


def candump_messages(path):
    """python-can Messages of a candump log, read by tyrefric's C++ reader (python-can's
    own candump reader turns error frames into data frames)."""
    frames = _can.read_candump_frames(str(path), True)
    names = list(frames["stats"]["interfaces"])
    out = []
    for k in range(len(frames["t_ns"])):
        kind = int(frames["kind"][k])
        length = int(frames["length"][k])
        out.append(pycan.Message(
            timestamp=int(frames["t_ns"][k]) / 1e9, arbitration_id=int(frames["id"][k]),
            is_extended_id=bool(frames["extended"][k]), is_error_frame=kind == 2, is_remote_frame=kind == 1,
            dlc=length, data=None if kind == 1 else bytes(np.asarray(frames["data"][k])[:length]),
            channel=names[int(frames["bus"][k])]))
    return out


def write_with_python_can(messages, path):
    with pycan.Logger(str(path)) as writer:
        for msg in messages:
            writer.on_message_received(msg)


@pytest.fixture(scope="module")
def reference(drive, config):
    return tyrefric.replay(drive, config)


def test_suffix_chooses_the_reader():
    assert log_format("a.log") == log_format("a.log.gz") == log_format("a") == "candump"
    assert [log_format(f"x{s}") for s in FORMATS] == FORMATS
    assert log_format("X.BLF") == ".blf" and log_format("x.asc.gz") == ".asc"


def test_channels_come_from_the_config(config):
    # Interfaces can0/can1/can2: python-can's channel2int numbers, TRC counting from 1.
    assert default_channels(config) == {"0": "vehicle", "1": "optical", "2": "tie_rod"}
    assert default_channels(config, 1) == {"1": "vehicle", "2": "optical", "3": "tie_rod"}


@pytest.mark.parametrize("suffix", FORMATS)
def test_each_format_gives_the_candump_estimates(suffix, drive, reference, config, tmp_path, capsys):
    path = tmp_path / f"drive{suffix}"
    write_with_python_can(candump_messages(drive), path)
    got = tyrefric.replay(path, config)
    assert len(got) == len(reference) > 250
    pd.testing.assert_frame_equal(got, reference, check_exact=True)
    # The same through the command line.
    out = tmp_path / "results.csv"
    assert main(["replay", str(path), "--config", str(tyrefric.default_config_path()), "-o", str(out)]) == 0
    from_cli = pd.read_csv(out)
    np.testing.assert_array_equal(from_cli["mu_potential_fl"].to_numpy(), reference["mu_potential_fl"].to_numpy())
    capsys.readouterr()


def test_a_format_with_unmapped_channels_is_an_error(drive, config, tmp_path):
    path = tmp_path / "drive.blf"
    write_with_python_can(candump_messages(drive), path)
    with pytest.raises(tyrefric.UnusableLogError, match=r"no frame is on a configured bus .* frames on 0, 1, 2\); configured buses: .*vehicle \(can0\)"):
        tyrefric.replay(path, config, channels={"0": "7", "1": "8", "2": "9"})


def test_error_frames_survive_the_python_can_path(config, tmp_path):
    """A bus-off error frame (20000040#...) in candump text is an error frame in the
    supervisor's bus-state model on every path: the C++ candump reader, a BLF written by
    python-can, and python-can Messages."""
    lines = [f"(1700000000.{k * 5000:06d}) can0 086#0000000000000000" for k in range(100)]
    lines.insert(50, "(1700000000.250000) can0 20000040#0000000000000000")
    log = tmp_path / "busoff.log"
    log.write_text("\n".join(lines) + "\n")
    reference = tyrefric.replay(log, config).attrs["stats"]["bus_state_changes"]["vehicle"]
    assert reference >= 1
    messages = candump_messages(log)
    assert sum(m.is_error_frame for m in messages) == 1
    blf = tmp_path / "busoff.blf"
    write_with_python_can(messages, blf)
    assert tyrefric.replay(blf, config).attrs["stats"]["bus_state_changes"]["vehicle"] == reference
    assert tyrefric.replay_messages(messages, config).attrs["stats"]["bus_state_changes"]["vehicle"] == reference
    rows = list(tyrefric.iter_estimates(messages, config))
    assert len(rows) == len(tyrefric.replay(log, config))


def test_streaming_gives_the_replay_rows(drive, reference, config):
    rows = list(tyrefric.iter_estimates(iter(candump_messages(drive)), config))
    streamed = pd.DataFrame(rows)
    # The stream has no first frame to count from: its t is the bus clock, replay's t_absolute.
    assert list(streamed.columns) + ["t_absolute"] == list(reference.columns)
    on_bus_clock = reference.drop(columns="t_absolute").assign(t=reference["t_absolute"])
    pd.testing.assert_frame_equal(streamed, on_bus_clock, check_dtype=False, check_exact=True)
    seen = []
    assert tyrefric.replay_stream(candump_messages(drive), seen.append, config) == len(reference)
    assert seen[-1] == rows[-1]


def test_streaming_an_endless_iterator(drive, config):
    """The generator never ends (the drive repeated with later stamps); estimates keep
    coming and the caller stops when it has enough."""
    messages = candump_messages(drive)
    span = messages[-1].timestamp - messages[0].timestamp + 0.005

    def forever():
        for lap in itertools.count():
            for m in messages:
                yield pycan.Message(timestamp=m.timestamp + lap * span, arbitration_id=m.arbitration_id,
                                    is_extended_id=m.is_extended_id, data=m.data, dlc=m.dlc, channel=m.channel)

    first = list(itertools.islice(tyrefric.iter_estimates(forever(), config), 1000))
    assert len(first) == 1000
    t = np.array([r["t"] for r in first])
    assert np.all(np.diff(t) > 0)


def test_streaming_a_live_virtual_bus(drive, config):
    """python-can's virtual interface: a sender thread plays the vehicle bus of the drive
    onto a virtual bus at about real pace, the estimator iterates the receiving end (as it
    would a SocketCAN bus) and the caller stops after 20 estimates. The virtual bus stamps
    each message with the wall clock and its own channel name, mapped onto "vehicle"."""
    import time

    messages = [m for m in candump_messages(drive) if m.channel == "can0"]
    channel = "tyrefric-test-virtual"
    stop = threading.Event()
    with pycan.Bus(interface="virtual", channel=channel) as rx, pycan.Bus(interface="virtual", channel=channel) as tx:
        def send():
            for m in messages:
                if stop.is_set():
                    return
                tx.send(m)
                time.sleep(0.0015)  # three frames per 5 ms row

        sender = threading.Thread(target=send)
        sender.start()
        try:
            rows = list(itertools.islice(tyrefric.iter_estimates(rx, config, channels={channel: "vehicle"}), 20))
        finally:
            stop.set()
            sender.join()
    assert len(rows) == 20
    t = np.array([r["t"] for r in rows])
    assert np.all(np.diff(t) > 0) and abs(t[-1] - time.time()) < 60
    assert all(np.isfinite(r["mu_potential_fl"]) for r in rows)


def test_candump_oddities_read_as_canplayer_does(tmp_path):
    """Item 10 of issue 14 through Python: a comment, tabs and double blanks, trailing
    blanks and text are read as canplayer reads them; a non-ASCII interface name and a NUL
    byte each cost their own line only (no UnicodeDecodeError, no swallowed next line)."""
    frame = "086#0000000000000000"
    text = (b"# candump -l header\n"
            + f"(1.000000)\tcan0  {frame} \n".encode()
            + f"(1.000001) can\xe9 {frame}\n".encode("latin-1")
            + b"\x00" + f"(1.000002) can0 {frame}\n".encode()
            + f"(1.000003) can0 {frame} trailing text\n".encode())
    path = tmp_path / "odd.log"
    path.write_bytes(text)
    df = tyrefric.can.read_candump(path, "vehicle_esc")
    stats = df.attrs["stats"]
    assert df["t_ns"].tolist() == [1_000_000_000, 1_000_003_000]
    assert stats["bad_lines"] == 2 and stats["lines"] == 5
    assert [e[0] for e in stats["errors"]] == [3, 4]
    assert "NUL byte" in stats["errors"][1][1]
    assert stats["interfaces"] == ["can0"]
    # read_log chooses the reader by suffix: the same file is candump text.
    assert tyrefric.can.read_log(path, "vehicle_esc")["t_ns"].tolist() == df["t_ns"].tolist()
