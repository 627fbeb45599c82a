//! Sensors with the paper's noise: infrared distance rays, relative range and
//! bearing, line-of-sight radio. Pure functions of the world's geometry; the
//! trial feeds their readings to the controllers.

pub mod radio;

use crate::geom::Vec2;
use crate::world::{cell_of, GridMap, CELL_M};
pub use crate::world::{line_of_sight, ray_to_wall};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Sensor figures and their noise, as the sensors read them (derived from the
/// parameter tree's `sensing` and `radio` sections by `from_model`).
#[derive(Clone, Debug)]
pub struct SensorParams {
    /// Infrared distance sensor range S_r (m).
    pub ir_range_m: f64,
    /// Infrared distance noise (std, m).
    pub ir_std_m: f64,
    /// Radio and relative-positioning range C_r (m).
    pub radio_range_m: f64,
    /// Relative range noise (std, m) at `rb_ref_m`, growing with range.
    pub range_std_m: f64,
    /// Relative bearing noise (std, radians).
    pub bearing_std_rad: f64,
    /// The range at which the range noise was measured (m).
    pub rb_ref_m: f64,
    /// Ultrasound altitude noise (std, m).
    pub altitude_std_m: f64,
    /// Readings of each ray a new beacon averages (its first second at 10 Hz).
    pub beacon_wall_samples: usize,
    /// Rays each infrared sensor casts over its sector (1: the sensor's own axis).
    pub rays_per_sensor: usize,
}

impl SensorParams {
    /// The sensors' view of the parameter tree.
    pub fn from_model(m: &crate::params::ModelParams) -> Self {
        SensorParams {
            ir_range_m: m.sensing.ir_range_m,
            ir_std_m: m.sensing.ir_std_m,
            radio_range_m: m.radio.range_m,
            range_std_m: m.radio.range_std_m,
            bearing_std_rad: m.radio.bearing_std_deg.to_radians(),
            rb_ref_m: m.radio.range_ref_m,
            altitude_std_m: m.sensing.altitude_std_m,
            beacon_wall_samples: m.sensing.beacon_wall_samples,
            rays_per_sensor: m.sensing.rays_per_sensor,
        }
    }
}

impl Default for SensorParams {
    fn default() -> Self {
        SensorParams::from_model(&crate::params::ModelParams::default())
    }
}

/// The eight ray directions: N, NE, E, SE, S, SW, W, NW (clockwise from North).
pub fn ray_dirs() -> [Vec2; 8] {
    let d = std::f64::consts::FRAC_1_SQRT_2;
    [
        Vec2::new(0.0, -1.0),
        Vec2::new(d, -d),
        Vec2::new(1.0, 0.0),
        Vec2::new(d, d),
        Vec2::new(0.0, 1.0),
        Vec2::new(-d, d),
        Vec2::new(-1.0, 0.0),
        Vec2::new(-d, -d),
    ]
}

/// The rays of the eight sensors, `per` to a sensor spread evenly over its 45-degree
/// sector (sensor s's rays at `s * per ..`); empty for one ray a sensor (its own axis).
pub fn sector_rays(per: usize) -> Vec<Vec2> {
    if per <= 1 {
        return Vec::new();
    }
    let step = std::f64::consts::FRAC_PI_4 / per as f64;
    let offsets: Vec<f64> = (0..per)
        .map(|k| (k as f64 - (per - 1) as f64 / 2.0) * step)
        .collect();
    ray_dirs()
        .iter()
        .flat_map(|d| offsets.iter().map(|a| d.turned(a.sin(), a.cos())))
        .collect()
}

/// A standard normal sample.
pub fn gauss<R: Rng>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

/// Per cell, the quadrants in which nothing within `OPEN_REACH_M` can be a wall: the
/// quadrant's 3 x 3 block of cells (this one in its corner) is all free. A ray or segment
/// that short, from a point in the cell into such a quadrant, stays in that block: it runs
/// its full length and has line of sight. A cell is open when all four are free (its
/// 5 x 5 block is), and then every such ray and segment does.
#[derive(Clone, Debug)]
pub struct OpenCells {
    width: i64,
    height: i64,
    quadrants: Vec<u8>,
}

/// The reach that a free quadrant guarantees from anywhere in its corner cell (m).
pub const OPEN_REACH_M: f64 = 2.0 * CELL_M;

/// All four quadrants free: an open cell.
pub const ALL_QUADRANTS: u8 = 0b1111;

/// The quadrant bit of a direction, as the grid walk steps it (`ray_to_wall`: a component
/// that is not positive steps down; one of zero never steps, so either block holds it).
#[inline]
pub fn quadrant_bit(d: Vec2) -> u8 {
    1 << (u8::from(d.x > 0.0) | (u8::from(d.y > 0.0) << 1))
}

impl OpenCells {
    /// Finds the free quadrants of every cell of `map`.
    pub fn new(map: &GridMap) -> Self {
        let (w, h) = (map.width() as i64, map.height() as i64);
        let block_free = |c: i64, r: i64, sc: i64, sr: i64| {
            (0..=2).all(|k| (0..=2).all(|l| map.is_free(c + k * sc, r + l * sr)))
        };
        let quadrants_of = |c: i64, r: i64| {
            [(-1, -1), (1, -1), (-1, 1), (1, 1)]
                .iter()
                .enumerate()
                .filter(|(_, &(sc, sr))| block_free(c, r, sc, sr))
                .fold(0u8, |m, (q, _)| m | 1 << q)
        };
        let quadrants = (0..h)
            .flat_map(|r| (0..w).map(move |c| (c, r)))
            .map(|(c, r)| quadrants_of(c, r))
            .collect();
        OpenCells {
            width: w,
            height: h,
            quadrants,
        }
    }

    /// The free quadrants of the cell of `p` (bits as [`quadrant_bit`]; none outside).
    #[inline]
    pub fn quadrants(&self, p: Vec2) -> u8 {
        let (c, r) = (cell_of(p.x), cell_of(p.y));
        if c >= 0 && r >= 0 && c < self.width && r < self.height {
            self.quadrants[(r * self.width + c) as usize]
        } else {
            0
        }
    }

    /// Whether `p` lies in an open cell.
    #[inline]
    pub fn at(&self, p: Vec2) -> bool {
        self.quadrants(p) == ALL_QUADRANTS
    }
}

/// A noisy infrared reading: the true distance plus Gaussian noise, within [0, range].
#[inline]
pub fn noisy_distance<R: Rng>(truth: f64, p: &SensorParams, rng: &mut R) -> f64 {
    if truth >= p.ir_range_m {
        return p.ir_range_m;
    }
    (truth + p.ir_std_m * gauss(rng)).clamp(0.0, p.ir_range_m)
}

/// What the range and bearing sensor's noise needs of a true horizontal offset: its
/// range, the range noise there, and its direction (worked out once for two attached
/// beacons, which never move).
#[derive(Clone, Copy, Debug)]
pub struct Offset {
    range: f64,
    range_std: f64,
    unit: Vec2,
}

impl Offset {
    /// The offset `truth` as the sensor's noise sees it.
    #[inline(always)]
    pub fn of(truth: Vec2, p: &SensorParams) -> Self {
        let range = truth.norm();
        let unit = if range > 0.0 {
            truth * (1.0 / range)
        } else {
            Vec2::new(0.0, 1.0) // the bearing atan2 gives a zero vector (pi)
        };
        Offset {
            range,
            range_std: p.range_std_m * (range / p.rb_ref_m).max(0.1),
            unit,
        }
    }

    /// A noisy reading of it (range and bearing noise).
    #[inline(always)]
    pub fn noisy<R: Rng>(&self, p: &SensorParams, rng: &mut R) -> Vec2 {
        let r = (self.range + self.range_std * gauss(rng)).max(0.0);
        let (sin, cos) = (p.bearing_std_rad * gauss(rng)).sin_cos();
        // The true direction turned by the bearing noise: no atan2, one sin_cos.
        self.unit.turned(sin, cos) * r
    }
}

/// A noisy relative position (range and bearing noise) of a true horizontal offset.
#[inline]
pub fn noisy_relative<R: Rng>(truth: Vec2, p: &SensorParams, rng: &mut R) -> Vec2 {
    Offset::of(truth, p).noisy(p, rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::parse_map;

    #[test]
    fn rays_hit_walls_at_the_right_distance() {
        let map = parse_map("#####\n#B..#\n#####\n").unwrap();
        let at = Vec2::new(4.5, 4.5); // centre of the base cell
        let dirs = ray_dirs();
        assert!((ray_to_wall(&map, at, dirs[0], 10.0) - 1.5).abs() < 1e-9);
        assert!((ray_to_wall(&map, at, dirs[2], 10.0) - 7.5).abs() < 1e-9);
        assert!((ray_to_wall(&map, at, dirs[6], 10.0) - 1.5).abs() < 1e-9);
        assert!((ray_to_wall(&map, at, dirs[2], 3.5) - 3.5).abs() < 1e-9);
    }

    #[test]
    fn walls_block_line_of_sight() {
        let map = parse_map("#####\n#B..#\n###.#\n#...#\n#####\n").unwrap();
        assert!(line_of_sight(
            &map,
            Vec2::new(4.5, 4.5),
            Vec2::new(10.5, 4.5)
        ));
        assert!(!line_of_sight(
            &map,
            Vec2::new(4.5, 4.5),
            Vec2::new(4.5, 10.5)
        ));
    }

    #[test]
    fn a_free_quadrant_is_what_the_grid_walk_finds() {
        use crate::world::generate::{mixed, SizeParams};
        use crate::world::Level;
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut clear, mut walls) = (0, 0);
        for seed in 0..6 {
            let map = mixed(Level::Medium, &SizeParams::default(), seed).unwrap();
            let open = OpenCells::new(&map);
            let (w, h) = (map.width() as f64 * CELL_M, map.height() as f64 * CELL_M);
            let mut dirs: Vec<Vec2> = ray_dirs().to_vec();
            for _ in 0..4000 {
                let p = Vec2::new(rng.gen_range(0.0..w), rng.gen_range(0.0..h));
                if !map.is_free(cell_of(p.x), cell_of(p.y)) {
                    continue;
                }
                dirs.truncate(8);
                dirs.push(Vec2::from_bearing(
                    rng.gen_range(0.0..std::f64::consts::TAU),
                ));
                for &d in &dirs {
                    let len = rng.gen_range(0.0..=OPEN_REACH_M);
                    let free = open.quadrants(p) & quadrant_bit(d) != 0;
                    let full = ray_to_wall(&map, p, d, OPEN_REACH_M) == OPEN_REACH_M;
                    assert!(
                        !free || full,
                        "{p:?} along {d:?}: a wall in a free quadrant"
                    );
                    assert!(!free || line_of_sight(&map, p, p + d * len));
                    if free {
                        clear += 1;
                    } else if !full {
                        walls += 1;
                    }
                }
            }
        }
        assert!(
            clear > 2_000 && walls > 10_000,
            "both cases met: {clear}, {walls}"
        );
    }

    #[test]
    fn open_cells_have_five_by_five_free_blocks() {
        let room = format!("{}\n", "#".repeat(9)) + &"#.......#\n".repeat(7) + &"#".repeat(9);
        let map = parse_map(&room.replacen('.', "B", 1)).unwrap();
        let open = OpenCells::new(&map);
        assert!(open.at(Vec2::new(4.0 * CELL_M + 0.1, 4.0 * CELL_M + 2.9)));
        assert!(
            !open.at(Vec2::new(2.5 * CELL_M, 4.5 * CELL_M)),
            "a wall two cells west"
        );
        let at = Vec2::new(4.0 * CELL_M + 0.01, 4.5 * CELL_M);
        let west = Vec2::new(-1.0, 0.0);
        assert_eq!(ray_to_wall(&map, at, west, OPEN_REACH_M), OPEN_REACH_M);
    }

    #[test]
    fn a_sensor_of_three_rays_sees_a_body_off_its_axis_that_one_ray_misses() {
        use super::radio::Scene;
        use rand::SeedableRng;
        let room = format!("{}\n", "#".repeat(9)) + &"#.......#\n".repeat(7) + &"#".repeat(9);
        let map = crate::world::World::Grid(parse_map(&room.replacen('.', "B", 1)).unwrap());
        let at = Vec2::new(4.5 * CELL_M, 4.5 * CELL_M);
        // A body 2 m away, 15 degrees east of North: outside the axis ray's reach
        // (its 0.25 m radius spans 7.2 degrees at 2 m), on the sector's east ray.
        let a = 15f64.to_radians();
        let body = at + Vec2::new(a.sin(), -a.cos()) * 2.0;
        let read = |per: usize| {
            let p = SensorParams {
                rays_per_sensor: per,
                ir_std_m: 0.0,
                ..SensorParams::default()
            };
            let scene = Scene::new(map.clone(), &p);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
            scene.read_rays(at, &ray_dirs(), 1, &[body], 0.25, &p, &mut rng)
        };
        let (one, three) = (read(1), read(3));
        assert_eq!(
            one[0],
            SensorParams::default().ir_range_m,
            "the axis ray misses it"
        );
        assert!(
            (three[0] - 1.75).abs() < 0.01,
            "the sector's ray meets it: {}",
            three[0]
        );
        assert_eq!(sector_rays(3).len(), 24);
        assert_eq!(
            sector_rays(3)[1],
            ray_dirs()[0],
            "a sensor's middle ray is its axis"
        );
    }

    #[test]
    fn bearings_are_clockwise_from_north() {
        assert!((Vec2::new(1.0, 0.0).bearing() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let v = Vec2::from_bearing(std::f64::consts::PI);
        assert!(v.x.abs() < 1e-12 && (v.y - 1.0).abs() < 1e-12);
    }
}
