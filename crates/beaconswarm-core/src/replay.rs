//! A replay of a trial for the viewer: frames at a chosen rate (docs/core-api.md).

use crate::geom::Vec3;
use crate::metrics::Coverage;
use crate::world::{print_map, World, CELL_M};
use serde::Serialize;

/// The coverage raster's shape.
#[derive(Clone, Debug, Serialize)]
pub struct CoverageGrid {
    pub res_m: f64,
    pub cols: usize,
    pub rows: usize,
    pub free: usize,
}

/// A floor plan's pixels, for the viewer: the raster's run lengths (row-major,
/// alternating wall and floor, walls first), in the coordinates of the frames.
#[derive(Clone, Debug, Serialize)]
pub struct RasterView {
    pub resolution_m: f64,
    pub width: usize,
    pub height: usize,
    pub runs: Vec<u64>,
}

/// One frame: every robot's position and state, and the swarm's totals so far.
#[derive(Clone, Debug, Serialize)]
pub struct Frame {
    pub t: f64,
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub z: Vec<f32>,
    pub state: Vec<u8>,
    pub dir: Vec<i8>,
    pub fwd: Vec<u8>,
    pub rev: Vec<u8>,
    pub cov_new: Vec<u32>,
    pub coverage: f64,
    pub collisions: u64,
    pub energy_j: f64,
    pub flying: u32,
}

fn cm(v: f64) -> f32 {
    ((v * 100.0).round() / 100.0) as f32
}

impl Frame {
    /// An empty frame at time `t` with the raster squares newly seen since the last.
    pub fn new(t: f64, cov_new: Vec<u32>) -> Self {
        Frame {
            t: (t * 1000.0).round() / 1000.0,
            x: Vec::new(),
            y: Vec::new(),
            z: Vec::new(),
            state: Vec::new(),
            dir: Vec::new(),
            fwd: Vec::new(),
            rev: Vec::new(),
            cov_new,
            coverage: 0.0,
            collisions: 0,
            energy_j: 0.0,
            flying: 0,
        }
    }

    /// Adds one robot (positions rounded to centimetres).
    pub fn push_robot(&mut self, pos: Vec3, state: u8, dir: i8, fwd: u8, rev: u8) {
        self.x.push(cm(pos.x));
        self.y.push(cm(pos.y));
        self.z.push(cm(pos.z));
        self.state.push(state);
        self.dir.push(dir);
        self.fwd.push(fwd);
        self.rev.push(rev);
    }
}

/// A whole replay.
#[derive(Clone, Debug, Serialize)]
pub struct Replay {
    pub version: u32,
    pub hz: f64,
    pub cell_m: f64,
    /// Radius of a camera's disc on the floor (m), as the coverage metric counts it.
    pub camera_radius_m: f64,
    /// The grid's map text, row by row (empty over a floor plan: see `raster`).
    pub map: Vec<String>,
    /// A floor plan's pixels (none on a grid).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub raster: Option<RasterView>,
    pub coverage_grid: CoverageGrid,
    pub robots: usize,
    /// How many directions a beacon's `dir` is one of, clockwise from North (absent: 4,
    /// the paper's; the scanner's K otherwise).
    #[serde(skip_serializing_if = "is_cardinal")]
    pub directions: usize,
    pub frames: Vec<Frame>,
    /// Every take-off and why (newer replays only; the viewer lists them).
    pub launches: Vec<crate::trial::Launch>,
}

/// Collects frames at a fixed rate of simulated time.
pub struct Recorder {
    replay: Replay,
    next_t: f64,
}

fn is_cardinal(k: &usize) -> bool {
    *k == 4
}

impl Recorder {
    /// Beacons' directions are of `k` (the algorithm's: `Algorithm::directions`).
    pub fn set_directions(&mut self, k: usize) {
        self.replay.directions = k;
    }

    /// A recorder for `robots` robots (the base included) at `hz` frames per second.
    pub fn new(
        map: &World,
        coverage: &Coverage,
        camera_radius_m: f64,
        robots: usize,
        hz: f64,
    ) -> Self {
        let (res_m, cols, rows, free) = coverage.shape();
        Recorder {
            replay: Replay {
                version: 1,
                hz,
                cell_m: CELL_M,
                camera_radius_m,
                map: map
                    .as_grid()
                    .map(|g| print_map(g).lines().map(str::to_owned).collect())
                    .unwrap_or_default(),
                raster: map.as_raster().map(|r| RasterView {
                    resolution_m: r.resolution(),
                    width: r.size().0,
                    height: r.size().1,
                    runs: r.runs(),
                }),
                coverage_grid: CoverageGrid {
                    res_m,
                    cols,
                    rows,
                    free,
                },
                robots,
                directions: 4,
                frames: Vec::new(),
                launches: Vec::new(),
            },
            next_t: 0.0,
        }
    }

    /// Whether a frame is due at time `t`.
    pub fn due(&self, t: f64) -> bool {
        t + 1e-9 >= self.next_t
    }

    /// Makes the next call to `due` true (the final frame at the end time).
    pub fn force_next(&mut self) {
        self.next_t = f64::NEG_INFINITY;
    }

    /// Adds a frame and schedules the next.
    pub fn push(&mut self, frame: Frame) {
        self.next_t = frame.t + 1.0 / self.replay.hz;
        if self
            .replay
            .frames
            .last()
            .is_some_and(|last| last.t == frame.t)
        {
            // Replacing a frame of the same time: keep the squares it saw.
            let last = self.replay.frames.pop().expect("checked above");
            let mut merged = last.cov_new;
            merged.extend_from_slice(&frame.cov_new);
            let mut frame = frame;
            frame.cov_new = merged;
            self.replay.frames.push(frame);
            return;
        }
        self.replay.frames.push(frame);
    }

    /// The finished replay, with the trial's take-offs.
    pub fn finish(mut self, launches: &[crate::trial::Launch]) -> Replay {
        self.replay.launches = launches.to_vec();
        self.replay
    }
}
