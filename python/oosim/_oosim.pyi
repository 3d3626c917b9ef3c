"""Typed stubs of the compiled module ``oosim._oosim`` (docs/python.md)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

_Path = Union[str, PathLike[str]]
_Sources = Tuple[str, str, Dict[str, Tuple[str, str]]]

__version__: str

class ScenarioError(ValueError):
    """Bad input, with the fields the CLI prints."""

    file: Optional[str]
    """The file as named to the loader."""
    line: Optional[int]
    """1-based line of the mistake."""
    column: Optional[int]
    """1-based column of the mistake."""
    key: Optional[str]
    """Dotted key path (``thrusters.trigger``, ``controller.gains[1]``)."""
    message: str
    """One-line description."""
    allowed: str
    """What is allowed there."""
    suggestion: Optional[str]
    """The closest valid key or value."""
    report: str
    """The whole diagnostic as the CLI draws it (without colour)."""

class RunError(RuntimeError):
    """A run that failed part-way."""

    run: Any
    """The partial :class:`oosim.Run` (its summary says ``"status": "failed"``)."""
    message: str
    """Why it stopped."""

class Scenario:
    """A validated scenario (docs/scenarios.md lists every key, with units)."""

    @staticmethod
    def from_file(path: _Path) -> Scenario:
        """Loads and validates a scenario file; raises :class:`ScenarioError`."""
    @staticmethod
    def from_toml(text: str, name: str = "<string>") -> Scenario:
        """Parses and validates scenario TOML text; ``name`` names it in messages."""
    def set(self, key: str, value: Any) -> Scenario:
        """A copy with the dotted key path ``key`` set to ``value``, validated by the loader."""
    def get(self, key: str) -> Any:
        """The value at the dotted key path ``key`` (defaults filled in), or None."""
    def to_toml(self) -> str:
        """The scenario as TOML, every default written out."""
    @property
    def name(self) -> str: ...
    @property
    def duration(self) -> float:
        """Simulated duration (s)."""
    @property
    def file(self) -> str:
        """The file name diagnostics give it."""
    @property
    def warnings(self) -> List[str]:
        """The loader's warnings, one line each."""

class SweepPlan:
    """A loaded sweep file with the texts of its base scenarios."""

    @staticmethod
    def from_file(path: _Path) -> SweepPlan: ...
    @staticmethod
    def from_toml(text: str, name: str = "sweep.toml", base_dir: _Path = ".") -> SweepPlan: ...
    @staticmethod
    def from_sources(file: str, text: str, bases: Dict[str, Tuple[str, str]]) -> SweepPlan: ...
    def sources(self) -> _Sources:
        """Everything :meth:`from_sources` needs, as plain strings."""
    @property
    def name(self) -> str: ...
    @property
    def runs(self) -> int:
        """Number of runs (samples times bases)."""
    @property
    def fingerprint(self) -> str: ...
    def header(self) -> List[str]:
        """The columns of runs.csv."""
    def emit(self, k: int) -> str:
        """Run ``k``'s scenario TOML, as ``oosim sweep --emit k`` prints it."""
    def run_rows(self, indices: Sequence[int], jobs: Optional[int] = None) -> List[List[str]]:
        """The runs.csv rows of runs ``indices``, GIL released, Ctrl-C between runs."""
    def csv(self, rows: List[List[str]]) -> str:
        """runs.csv text: the header and ``rows`` sorted by run index."""

def simulate(scenario: Scenario, stream: int = 0, reproducible: bool = False) -> Dict[str, Any]:
    """One run in memory, GIL released, Ctrl-C honoured: ``summary``, ``failure`` and the
    raw ``trajectory`` and ``events`` tables (``names``, ``rows``, ``data``: the numeric
    columns as little-endian float64 bytes, ``coded``: ``(position, name, codes,
    categories)`` of each text column, one int8 code per row)."""
def run_to_dir(
    scenario: Scenario, dir: _Path, stream: int = 0, reproducible: bool = False
) -> Tuple[Dict[str, Any], Optional[str], List[str]]:
    """``oosim run --out dir``; Ctrl-C raises KeyboardInterrupt and leaves ``dir`` as it was."""
def paper(out: _Path = "report", scenarios: _Path = "scenarios/paper") -> Dict[str, Any]: ...
def to_toml(value: Dict[str, Any]) -> str: ...
def rust_run_seconds(scenario: Scenario, repeats: int, keep_rows: bool = True) -> List[float]:
    """Seconds of each of ``repeats`` runs from Rust alone (the overhead benchmark's reference)."""
