"""Type stub of the C kernels (src/kinchain/_ckernels.c): each returns None for joint values
it does not take (not a finite, C-contiguous, native float64 array of shape (..., n))."""

import numpy as np

PARALLEL_MIN: int
LANES: int

def fk(params: np.ndarray, q: object, /) -> np.ndarray | None: ...
def frames(params: np.ndarray, q: object, /) -> np.ndarray | None: ...
def jacobian(
    params: np.ndarray,
    q: object,
    link: int = ...,
    point: np.ndarray = ...,
    local: bool = ...,
    /,
) -> np.ndarray | None: ...
def rotation_defects(T: np.ndarray, /) -> np.ndarray: ...
def rigid_defects(T: np.ndarray, /) -> np.ndarray: ...
def threads() -> int: ...
