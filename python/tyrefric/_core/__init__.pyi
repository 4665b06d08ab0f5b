"""
tyrefric C++ core (private; use the tyrefric package)
"""
from __future__ import annotations
from . import brush
from . import magic_formula
from . import characteristic
from . import can
from . import estimator
from . import geometry
from . import vehicle
from . import pipeline
__all__: list[str]
__version__: str
