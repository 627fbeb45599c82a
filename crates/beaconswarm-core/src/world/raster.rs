//! A building as a fine occupancy raster: a floor plan read from a ROS map, an
//! image or wall polygons, with walls at any angle.
//!
//! Coordinates are the grid's (x east, y south, metres from the raster's top-left
//! corner); pixel column `c` covers `[c * res, (c + 1) * res)`. Outside the raster
//! is wall. Each pixel keeps its chessboard distance to the nearest wall pixel
//! (its *clearance*), which makes the world's three questions cheap far from
//! walls: a ray jumps across the clear disc around it, a line of sight shorter
//! than the clearance needs no walk, and a body that clears it touches nothing.

use crate::geom::Vec2;

/// The largest clearance kept (pixels); farther walls read as this far.
const CLEAR_MAX: u8 = u8::MAX;

/// A ray jumps from pixels of at least this clearance; nearer walls it walks to pixel by pixel.
const JUMP_CLEARANCE: u8 = 3;

/// A building as an occupancy raster with its base beacon's place.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    res: f64,
    inv_res: f64,
    width: usize,
    height: usize,
    /// Per pixel, row-major: 0 a wall; k >= 1 the chessboard distance (pixels) to the
    /// nearest wall pixel or the outside, at most [`CLEAR_MAX`].
    clear: Vec<u8>,
    base: Vec2,
    free_count: usize,
}

/// Why a raster cannot be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RasterError(pub String);

impl std::fmt::Display for RasterError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RasterError {}

fn fail<T>(message: String) -> Result<T, RasterError> {
    Err(RasterError(message))
}

impl Raster {
    /// A raster of `width` x `height` pixels of side `res` metres, `free[i]` true where
    /// pixel i (row-major, row 0 the north edge) is floor; the base at the first free
    /// pixel's centre until [`Raster::place_base`] moves it.
    pub fn from_free(
        res: f64,
        width: usize,
        height: usize,
        free: &[bool],
    ) -> Result<Self, RasterError> {
        if !(res.is_finite() && res > 0.0) {
            return fail(format!(
                "resolution_m: must be a positive number of metres, not {res}"
            ));
        }
        if width == 0 || height == 0 {
            return fail(format!(
                "width x height: {width} x {height} pixels is empty"
            ));
        }
        if free.len() != width * height {
            return fail(format!(
                "runs: the raster holds {} pixels, not {width} x {height}",
                free.len()
            ));
        }
        let Some(first) = free.iter().position(|&f| f) else {
            return fail("runs: the plan has no floor".into());
        };
        let centre = |i: usize| (i as f64 + 0.5) * res;
        Ok(Raster {
            res,
            inv_res: 1.0 / res,
            width,
            height,
            free_count: free.iter().filter(|&&f| f).count(),
            clear: chessboard_clearance(width, height, free),
            base: Vec2::new(centre(first % width), centre(first / width)),
        })
    }

    /// A raster from run lengths: row-major pixels alternating wall, floor, wall...,
    /// starting with a run of walls (which may be 0 long).
    pub fn from_runs(
        res: f64,
        width: usize,
        height: usize,
        runs: &[u64],
    ) -> Result<Self, RasterError> {
        let total = width.saturating_mul(height);
        let sum = runs.iter().try_fold(0u64, |s, &r| s.checked_add(r));
        if sum != Some(total as u64) {
            return fail(format!(
                "runs: add up to {} pixels, not width x height = {width} x {height}",
                sum.map_or("too many".to_string(), |s| s.to_string())
            ));
        }
        let mut free = Vec::with_capacity(total);
        for (k, &run) in runs.iter().enumerate() {
            free.resize(free.len() + run as usize, k % 2 == 1);
        }
        Raster::from_free(res, width, height, &free)
    }

