"""Array type aliases shared by the packages (annotations only; no behaviour).

``FloatArray`` is an ndarray of float64 (frequencies [Hz], positions [m], PSDs, ...),
``ComplexArray`` an ndarray of complex128 (receptances, transfer functions).
"""
from __future__ import annotations

from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["ArrayLike", "ComplexArray", "FloatArray", "IntArray"]

FloatArray: TypeAlias = NDArray[np.float64]
ComplexArray: TypeAlias = NDArray[np.complex128]
IntArray: TypeAlias = NDArray[np.intp]
