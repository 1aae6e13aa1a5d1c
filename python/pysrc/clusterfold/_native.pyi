"""Type stubs of the extension module `clusterfold._native` (see `clusterfold` for the API)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

class ClusterfoldError(Exception):
    """A config, model or computation clusterfold refused, with the CLI's message."""

def run(
    text: str,
    file: str,
    out: str,
    overrides: Sequence[str] = ...,
    resume: bool = ...,
    progress: bool = ...,
) -> List[Dict[str, str]]: ...
def version() -> str: ...
def models() -> List[str]: ...
def plot(
    directory: str,
    coordinate: Optional[str] = ...,
    format: str = ...,
    output: Optional[str] = ...,
    only: Optional[str] = ...,
) -> List[str]: ...

class NativeModel:
    def __init__(
        self,
        name: Optional[str] = ...,
        plugin: Optional[str] = ...,
        units: Optional[int] = ...,
        options: str = ...,
        parameters: Sequence[Tuple[str, float]] = ...,
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def dimension(self) -> int: ...
    @property
    def layout(self) -> Tuple[int, int, List[str]]: ...
    @property
    def parameters(self) -> List[Tuple[str, float]]: ...
    def set_parameter(self, name: str, value: float) -> None: ...
    def named_states(self) -> List[Tuple[str, str]]: ...
    def eval(self, x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def jacobian(self, x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def named_guess(self, name: str) -> str: ...
    def solve(
        self, partition: Sequence[int], guess: Sequence[float], frequency: Optional[float] = ...
    ) -> str: ...
    def stability(self, state: str) -> str: ...
    def continue_branch(
        self,
        state: str,
        parameter: str,
        bounds: Tuple[float, float],
        direction: float = ...,
        step: Optional[float] = ...,
        max_step: Optional[float] = ...,
        max_points: Optional[int] = ...,
    ) -> str: ...
