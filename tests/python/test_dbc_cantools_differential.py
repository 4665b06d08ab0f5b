"""Differential test of the DBC loader and decoder against cantools (the pinned version in
requirements-dev.txt), on every real DBC under tests/data/dbc/ (provenance in SOURCES.md).

Loading, in both modes (cantools ``strict=True`` / ``strict=False``): where cantools loads
a file we load it with the same messages (id, format, length, CAN FD) and signals (layout,
scaling, multiplexing); where cantools refuses it we refuse it too. The named exceptions
are in docs/can.md ("DBC loading: differences from cantools") and asserted here.

Decoding: 1000 random payloads per message (seeded; multiplexers set to a value that
selects something nine times in ten, so every branch is exercised) decoded by both; every
value must be equal, the set of decoded signals the same, and where cantools refuses a
frame we must flag it (unknown multiplexer value, or a lenient signal beyond the frame).
"""

from __future__ import annotations

import pathlib
from typing import Dict, List, Optional, Tuple

import numpy as np
import pytest

cantools = pytest.importorskip("cantools")

from tyrefric import can as tcan  # noqa: E402

DATA = pathlib.Path(__file__).resolve().parents[1] / "data" / "dbc"
FILES = sorted(p.name for p in DATA.glob("*.dbc"))
PAYLOADS = 1000


def _load_cantools(path: pathlib.Path, strict: bool):
    try:
        return cantools.database.load_file(str(path), strict=strict), None
    except Exception as e:  # cantools raises several types (ParseError, Error, ValueError)
        return None, e


def _load_ours(path: pathlib.Path, strict: bool):
    try:
        return tcan.Dbc.load(path, strict=strict), None
    except ValueError as e:
        return None, e


def _unit(text: Optional[str]) -> str:
    # cantools reads every DBC as cp1252; we keep valid UTF-8 as UTF-8 (docs/can.md).
    if not text:
        return ""
    try:
        return text.encode("cp1252").decode("utf-8")
    except (UnicodeEncodeError, UnicodeDecodeError):
        return text


def _mux_ids(ids: List[Tuple[int, int]]) -> List[int]:
    return sorted(v for lo, hi in ids for v in range(lo, hi + 1))


def _compare_structure(ours: tcan.Dbc, theirs) -> None:
    # cantools keeps both messages of a duplicate id in its list; its id lookup (what
    # decoding uses) finds the later one, which is the one we keep.
    by_key = {(m.frame_id, m.is_extended_frame): m for m in theirs.messages}
    assert len(ours.messages) == len(by_key)
    for info in ours.messages:
        m = by_key[(info["id"], info["extended"])]
        assert info["name"] == m.name
        assert info["length"] == m.length, m.name
        assert info["fd"] == m.is_fd, m.name
        signals = {s.name: s for s in m.signals}
        assert sorted(signals) == sorted(s["name"] for s in info["signals"]), m.name
        names = [s["name"] for s in info["signals"]]
        for s in info["signals"]:
            c = signals[s["name"]]
            where = f"{m.name}.{c.name}"
            assert (s["start_bit"], s["size"]) == (c.start, c.length), where
            assert s["byte_order"] == c.byte_order, where
            assert (s["type"] == "signed") == (c.is_signed and not c.is_float) or s["type"].startswith("float"), where
            assert s["type"].startswith("float") == c.is_float, where
            assert s["factor"] == c.scale and s["offset"] == c.offset, where
            assert s["unit"] == _unit(c.unit), where
            assert s["is_multiplexer"] == c.is_multiplexer, where
            parent = names[s["multiplexer"]] if s["multiplexer"] >= 0 else None
            assert parent == c.multiplexer_signal, where
            theirs_ids = sorted(c.multiplexer_ids) if c.multiplexer_ids and c.multiplexer_signal else []
            assert _mux_ids(s["multiplexer_ids"]) == theirs_ids, where
            choices = {int(k): str(v) for k, v in (c.choices or {}).items()}
            assert {k: v for k, v in s["choices"].items()} == {k: _unit(v) for k, v in choices.items()}, where


