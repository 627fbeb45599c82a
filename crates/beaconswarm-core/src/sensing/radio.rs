//! The world as the sensors meet it ([`Scene`]: the building, and where no wall can be
//! near) and the radio ([`Radio`]): who hears whom, with line of sight, and
//! the cache of links between attached beacons, which never move.

use super::OPEN_REACH_M;
use super::{noisy_distance, noisy_relative, Offset, OpenCells, SensorParams};
use super::{quadrant_bit, ALL_QUADRANTS};
use crate::control::{Heard, Message};
use crate::geom::{Vec2, Vec3};
use crate::physics::Body;
use crate::spatial::{SpatialGrid, StaticIndex};
use crate::world::{RayOrigin, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The building and, on a grid, its open cells, where rays and radio links cannot
/// meet a wall (a raster knows that of every pixel: its clearance).
pub struct Scene {
    pub map: World,
    /// None on a raster, or when a sensor reaches farther than an open cell guarantees.
    open: Option<OpenCells>,
    /// The infrared sensors' rays when each casts more than one (`sensing::sector_rays`).
    sector: Vec<Vec2>,
}

impl Scene {
    /// The scene of `map` for sensors of these ranges.
    pub fn new(map: World, p: &SensorParams) -> Self {
        let near = p.ir_range_m <= OPEN_REACH_M && p.radio_range_m <= OPEN_REACH_M;
        Scene {
            open: map.as_grid().filter(|_| near).map(OpenCells::new),
            sector: super::sector_rays(p.rays_per_sensor),
            map,
        }
    }

    /// The true distance along `d` from `at` to the nearest wall or body (discs of
    /// `radius` at `robots`), at most the infrared range (`free`: the free quadrants
    /// at `at`; in one, no wall is in reach).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn along(
        &self,
        at: Vec2,
        origin: RayOrigin,
        d: Vec2,
        free: u8,
        robots: &[Vec2],
        radius: f64,
        p: &SensorParams,
    ) -> f64 {
        let wall = if free != 0 && free & quadrant_bit(d) != 0 {
            p.ir_range_m
        } else {
            self.map.ray_from(origin, at, d, p.ir_range_m)
        };
        robots
            .iter()
            .filter_map(|&c| ray_to_disc(at, d, c, radius))
            .fold(wall, f64::min)
    }

    /// The free quadrants at `p` (none on a raster: `OpenCells`).
    #[inline]
    fn free_quadrants(&self, p: Vec2) -> u8 {
        self.open.as_ref().map_or(0, |o| o.quadrants(p))
    }

    /// Eight infrared readings at `at` along `dirs`, each the mean of `samples` noisy ones.
    pub fn read_walls(
        &self,
        at: Vec2,
        dirs: &[Vec2; 8],
        samples: usize,
        p: &SensorParams,
        rng: &mut ChaCha8Rng,
    ) -> [f64; 8] {
        self.read_rays(at, dirs, samples, &[], 0.0, p, rng)
    }

    /// Eight readings as [`Scene::read_walls`], the rays also stopped by the bodies
    /// (discs of `radius`) of the robots at `robots` (those near, not this one).
    #[allow(clippy::too_many_arguments)]
    pub fn read_rays(
        &self,
        at: Vec2,
        dirs: &[Vec2; 8],
        samples: usize,
        robots: &[Vec2],
        radius: f64,
        p: &SensorParams,
        rng: &mut ChaCha8Rng,
    ) -> [f64; 8] {
        let free = self.free_quadrants(at);
        if free == ALL_QUADRANTS && robots.is_empty() {
            return [p.ir_range_m; 8]; // what noisy_distance gives a clear ray
        }
        let k = samples.max(1);
        let origin = self.map.ray_origin(at);
        let mut out = [0.0; 8];
        let per = self.sector.len() / dirs.len();
        for (s, (o, &axis)) in out.iter_mut().zip(dirs).enumerate() {
            // A sensor reports the nearest of its rays (one ray: along its axis).
            let truth = if per == 0 {
                self.along(at, origin, axis, free, robots, radius, p)
            } else {
                let rays = &self.sector[s * per..(s + 1) * per];
                rays.iter()
                    .map(|&d| self.along(at, origin, d, free, robots, radius, p))
                    .fold(f64::INFINITY, f64::min)
            };
            let sum: f64 = (0..k).map(|_| noisy_distance(truth, p, rng)).sum();
            *o = sum / k as f64;
        }
        out
    }

    /// A beacon scanner's readings at `at` along `dirs` (any number of rays, walls
    /// only), each the mean of `samples` noisy ones, into `out`: as [`Scene::read_walls`].
    pub fn read_scan(
        &self,
        at: Vec2,
        dirs: &[Vec2],
        samples: usize,
        p: &SensorParams,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<f64>,
    ) {
        out.clear();
        let free = self.free_quadrants(at);
        if free == ALL_QUADRANTS {
            out.resize(dirs.len(), p.ir_range_m);
            return;
        }
        let k = samples.max(1);
        let origin = self.map.ray_origin(at);
        for &d in dirs {
            let truth = if free != 0 && free & quadrant_bit(d) != 0 {
                p.ir_range_m
            } else {
                self.map.ray_from(origin, at, d, p.ir_range_m)
            };
            let sum: f64 = (0..k).map(|_| noisy_distance(truth, p, rng)).sum();
            out.push(sum / k as f64);
        }
    }

    /// Whether robots at `a` and `b` hear each other: in range, with line of sight.
    #[inline]
    pub fn in_radio_reach(&self, a: Vec3, b: Vec3, range: f64) -> bool {
        let open = self.free_quadrants(a.xy()) == ALL_QUADRANTS;
        self.reaches(a, (open, self.map.ray_origin(a.xy())), b, Reach::new(range))
    }

    /// [`Scene::in_radio_reach`] for a listener at `a` whose openness and ray origin are
    /// known. Its free quadrants are not asked: the walk decides most links in a cell or
    /// two, and the test cost more than it saved (docs/performance.md).
    #[inline]
    fn reaches(&self, a: Vec3, (a_open, origin): (bool, RayOrigin), b: Vec3, reach: Reach) -> bool {
        reach.within((b - a).norm2()) && (a_open || self.map.sight_from(origin, a.xy(), b.xy()))
    }
}