    /// Moves the base beacon to `base`, which must lie on the floor.
    pub fn place_base(&mut self, base: Vec2) -> Result<(), RasterError> {
        if !(base.x.is_finite() && base.y.is_finite()) {
            return fail(format!("base: ({}, {}) is not a point", base.x, base.y));
        }
        let (w, h) = self.extent_m();
        if !(0.0..w).contains(&base.x) || !(0.0..h).contains(&base.y) {
            return fail(format!(
                "base: ({:.2}, {:.2}) m is outside the raster (0-{w:.2} x 0-{h:.2} m)",
                base.x, base.y
            ));
        }
        if !self.is_free_at(base.x, base.y) {
            return fail(format!(
                "base: ({:.2}, {:.2}) m is inside a wall",
                base.x, base.y
            ));
        }
        self.base = base;
        Ok(())
    }

    /// Pixel side (m).
    pub fn resolution(&self) -> f64 {
        self.res
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Width and height in metres.
    pub fn extent_m(&self) -> (f64, f64) {
        (self.width as f64 * self.res, self.height as f64 * self.res)
    }

    /// The base beacon's place (m).
    pub fn base(&self) -> Vec2 {
        self.base
    }

    /// Free pixels.
    pub fn free_count(&self) -> usize {
        self.free_count
    }

    /// The free floor's area (m^2).
    pub fn free_area_m2(&self) -> f64 {
        self.free_count as f64 * self.res * self.res
    }

    /// The pixel column (or row) a coordinate in metres falls in (floor by hand, as `cell_of`).
    #[inline]
    fn px(&self, m: f64) -> i64 {
        let q = m * self.inv_res;
        let t = q as i64;
        t - i64::from((t as f64) > q)
    }

    /// The clearance of pixel (c, r): 0 a wall or outside the raster.
    #[inline]
    fn clear_px(&self, c: i64, r: i64) -> u8 {
        if c < 0 || r < 0 || c >= self.width as i64 || r >= self.height as i64 {
            0
        } else {
            self.clear[r as usize * self.width + c as usize]
        }
    }

    /// Whether pixel (c, r) is floor.
    pub fn is_free_px(&self, c: i64, r: i64) -> bool {
        self.clear_px(c, r) > 0
    }

    /// Whether the point (x, y) in metres lies on the floor.
    #[inline]
    pub fn is_free_at(&self, x: f64, y: f64) -> bool {
        self.clear_px(self.px(x), self.px(y)) > 0
    }

    /// A distance within which no wall lies from anywhere in the pixel of `p` (m).
    #[inline]
    pub fn safe_at(&self, p: Vec2) -> f64 {
        f64::from(self.clear_px(self.px(p.x), self.px(p.y)).saturating_sub(1)) * self.res
    }

    /// Row-major free flags of every pixel.
    pub fn free_pixels(&self) -> impl Iterator<Item = bool> + '_ {
        self.clear.iter().map(|&k| k > 0)
    }

    /// The pixels as run lengths (the form `from_runs` reads).
    pub fn runs(&self) -> Vec<u64> {
        let mut runs = vec![0u64];
        let mut free = false;
        for f in self.free_pixels() {
            if f != free {
                runs.push(0);
                free = f;
            }
            *runs.last_mut().expect("never empty") += 1;
        }
        runs
    }

    /// Distance from `from` along unit `dir` to the first wall, up to `max`. Where the
    /// clearance allows, the ray jumps; near walls it walks pixel boundaries (grid DDA).
    pub fn ray(&self, from: Vec2, dir: Vec2, max: f64) -> f64 {
        let (mut c, mut r) = (self.px(from.x), self.px(from.y));
        let mut k = self.clear_px(c, r);
        if k == 0 {
            return 0.0;
        }
        let mut t = 0.0;
        loop {
            if k >= JUMP_CLEARANCE {
                t += f64::from(k - 1) * self.res;
                if t >= max {
                    return max;
                }
                let p = from + dir * t;
                (c, r) = (self.px(p.x), self.px(p.y));
                k = self.clear_px(c, r);
                if k == 0 {
                    return t; // on a wall's edge, to rounding
                }
                continue;
            }
            match self.walk(from, dir, max, t, (c, r)) {
                Walk::Hit(t) => return t,
                Walk::Open(t2, cell, k2) => {
                    (t, (c, r), k) = (t2, cell, k2);
                }
            }
        }
    }

