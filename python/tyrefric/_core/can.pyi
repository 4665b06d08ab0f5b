"""
CAN frames, candump logs, DBC decoding
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str]
class CandumpParseError(ValueError):
    pass
class DecodeStatus:
    """
    Members:
    
      ok
    
      unknown_id
    
      too_short
    
      not_data_frame
    
      longer_than_defined
    
      unknown_multiplexer
    
      signal_beyond_frame
    """
    __members__: typing.ClassVar[dict[str, DecodeStatus]]
    longer_than_defined: typing.ClassVar[DecodeStatus]
    not_data_frame: typing.ClassVar[DecodeStatus]
    ok: typing.ClassVar[DecodeStatus]
    signal_beyond_frame: typing.ClassVar[DecodeStatus]
    too_short: typing.ClassVar[DecodeStatus]
    unknown_id: typing.ClassVar[DecodeStatus]
    unknown_multiplexer: typing.ClassVar[DecodeStatus]
    @typing.overload
    def __eq__(self, other: DecodeStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: DecodeStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Database:
    @staticmethod
    def load(path: str, strict: bool = True) -> Database:
        ...
    @staticmethod
    def parse(text: typing.Any, source_name: str = '<dbc>', strict: bool = True) -> Database:
        ...
    def messages(self) -> list:
        ...
    @property
    def report(self) -> list:
        ...
    @property
    def source(self) -> str:
        ...
class Decoder:
    def __init__(self, database: Database) -> None:
        ...
    def decode_arrays(self, ids: typing.Annotated[numpy.typing.ArrayLike, numpy.uint32], extended: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], data: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], lengths: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8]) -> dict:
        ...
    def find(self, id: typing.SupportsInt | typing.SupportsIndex, extended: bool = False) -> int:
        ...
    @property
    def max_signal_count(self) -> int:
        ...
def compute_checksum(kind: str, payload: bytes, skip_byte: typing.SupportsInt | typing.SupportsIndex) -> int:
    """
    The supervisor's checksum of payload without byte skip_byte (the checksum's own byte).
    """
def expected_checksum(kind: str, payload: bytes, checksum_byte: typing.SupportsInt | typing.SupportsIndex, counter: typing.SupportsInt | typing.SupportsIndex = 0, data_id: typing.SupportsInt | typing.SupportsIndex = 0, data_id_mode: str = 'both', data_id_list: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> int:
    ...
def read_candump_decoded(path: str, decoder: Decoder, strict: bool = False, columns: bool = False) -> dict:
    """
    Read and decode a candump log in one pass: t_ns, bus, status, message and values[n, max_signals] (NaN where absent), or with columns=True one float64 array per signal of the database in 'columns'.
    """
def read_candump_frames(path: str, strict: bool = False) -> dict:
    ...
def write_candump(path: str, t_ns: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], bus: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], ids: typing.Annotated[numpy.typing.ArrayLike, numpy.uint32], extended: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], data: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], lengths: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], interfaces: collections.abc.Sequence[str]) -> None:
    ...
