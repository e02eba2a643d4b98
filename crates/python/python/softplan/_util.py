"""Helpers of the package: the JSON bridge to :mod:`softplan._native` and numpy conversions."""

from __future__ import annotations

import json
import os
from typing import Any, List, Mapping, Optional, Sequence, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = Union[Sequence[float], np.ndarray]


def _jsonable(x: Any) -> Any:
    """Numpy arrays and scalars to plain Python, recursively (for the JSON bridge)."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def _dumps(x: Any) -> str:
    return json.dumps(_jsonable(x), allow_nan=True)


def _vec(x: Optional[ArrayLike], n: int, what: str) -> List[float]:
    if x is None:
        return [0.0] * n
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 1:
        from .errors import InvalidInputError

        e = InvalidInputError(f"{what} must be a 1-D array, got shape {a.shape}")
        e.field, e.value, e.kind = what, str(a.shape), "DimensionMismatch"
        raise e
    return a.tolist()


def _arr(x: Any, cols: Optional[int] = None) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if cols is not None and a.size == 0:
        a = a.reshape(0, cols)
    return a