def _bit_positions(start: int, size: int, byte_order: str) -> List[Tuple[int, int]]:
    """(byte, bit) of each signal bit, LSB first — for writing multiplexer values only."""
    if byte_order == "little_endian":
        return [((start + k) // 8, (start + k) % 8) for k in range(size)]
    pos, msb_first = start, []
    for _ in range(size):
        msb_first.append((pos // 8, pos % 8))
        pos = pos + 15 if pos % 8 == 0 else pos - 1
    return msb_first[::-1]


def _payloads(info: Dict, rng: np.random.Generator) -> np.ndarray:
    length = info["length"]
    data = rng.integers(0, 256, size=(PAYLOADS, max(length, 1)), dtype=np.uint8)[:, :length].copy()
    signals = info["signals"]
    for k, s in enumerate(signals):
        if not s["is_multiplexer"]:
            continue
        selectable = sorted({v for c in signals if c["multiplexer"] == k for v in _mux_ids(c["multiplexer_ids"])}
                            | set(s["choices"]))
        if not selectable or s["overruns_message"]:
            continue
        values = np.asarray(selectable, dtype=np.int64)[rng.integers(0, len(selectable), PAYLOADS)]
        keep = rng.random(PAYLOADS) < 0.9
        for j, (byte, bit) in enumerate(_bit_positions(s["start_bit"], s["size"], s["byte_order"])):
            if byte >= length:
                break
            want = ((values >> j) & 1).astype(np.uint8)
            cleared = data[keep, byte] & np.uint8(~(1 << bit) & 0xFF)
            data[keep, byte] = cleared | (want[keep] << bit).astype(np.uint8)
    return data


def _overlaps(ours: tcan.Dbc, info: Dict) -> bool:
    return any(kind == "lenient" and f"message '{info['name']}'" in text and "overlap" in text
               for _, kind, text in ours.report)


def _compare_signal_by_signal(info: Dict, message, data: np.ndarray, mine: np.ndarray) -> int:
    import copy

    compared = 0
    for j, s in enumerate(info["signals"]):
        if s["multiplexer"] >= 0 or s["overruns_message"]:
            continue
        signal = copy.deepcopy(message.get_signal_by_name(s["name"]))
        signal.multiplexer_ids, signal.multiplexer_signal, signal.is_multiplexer = None, None, False
        alone = cantools.database.can.Message(frame_id=message.frame_id, name=message.name, length=message.length,
                                              signals=[signal], strict=False)
        reference = np.array([float(alone.decode(row.tobytes(), decode_choices=False)[s["name"]]) for row in data])
        np.testing.assert_array_equal(mine[:, j], reference, err_msg=f"{message.name}.{s['name']}")
        compared += len(reference)
    assert compared > 0
    return compared


def _compare_decoding(ours: tcan.Dbc, theirs, seed: int) -> int:
    rng = np.random.default_rng(seed)
    by_key = {(m.frame_id, m.is_extended_frame): m for m in theirs.messages}
    compared = 0
    for index, info in enumerate(ours.messages):
        message = by_key[(info["id"], info["extended"])]
        length = info["length"]
        data = _payloads(info, rng)
        n = PAYLOADS
        result = ours.decoder.decode_arrays(np.full(n, info["id"], np.uint32), np.full(n, info["extended"], np.uint8),
                                            np.ascontiguousarray(data) if length else np.zeros((n, 1), np.uint8),
                                            np.full(n, length, np.uint8))
        assert np.all(np.asarray(result["message"]) == index)
        status = np.asarray(result["status"])
        names = [s["name"] for s in info["signals"]]
        mine = np.asarray(result["values"])[:, :len(names)]
        reference = np.full_like(mine, np.nan)
        refused = np.zeros(n, dtype=bool)
        column = {name: j for j, name in enumerate(names)}
        for i in range(n):
            try:
                decoded = message.decode(data[i].tobytes(), decode_choices=False, scaling=True)
            except cantools.database.errors.DecodeError:
                refused[i] = True
                continue
            for name, value in decoded.items():
                reference[i, column[name]] = float(value)
        flagged = (status == int(tcan.DecodeStatus.unknown_multiplexer)) | (
            status == int(tcan.DecodeStatus.signal_beyond_frame))
        if refused.all() and not flagged.all() and _overlaps(ours, info):
            # cantools refuses every frame of a message whose signals overlap (lenient
            # files): each unmultiplexed signal is checked against a one-signal cantools
            # message instead (docs/can.md, difference 2).
            compared += _compare_signal_by_signal(info, message, data, mine)
            continue
        np.testing.assert_array_equal(refused, flagged, err_msg=message.name)
        ok = ~refused
        # Same values and the same signals present (NaN = absent) in every accepted frame.
        np.testing.assert_array_equal(mine[ok], reference[ok], err_msg=message.name)
        compared += int(ok.sum()) * len(names)
    return compared


@pytest.mark.parametrize("name", FILES)
@pytest.mark.parametrize("strict", [True, False], ids=["strict", "lenient"])
def test_loads_as_cantools_does(name: str, strict: bool) -> None:
    path = DATA / name
    theirs, their_error = _load_cantools(path, strict)
    ours, our_error = _load_ours(path, strict)
    if theirs is None:
        assert ours is None, f"cantools refuses {name} ({their_error}) but we load it"
        return
    assert our_error is None, f"cantools loads {name}, we refuse it: {our_error}"
    _compare_structure(ours, theirs)
    # Nothing is dropped silently: every message of the file is in the database or the report.
    written = path.read_bytes().count(b"\nBO_ ") + path.read_bytes().startswith(b"BO_ ")
    dropped = [text for _, kind, text in ours.report if kind == "dropped" or "VECTOR__INDEPENDENT_SIG_MSG" in text]
    assert len(ours.messages) + sum("message" in t or "VECTOR__INDEPENDENT" in t for t in dropped) >= written


@pytest.mark.parametrize("name", FILES)
def test_decodes_as_cantools_does(name: str) -> None:
    path = DATA / name
    theirs, _ = _load_cantools(path, False)
    assert theirs is not None
    ours = tcan.Dbc.load(path, strict=False)
    compared = _compare_decoding(ours, theirs, seed=sum(map(ord, name)))
    assert compared > 0


def test_lenient_report_names_what_it_kept() -> None:
    ours = tcan.Dbc.load(DATA / "vw_pq.dbc", strict=False)
    texts = [t for _, _, t in ours.report]
    # Lenkhilfe_1 (2 bytes) has signals up to byte 5: kept and reported, as cantools keeps them.
    assert any("Lenkhilfe_1" in t and "does not fit" in t for t in texts)
    lh = next(m for m in ours.messages if m["name"] == "Lenkhilfe_1")
    assert any(s["overruns_message"] for s in lh["signals"])
    with pytest.raises(ValueError, match=r"vw_pq\.dbc:\d+: .*(does not fit|overlap)"):
        tcan.Dbc.load(DATA / "vw_pq.dbc", strict=True)


def test_loading_a_directory_is_an_error() -> None:
    with pytest.raises(ValueError, match="is a directory, expected a DBC file"):
        tcan.Dbc.load(DATA)


def test_cp1252_text_is_read_as_cantools_reads_it() -> None:
    # cantools_choices.dbc is Windows-1252 (not valid UTF-8): the same text as cantools gives.
    raw = (DATA / "cantools_choices.dbc").read_bytes()
    ours = tcan.Dbc.parse(raw, "choices.dbc")
    theirs = cantools.database.load_string(raw.decode("cp1252"), "dbc")
    texts = {str(v) for m in theirs.messages for s in m.signals for v in (s.choices or {}).values()}
    assert texts == {t for m in ours.messages for s in m["signals"] for t in s["choices"].values()}
    assert any(ord(c) > 127 for t in texts for c in t)
