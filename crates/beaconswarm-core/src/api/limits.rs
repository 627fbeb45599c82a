//! Size limits of what the core accepts, and the ceiling a caller may raise them to.

use serde::{Deserialize, Serialize};

/// Size limits of what the core accepts; a caller may raise them (up to [`Limits::CEILING`]).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    /// Robots in a trial (the paper: 15-20; the benchmark: up to 10,000).
    pub robots: usize,
    /// Corridor cells of a generated building.
    pub cells: usize,
    /// Side of the square grid corridors grow in.
    pub grid: usize,
    /// Buildings measured by `map_stats`.
    pub samples: usize,
    /// Cells of a map (width x height), read or generated.
    pub map_cells: usize,
    /// Simulated seconds of a trial.
    pub time_cap_s: f64,
    /// Replay frames times robots: what a replay holds in memory. Read into Python (the
    /// result's JSON as lists) a robot-frame takes about 220 bytes, so the default
    /// (10 million) is about 2.2 GB at its peak.
    pub replay_robot_frames: u64,
    /// Threads of `run_trials`.
    pub threads: usize,
    /// Buildings measured by `map_stats` times the floor cells of each (all are held at once).
    pub stats_cells: usize,
    /// Cells of a generated open space (its generator's time grows with the square of it).
    pub open_cells: usize,
    /// Pixels of a floor plan's raster (width x height): a byte each in a trial, and its
    /// coverage raster besides. The default holds a 250 m x 250 m plan at 0.05 m.
    pub raster_cells: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            robots: 10_000,
            cells: 100_000,
            grid: 1_000,
            samples: 100_000,
            map_cells: 1_000_000,
            time_cap_s: 86_400.0,
            replay_robot_frames: 10_000_000,
            threads: 1_024,
            stats_cells: 200_000_000,
            open_cells: 10_000,
            raster_cells: 25_000_000,
        }
    }
}

impl Limits {
    /// How far a caller may raise the limits: beyond these, memory or time run out.
    pub const CEILING: Limits = Limits {
        robots: 1_000_000,
        cells: 10_000_000,
        grid: 100_000,
        samples: 10_000_000,
        map_cells: 10_000_000,
        time_cap_s: 31_536_000.0,
        replay_robot_frames: 1_000_000_000,
        threads: 65_536,
        stats_cells: 2_000_000_000,
        open_cells: 1_000_000,
        raster_cells: 1_000_000_000,
    };

    /// The limits as (name, value, ceiling), for checks and messages.
    fn entries(&self) -> [(&'static str, f64, f64); 11] {
        let c = Limits::CEILING;
        [
            ("robots", self.robots as f64, c.robots as f64),
            ("cells", self.cells as f64, c.cells as f64),
            ("grid", self.grid as f64, c.grid as f64),
            ("samples", self.samples as f64, c.samples as f64),
            ("map_cells", self.map_cells as f64, c.map_cells as f64),
            ("time_cap_s", self.time_cap_s, c.time_cap_s),
            (
                "replay_robot_frames",
                self.replay_robot_frames as f64,
                c.replay_robot_frames as f64,
            ),
            ("threads", self.threads as f64, c.threads as f64),
            ("stats_cells", self.stats_cells as f64, c.stats_cells as f64),
            ("open_cells", self.open_cells as f64, c.open_cells as f64),
            (
                "raster_cells",
                self.raster_cells as f64,
                c.raster_cells as f64,
            ),
        ]
    }

    /// Refuses limits above the ceiling (or not a number).
    pub(super) fn checked(self) -> Result<Limits, String> {
        for (name, value, ceiling) in self.entries() {
            if !(value.is_finite() && value <= ceiling) {
                return Err(format!(
                    "limits.{name} = {value} is above the ceiling of {ceiling}"
                ));
            }
        }
        Ok(self)
    }
}

/// The default limits as JSON (the Python layer reads them to word its messages).
pub fn default_limits() -> String {
    serde_json::to_string(&serde_json::json!({
        "default": Limits::default(),
        "ceiling": Limits::CEILING,
    }))
    .unwrap_or_default()
}