/// `|d| <= range` on the squared length, with the answer of the square root: the
/// correctly rounded root of the rounded square of `range` is `range`, so a square at
/// most that is in range; one far above is out; only the rest takes the root.
#[derive(Clone, Copy, Debug)]
struct Reach {
    range: f64,
    square: f64,
    surely_out: f64,
}

impl Reach {
    fn new(range: f64) -> Self {
        let square = range * range;
        Reach {
            range,
            square,
            surely_out: square * (1.0 + 1e-9),
        }
    }

    #[inline]
    fn within(self, norm2: f64) -> bool {
        if norm2 <= self.square {
            true
        } else if norm2 > self.surely_out {
            false
        } else {
            norm2.sqrt() <= self.range
        }
    }
}

/// Where a ray from `a` along unit `d` first meets a disc of `radius` at `c`, if ahead.
fn ray_to_disc(a: Vec2, d: Vec2, c: Vec2, radius: f64) -> Option<f64> {
    let rel = c - a;
    let along = rel.dot(d);
    let off2 = rel.dot(rel) - along * along;
    let r2 = radius * radius;
    (along > 0.0 && off2 <= r2).then(|| (along - (r2 - off2).sqrt()).max(0.0))
}

/// Who hears whom: robots that move in a grid rebuilt each tick, attached
/// beacons in an index updated when one attaches or detaches, with their links.
pub struct Radio {
    range: f64,
    /// Robots heard that move (all but attached beacons), rebuilt each tick.
    flying: SpatialGrid,
    /// Attached beacons.
    beacons: StaticIndex,
    /// Per attached beacon: the attached beacons it hears (worked out once, when either attaches).
    links: Vec<Vec<u32>>,
    /// Beside each link: the offset to the beacon heard and their height difference.
    link_offsets: Vec<Vec<(Offset, f64)>>,
    near: Vec<usize>,
    added: Vec<usize>,
    heard: Vec<Heard>,
    /// Probability that a message is lost, per receiver and tick.
    loss: f64,
    /// The losses' own stream: a radio without loss draws nothing.
    loss_rng: ChaCha8Rng,
}

/// The random stream of the radio's packet losses (the trial's is stream 0).
const LOSS_STREAM: u64 = 2;

impl Radio {
    /// The radio of `n` robots on `map` with range `range` (m), losing each message
    /// with probability `loss` (drawn from the trial `seed`'s own loss stream).
    pub fn new(map: &World, n: usize, range: f64, loss: f64, seed: u64) -> Self {
        let (width, height) = map.lattice();
        let mut loss_rng = ChaCha8Rng::seed_from_u64(seed);
        loss_rng.set_stream(LOSS_STREAM);
        Radio {
            loss,
            loss_rng,
            range,
            flying: SpatialGrid::new(width, height),
            beacons: StaticIndex::new(width, height),
            links: vec![Vec::new(); n],
            link_offsets: vec![Vec::new(); n],
            near: Vec::new(),
            added: Vec::new(),
            heard: Vec::new(),
        }
    }

    /// Calls `f` with every moving robot within about `radius` of `p` (a block of cells).
    pub fn near_fliers(&self, p: Vec2, radius: f64, f: impl FnMut(usize)) {
        self.flying.for_each_within(p, radius, f);
    }

    /// Places this tick's moving robots: `(position, on the radio and not attached)`.
    pub fn place_flying(&mut self, robots: impl ExactSizeIterator<Item = (Vec2, bool)>) {
        self.flying.rebuild(robots);
    }

    /// Brings the beacon index and links up to date with who is `attached`.
    pub fn sync_beacons(
        &mut self,
        scene: &Scene,
        bodies: &[Body],
        p: &SensorParams,
        attached: impl Fn(usize) -> bool,
    ) {
        let mut added = std::mem::take(&mut self.added);
        added.clear();
        for i in 0..bodies.len() {
            let now = attached(i);
            if self.beacons.set(i, now) {
                if now {
                    added.push(i);
                } else {
                    self.unlink(i);
                }
            }
        }
        self.beacons.refresh(|i| bodies[i].pos.xy());
        for &i in &added {
            self.link(scene, bodies, i, &added, p);
        }
        self.added = added;
    }