    /// Walks pixel boundaries from the point at `t` in pixel `cell` until a wall
    /// (or `max`), or a pixel clear enough to jump from.
    fn walk(&self, from: Vec2, dir: Vec2, max: f64, t: f64, cell: (i64, i64)) -> Walk {
        let (mut c, mut r) = cell;
        let p = from + dir * t;
        let step_c = if dir.x > 0.0 { 1 } else { -1 };
        let step_r = if dir.y > 0.0 { 1 } else { -1 };
        let edge = |cell: i64, step: i64| {
            if step > 0 {
                (cell + 1) as f64 * self.res
            } else {
                cell as f64 * self.res
            }
        };
        let (mut t_c, d_c) = if dir.x.abs() < 1e-12 {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (
                t + ((edge(c, step_c) - p.x) / dir.x).max(0.0),
                self.res / dir.x.abs(),
            )
        };
        let (mut t_r, d_r) = if dir.y.abs() < 1e-12 {
            (f64::INFINITY, f64::INFINITY)
        } else {
            (
                t + ((edge(r, step_r) - p.y) / dir.y).max(0.0),
                self.res / dir.y.abs(),
            )
        };
        loop {
            let t = if t_c < t_r {
                c += step_c;
                let t = t_c;
                t_c += d_c;
                t
            } else {
                r += step_r;
                let t = t_r;
                t_r += d_r;
                t
            };
            if t >= max {
                return Walk::Hit(max);
            }
            let k = self.clear_px(c, r);
            if k == 0 {
                return Walk::Hit(t);
            }
            if k >= JUMP_CLEARANCE {
                return Walk::Open(t, (c, r), k);
            }
        }
    }

    /// Whether the straight segment from `a` to `b` stays on the floor.
    pub fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        let d = b - a;
        let len = d.norm();
        if len < 1e-9 {
            return self.is_free_at(a.x, a.y);
        }
        self.ray(a, d * (1.0 / len), len) >= len
    }

    /// The nearest point of a wall within `reach` of `p`, and its distance, if any.
    pub fn nearest_wall(&self, p: Vec2, reach: f64) -> Option<(f64, Vec2)> {
        if self.safe_at(p) >= reach {
            return None;
        }
        let (c0, c1) = (self.px(p.x - reach), self.px(p.x + reach));
        let (r0, r1) = (self.px(p.y - reach), self.px(p.y + reach));
        let mut best: Option<(f64, Vec2)> = None;
        for row in r0..=r1 {
            for col in c0..=c1 {
                if self.clear_px(col, row) > 0 {
                    continue;
                }
                let (x0, y0) = (col as f64 * self.res, row as f64 * self.res);
                let q = Vec2::new(p.x.clamp(x0, x0 + self.res), p.y.clamp(y0, y0 + self.res));
                let dist = (p - q).norm();
                if dist < reach && best.is_none_or(|(d, _)| dist < d) {
                    best = Some((dist, q));
                }
            }
        }
        best
    }
}

/// Where a walk along a ray ended.
enum Walk {
    /// At a wall (or the ray's end), this far.
    Hit(f64),
    /// In a pixel clear enough to jump from: the distance, the pixel, its clearance.
    Open(f64, (i64, i64), u8),
}

