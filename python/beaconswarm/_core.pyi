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

def run_trials(config_jsons: list[str], threads: int = 0) -> list[tuple[bool, str]]:
    """Runs many trials in parallel: per config, (True, metrics JSON) or (False, error)."""

def audit_trial(config_json: str) -> str:
    """Audits one trial (docs/audit.md), as JSON."""

def audit_trials(config_jsons: list[str], threads: int = 0) -> list[tuple[bool, str]]:
    """Audits many trials in parallel: per config, (True, audit JSON) or (False, error)."""

def check_trial(config_json: str) -> None:
    """Raises ValueError if `run_trial` would refuse the config."""

def model_reference() -> str:
    """Every model parameter (key, default, unit, source, allowed, meaning), as JSON."""

def profiles() -> str:
    """Every profile (name, description, values with the paper's words), as JSON."""

def bench_rays(json: str) -> str:
    """Times ray casts on a building (map text or a plan object): casts per second, as JSON."""

def trial_defaults() -> str:
    """The top-level defaults of a trial config and the registered algorithms, as JSON."""

def run_batched(config_json: str, bridge: object, width: int) -> str:
    """Runs one trial of a Python controller pair (beaconswarm.controllers' bridge); the
    result as JSON, or ValueError with the trial's one line if the controller fails."""

def batched_model(config_json: str) -> str:
    """The model a batched controller of the config is configured from, as JSON."""

class VecEnv:
    """N environments whose explorers are agents; `beaconswarm.envs.VecSearchEnv` is its face."""

    def __init__(self, config_json: str, n_envs: int, seed: int, learner: bool,
                 energy_weight: float, action_limit_m: float) -> None: ...
    @property
    def n_envs(self) -> int: ...
    @property
    def agents(self) -> int: ...
    @property
    def bounds(self) -> tuple[list[float], list[float]]: ...
    def reset(self, env: int | None, seed: int) -> tuple[bytes, ...]:
        """Every environment (or `env`) anew; a step's arrays as bytes."""
    def step(self, actions: bytes) -> tuple[bytes, ...]:
        """One step of every environment; `actions` [E, A, 2] little-endian f64."""

class Sim:
    """A trial stepped from Python; `beaconswarm.sim.Sim` is its typed face."""

    def __init__(self, config_json: str) -> None: ...
    def step(self, n: int = 1) -> int:
        """Runs up to `n` control ticks; how many ran."""
    @property
    def done(self) -> bool: ...
    @property
    def time(self) -> float: ...
    @property
    def end_reason(self) -> str | None: ...
    @property
    def robots(self) -> int: ...
    def result(self) -> str:
        """The result as JSON (ValueError before the trial is over)."""
    def state(self) -> dict[str, object]:
        """The swarm as flat lists (u8 lists as bytes)."""
    def observation(self, i: int) -> dict[str, object] | None:
        """What robot i's controller received at the last tick."""
    def set_actions(self, actions: list[tuple[int, float, float]]) -> None:
        """Explorers' translation vectors (stirling2010_external only)."""
    def fail(self, i: int) -> None:
        """Robot i fails now (a beacon, not the base, or a robot in the air)."""