    /// Links new beacon `i` with the beacons it hears; `added` (sorted) link themselves.
    fn link(
        &mut self,
        scene: &Scene,
        bodies: &[Body],
        i: usize,
        added: &[usize],
        p: &SensorParams,
    ) {
        let at = bodies[i].pos;
        let mut near = std::mem::take(&mut self.near);
        near.clear();
        self.beacons
            .for_each_within(at.xy(), self.range, |j| near.push(j));
        for &j in &near {
            if j != i && scene.in_radio_reach(at, bodies[j].pos, self.range) {
                self.add_link(i, j, bodies, p);
                if added.binary_search(&j).is_err() {
                    self.add_link(j, i, bodies, p);
                }
            }
        }
        self.near = near;
    }

    /// Beacon `i` hears beacon `j` from now on.
    fn add_link(&mut self, i: usize, j: usize, bodies: &[Body], p: &SensorParams) {
        let (at, other) = (bodies[i].pos, bodies[j].pos);
        self.links[i].push(j as u32);
        self.link_offsets[i].push((Offset::of(other.xy() - at.xy(), p), other.z - at.z));
    }

    fn unlink(&mut self, i: usize) {
        let mut links = std::mem::take(&mut self.links[i]);
        for &j in &links {
            let j = j as usize;
            if let Some(k) = self.links[j].iter().position(|&k| k as usize == i) {
                self.links[j].remove(k);
                self.link_offsets[j].remove(k);
            }
        }
        links.clear();
        self.links[i] = links;
        self.link_offsets[i].clear();
    }

    /// Listens for robot `i`: robots in radio range with line of sight, each with noisy
    /// relative position and last message ([`Radio::heard`] then holds them). An attached beacon hears the attached ones
    /// from its cached links.
    #[allow(clippy::too_many_arguments)]
    pub fn hear(
        &mut self,
        i: usize,
        attached: bool,
        scene: &Scene,
        bodies: &[Body],
        msgs: &[Message],
        p: &SensorParams,
        rng: &mut ChaCha8Rng,
    ) {
        self.heard.clear();
        self.near.clear();
        let at = bodies[i].pos;
        let near = &mut self.near;
        let block = self.flying.block(at.xy(), self.range);
        if attached {
            // Two attached beacons never move: their offset was worked out when they linked.
            for (&j, (offset, dz)) in self.links[i].iter().zip(&self.link_offsets[i]) {
                self.heard.push(Heard {
                    source: j,
                    rel: offset.noisy(p, rng),
                    dz: *dz,
                    msg: msgs[j as usize],
                });
            }
        } else {
            self.beacons.for_each_in(block, |j| near.push(j));
        }
        self.flying.for_each_in(block, |j| near.push(j));
        let open = scene.free_quadrants(at.xy()) == ALL_QUADRANTS;
        let listener = (open, scene.map.ray_origin(at.xy()));
        let reach = Reach::new(self.range);
        for &j in &self.near {
            if j == i || !scene.reaches(at, listener, bodies[j].pos, reach) {
                continue;
            }
            let other = bodies[j].pos;
            self.heard.push(Heard {
                source: j as u32,
                rel: noisy_relative(other.xy() - at.xy(), p, rng),
                dz: other.z - at.z,
                msg: msgs[j],
            });
        }
        if self.loss > 0.0 {
            self.drop_lost();
        }
    }

    /// Drops each message heard with the loss probability (out of the hot loop above:
    /// a perfect radio pays nothing for it).
    fn drop_lost(&mut self) {
        let (loss, rng) = (self.loss, &mut self.loss_rng);
        self.heard.retain(|_| rng.gen::<f64>() >= loss);
    }

    /// The attached beacons that attached beacon `i` hears.
    pub fn beacon_links(&self, i: usize) -> &[u32] {
        &self.links[i]
    }

    /// What the robot that listened last heard.
    pub fn heard(&self) -> &[Heard] {
        &self.heard
    }
}

#[cfg(test)]
mod tests {
    use super::Reach;
    use rand::{Rng, SeedableRng};

    #[test]
    fn reach_on_squares_answers_as_the_root_does() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let range: f64 = rng.gen_range(0.1..100.0);
            let reach = Reach::new(range);
            let square = range * range;
            assert_eq!(
                square.sqrt(),
                range,
                "the root of the rounded square of {range}"
            );
            // Squares about the boundary, ulp by ulp, and far from it.
            let mut near = square;
            for _ in 0..64 {
                near = near.next_down();
            }
            for _ in 0..128 {
                assert_eq!(
                    reach.within(near),
                    near.sqrt() <= range,
                    "{near:e} at {range}"
                );
                near = near.next_up();
            }
            let far = rng.gen_range(0.0..4.0 * square);
            assert_eq!(reach.within(far), far.sqrt() <= range);
        }
    }
}
