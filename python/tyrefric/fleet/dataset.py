"""Reading a batch output directory (``tyrefric batch -o OUT``) one log at a time.

Each Parquet file is one log; its ``tyrefric`` metadata record (``tyrefric.batch``) names
the car, the day, the source and the replay's rate. Readers here take only the columns they
need, so a summary of thousands of logs holds one log's columns at a time.
"""

from __future__ import annotations

import os
import pathlib
from typing import Any, Dict, Iterator, Optional, Sequence, Tuple, Union

import numpy as np
import pandas as pd

from tyrefric.batch import read_record
from tyrefric.estimator import is_valid

PathLike = Union[str, "os.PathLike[str]"]
WHEELS = ("fl", "fr")


def result_files(out: PathLike) -> list:
    files = sorted(pathlib.Path(out).glob("car=*/date=*/*.parquet"))
    if not files:
        raise FileNotFoundError(f"{out}: no batch results (car=*/date=*/*.parquet); run `tyrefric batch` first")
    return files


def iter_logs(out: PathLike, columns: Optional[Sequence[str]] = None) -> Iterator[Tuple[Dict[str, Any], pd.DataFrame]]:
    """(record, frame) per result file; ``columns`` limits what is read (missing ones are skipped)."""
    import pyarrow.parquet as pq

    for path in result_files(out):
        record = read_record(path)
        if record is None:
            continue
        names = pq.read_schema(path).names
        wanted = None if columns is None else [c for c in columns if c in names]
        yield record, pd.read_parquet(path, columns=wanted)


def valid(flags) -> np.ndarray:
    """The validity rule of every fleet product: the estimator's ``estimate_invalid`` bit is clear
    (``tyrefric.estimator.is_valid``), nothing else."""
    return np.asarray(is_valid(np.asarray(flags)), dtype=bool)
