from typing import Any, Sequence

from ._casimir import (
    Fates as Fates,
    StepError as StepError,
    System as System,
    Trajectory as Trajectory,
    __version__ as __version__,
    fate as fate,
    simulate as simulate,
    sweep as sweep,
    sweep_values as sweep_values,
)

def merge(parts: Sequence[list[dict[str, Any]]]) -> list[dict[str, Any]]: ...
def sweep_on(
    client: Any, system: System, param: str, shards: int, **kwargs: Any
) -> list[dict[str, Any]]: ...
