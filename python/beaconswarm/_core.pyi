"""Type stubs of the native core (crates/beaconswarm-py): JSON strings in and out.

The typed face is `beaconswarm.api`; these are what it calls. Every function raises
ValueError with a one-line message (naming the key path) on input it refuses.
"""

__version__: str

class PanicException(BaseException):
    """A Rust panic (a bug: no input should cause one)."""

def generate_map(
    kind: str,
    seed: int,
    complexity: str = "medium",
    obstacles: str = "medium",
    params_json: str | None = None,
) -> str:
    """A generated building as map text."""

def parse_map(text: str, source: str = "<map>", limits_json: str | None = None) -> str:
    """Map text validated and in canonical form."""

def map_stats(
    kind: str,
    samples: int,
    seed: int,
    complexity: str = "medium",
    obstacles: str = "medium",
    params_json: str | None = None,
) -> str:
    """Statistics over generated buildings, as JSON."""

def default_limits() -> str:
    """The core's size limits and their ceiling, as JSON."""

def run_trial(config_json: str) -> str:
    """Runs one trial; its metrics as JSON."""

def run_trials(config_jsons: list[str], threads: int = 0) -> list[str]:
    """Runs many trials in parallel; metrics in input order."""

def audit_trial(config_json: str) -> str:
    """Audits one trial (docs/audit.md), as JSON."""

def audit_trials(config_jsons: list[str], threads: int = 0) -> list[str]:
    """Audits many trials in parallel; audits in input order."""

def check_trial(config_json: str) -> None:
    """Raises ValueError if `run_trial` would refuse the config."""

def model_reference() -> str:
    """Every model parameter (key, default, unit, source, allowed, meaning), as JSON."""

def trial_defaults() -> str:
    """The top-level defaults of a trial config and the registered algorithms, as JSON."""