/// Per pixel, its chessboard distance to the nearest wall pixel, the outside of the
/// raster counting as wall (two passes over the 8-neighbourhood, exact), capped at
/// [`CLEAR_MAX`]. The chessboard distance is at most the Euclidean one, so from any
/// point of a pixel of clearance k no wall lies within k - 1 pixels.
fn chessboard_clearance(width: usize, height: usize, free: &[bool]) -> Vec<u8> {
    let (w, h) = (width as i64, height as i64);
    let mut d: Vec<u8> = free
        .iter()
        .map(|&f| if f { CLEAR_MAX } else { 0 })
        .collect();
    let at = |d: &[u8], c: i64, r: i64| {
        if c < 0 || r < 0 || c >= w || r >= h {
            0
        } else {
            d[(r * w + c) as usize]
        }
    };
    for r in 0..h {
        for c in 0..w {
            let i = (r * w + c) as usize;
            if d[i] == 0 {
                continue;
            }
            let m = at(&d, c - 1, r)
                .min(at(&d, c - 1, r - 1))
                .min(at(&d, c, r - 1))
                .min(at(&d, c + 1, r - 1));
            d[i] = d[i].min(m.saturating_add(1));
        }
    }
    for r in (0..h).rev() {
        for c in (0..w).rev() {
            let i = (r * w + c) as usize;
            if d[i] == 0 {
                continue;
            }
            let m = at(&d, c + 1, r)
                .min(at(&d, c + 1, r + 1))
                .min(at(&d, c, r + 1))
                .min(at(&d, c - 1, r + 1));
            d[i] = d[i].min(m.saturating_add(1));
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A room of `w` x `h` m at `res`, walls one pixel thick around it, base in the middle.
    fn room(w: f64, h: f64, res: f64) -> Raster {
        let (cols, rows) = ((w / res).round() as usize, (h / res).round() as usize);
        let free: Vec<bool> = (0..rows * cols)
            .map(|i| {
                let (c, r) = (i % cols, i / cols);
                c > 0 && r > 0 && c + 1 < cols && r + 1 < rows
            })
            .collect();
        let mut r = Raster::from_free(res, cols, rows, &free).unwrap();
        r.place_base(Vec2::new(w / 2.0, h / 2.0)).unwrap();
        r
    }

    #[test]
    fn clearance_is_the_chessboard_distance_to_the_walls() {
        let r = room(1.0, 1.0, 0.1); // 10 x 10 pixels, a ring of walls
        assert_eq!(r.clear_px(0, 0), 0);
        assert_eq!(r.clear_px(1, 1), 1);
        assert_eq!(r.clear_px(4, 2), 2);
        assert_eq!(r.clear_px(4, 4), 4);
        assert_eq!(r.clear_px(-1, 4), 0, "outside is wall");
        assert_eq!(r.free_count(), 64);
    }

    #[test]
    fn rays_stop_at_wall_pixels_at_any_angle() {
        let r = room(20.0, 10.0, 0.05);
        let at = Vec2::new(10.0, 5.0);
        // the free floor runs from 0.05 to 19.95 m and 0.05 to 9.95 m
        assert!((r.ray(at, Vec2::new(1.0, 0.0), 30.0) - 9.95).abs() < 1e-9);
        assert!((r.ray(at, Vec2::new(0.0, -1.0), 30.0) - 4.95).abs() < 1e-9);
        assert_eq!(r.ray(at, Vec2::new(0.0, 1.0), 3.5), 3.5);
        let d = Vec2::from_bearing(30f64.to_radians()); // towards the north wall, 60 deg from it
        let want = 4.95 / 30f64.to_radians().cos();
        assert!((r.ray(at, d, 30.0) - want).abs() < 1e-9);
    }

    #[test]
    fn runs_round_trip_and_the_base_must_be_on_the_floor() {
        let r = room(1.0, 1.0, 0.1);
        let mut again = Raster::from_runs(0.1, 10, 10, &r.runs()).unwrap();
        assert!(
            (again.base() - Vec2::new(0.15, 0.15)).norm() < 1e-12,
            "the first free pixel"
        );
        again.place_base(r.base()).unwrap();
        assert_eq!(again, r);
        let err = again.place_base(Vec2::new(0.05, 0.5)).unwrap_err();
        assert!(err.0.contains("inside a wall"), "{err}");
        assert!(Raster::from_runs(0.1, 10, 10, &[3, 4]).is_err());
        assert!(Raster::from_runs(0.1, 10, 10, &[100]).is_err(), "no floor");
    }

    #[test]
    fn the_nearest_wall_point_is_found_within_reach() {
        let r = room(4.0, 4.0, 0.05);
        assert!(r.nearest_wall(Vec2::new(2.0, 2.0), 0.25).is_none());
        let (d, q) = r.nearest_wall(Vec2::new(0.2, 2.0), 0.25).unwrap();
        assert!((d - 0.15).abs() < 1e-9 && (q.x - 0.05).abs() < 1e-9);
        assert!(r.line_of_sight(Vec2::new(0.3, 0.3), Vec2::new(3.7, 3.7)));
        assert!(!r.line_of_sight(Vec2::new(0.3, 0.3), Vec2::new(4.5, 3.7)));
    }
}
