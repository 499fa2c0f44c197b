from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
DEFAULT_MEMORY_LIMIT: int
SOBOL_MAX_DIM: int
PRIME_COUNT: int

def generate(pattern: str, n: int, d: int, seed: int, start: int, options: dict[str, Any],
             memory_limit: int) -> npt.NDArray[np.float64]: ...
def poisson(radius: float, l_bounds: list[float], u_bounds: list[float], seed: int, toroidal: bool,
            ncandidates: int, surface: bool, maximal: bool, max_points: int | None,
            memory_limit: int) -> npt.NDArray[np.float64]: ...
def patterns() -> list[dict[str, Any]]: ...
