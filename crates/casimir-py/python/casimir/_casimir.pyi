"""Type stubs of casimir's extension module (see the docstrings there)."""

from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

class StepError(RuntimeError):
    """A run that stopped on a step it could not take."""

    trajectory: Trajectory

class System:
    @staticmethod
    def rigid_body(
        inertia: tuple[float, float, float] = (4.0, 1.5, 1.0),
        case: str = "I",
        m0: Optional[float] = None,
        gain: float = 1.0,
    ) -> System: ...
    @staticmethod
    def typed(
        hamiltonian: str,
        casimir: str,
        phi: str = "c",
        params: Optional[Sequence[tuple[str, float]]] = None,
        gain: float = 1.0,
    ) -> System: ...
    @staticmethod
    def poisson(
        vars: Sequence[str],
        poisson: str,
        hamiltonian: str,
        casimir: str,
        keep: Sequence[str] = (),
        params: Optional[Sequence[tuple[str, float]]] = None,
        gain: float = 1.0,
    ) -> System: ...
    @staticmethod
    def algebra(
        name: str,
        hamiltonian: str,
        casimir: str,
        keep: Sequence[str] = (),
        params: Optional[Sequence[tuple[str, float]]] = None,
        gain: float = 1.0,
    ) -> System: ...
    @staticmethod
    def preset(name: str, gain: float = 1.0) -> System: ...
    @property
    def kind(self) -> str: ...
    @property
    def dim(self) -> int: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def kept_names(self) -> list[str]: ...
    @property
    def x0(self) -> Optional[npt.NDArray[np.float64]]: ...
    def field(self, x: Sequence[float]) -> npt.NDArray[np.float64]: ...
    def energy(self, x: Sequence[float]) -> float: ...
    def casimir(self, x: Sequence[float]) -> float: ...
    def kept(self, x: Sequence[float]) -> npt.NDArray[np.float64]: ...
    def criticals(self, x0: Optional[Sequence[float]] = None) -> list[dict[str, Any]]: ...
    def check(self, x0: Optional[Sequence[float]] = None) -> list[dict[str, Any]]: ...

class Trajectory:
    t: npt.NDArray[np.float64]
    x: npt.NDArray[np.float64]
    H: npt.NDArray[np.float64]
    C: npt.NDArray[np.float64]
    K: npt.NDArray[np.float64]
    L: Optional[npt.NDArray[np.float64]]
    q: Optional[npt.NDArray[np.float64]]
    names: list[str]
    kept_names: list[str]
    stats: dict[str, int]
    integrator: str
    kind: str
    def __len__(self) -> int: ...
    def columns(self) -> dict[str, npt.NDArray[np.float64]]: ...
    def to_pandas(self) -> Any: ...

class Fates:
    starts: npt.NDArray[np.float64]
    labels: list[str]
    legend: list[str]
    codes: npt.NDArray[np.int32]
    t_settle: npt.NDArray[np.float64]
    criticals: list[dict[str, Any]]
    fractions: dict[str, float]
    grid: Optional[tuple[int, int]]
    missed: int
    certified: list[dict[str, Any]]
    def __len__(self) -> int: ...

def simulate(
    system: System,
    x0: Optional[Sequence[float]] = None,
    t_end: float = 200.0,
    integrator: str = "dp54",
    rtol: float = 1e-12,
    atol: float = 1e-14,
    dt: float = 0.01,
    samples: Optional[Sequence[float]] = None,
    every: Optional[float] = None,
    rate: Optional[int] = None,
    max_steps: int = 5_000_000,
) -> Trajectory: ...
def fate(
    system: System,
    x0: Optional[Sequence[float]] = None,
    n: Optional[int] = None,
    grid: Optional[tuple[int, int]] = None,
    radius: float = 0.3,
    t_max: float = 3000.0,
    device: str = "cpu",
    threads: Optional[int] = None,
    slice: Optional[tuple[str, str]] = None,
    half_width: float = 1.0,
) -> Fates: ...
def sweep(
    system: System,
    param: str,
    x0: Optional[Sequence[float]] = None,
    n: Optional[int] = None,
    grid: Optional[tuple[int, int]] = None,
    t_max: float = 3000.0,
    shard: Optional[tuple[int, int]] = None,
    device: str = "cpu",
    threads: Optional[int] = None,
    radius: float = 0.3,
) -> list[dict[str, Any]]: ...
def sweep_values(param: str) -> int: ...
