//! The point-mass engine: semi-implicit Euler, quadratic drag, cylinder bodies,
//! impulse contacts with walls and between robots, each contact counted once.

use super::{Body, BodyParams, Engine, Motion, StepReport};
use crate::geom::{Vec2, Vec3};
use crate::spatial::{SpatialGrid, StaticIndex};
use crate::world::{cell_of, GridMap, Raster, World, CELL_M};

/// Extra reach of the contact search beyond touching distance (m). The grid of free
/// bodies is rebuilt only once one has moved half of this since the last build.
const CONTACT_MARGIN_M: f64 = 0.5;

/// A free body with no other body within 2r + the margin + this across (at the grid's
/// last build) or within `ALONE_DZ_M` in height is alone: until the grid's next build
/// each free body stays within half the margin of where it was built, so the two stay
/// more than 2r plus this (a contact's push is a few centimetres) apart, and its
/// contact search is skipped. The search would find nothing: the same result, for less.
const ALONE_PUSH_M: f64 = 0.5;

/// Height differences at least the body height plus this are no contact while neither
/// body climbs more than `ALONE_CLIMB_M` (contacts move bodies across, not up).
const ALONE_DZ_M: f64 = 2.0 * ALONE_CLIMB_M;

/// The climb of a free body after which who is alone is worked out again (m).
const ALONE_CLIMB_M: f64 = 0.25;

/// Pushes out of a raster's walls per body and step at most (a concave corner takes two).
const MAX_PIXEL_PUSHES: usize = 3;

/// The point-mass engine and its contact memory.
pub struct PointMass {
    params: BodyParams,
    /// Constants of `params`, worked out once: 1/m (1/kg), the drag k, the weight (N).
    inv_mass: f64,
    drag_k: f64,
    weight_n: f64,
    /// Free bodies, by where they were at the last build.
    grid: SpatialGrid,
    built_at: Vec<Vec2>,
    /// Fixed bodies, updated only when one is fixed or freed.
    fixed: StaticIndex,
    near: Vec<u32>,
    wall_contact: Vec<bool>,
    /// This step, a body touched a wall or another body: only such a body can end the
    /// step with its centre in a wall (one that touched nothing is in a free cell).
    moved_by_contact: Vec<bool>,
    pairs_now: Vec<(u32, u32)>,
    pairs_before: Vec<(u32, u32)>,
    /// This step's free bodies, in index order (motion changes only between steps):
    /// the loops below visit them, not the beacons and robots on the ground.
    free: Vec<u32>,
    /// The free bodies at the grid's last build.
    built_free: Vec<u32>,
    /// Per body: a free body with no other near (`ALONE_PUSH_M`; worked out at each
    /// build of the grid, each change of the fixed set and each climb).
    alone: Vec<bool>,
    /// Each body's height when `alone` was worked out.
    alone_z: Vec<f64>,
}

impl PointMass {
    /// An engine for a building of `width` x `height` lattice cells.
    pub fn new(params: BodyParams, width: usize, height: usize) -> Self {
        PointMass {
            inv_mass: 1.0 / params.mass_kg,
            drag_k: params.drag_k(),
            weight_n: params.mass_kg * params.gravity,
            params,
            grid: SpatialGrid::new(width, height),
            built_at: Vec::new(),
            fixed: StaticIndex::new(width, height),
            near: Vec::new(),
            wall_contact: Vec::new(),
            moved_by_contact: Vec::new(),
            pairs_now: Vec::new(),
            pairs_before: Vec::new(),
            free: Vec::new(),
            built_free: Vec::new(),
            alone: Vec::new(),
            alone_z: Vec::new(),
        }
    }

    fn integrate(&self, b: &mut Body, force: Vec3, dt: f64) {
        let p = &self.params;
        let speed = b.vel.norm();
        let drag = b.vel * (-self.drag_k * speed);
        let gravity = Vec3::new(0.0, 0.0, -self.weight_n);
        let acc = (force + drag + gravity) * self.inv_mass;
        b.vel += acc * dt;
        b.pos += b.vel * dt;
        let (floor, top) = (p.height_m / 2.0, p.ceiling_m - p.height_m / 2.0);
        if b.pos.z < floor {
            b.pos.z = floor;
            b.vel.z = b.vel.z.max(0.0);
        } else if b.pos.z > top {
            b.pos.z = top;
            b.vel.z = b.vel.z.min(0.0);
        }
    }

    /// Pushes a body out of the walls it overlaps; true if it touched one.
    #[inline]
    fn resolve_walls(&self, map: &World, b: &mut Body) -> bool {
        match map {
            World::Grid(grid) => self.resolve_cells(grid, b),
            World::Raster(raster) => self.resolve_pixels(raster, b),
        }
    }

    /// Pushes a body out of the nearest wall point of a raster, again while one is in
    /// reach (a corner pushes twice); true if it touched one.
    fn resolve_pixels(&self, raster: &Raster, b: &mut Body) -> bool {
        let r = self.params.radius_m;
        let mut touched = false;
        for _ in 0..MAX_PIXEL_PUSHES {
            let Some((dist, q)) = raster.nearest_wall(b.pos.xy(), r) else {
                break;
            };
            touched = true;
            if dist <= 1e-9 {
                break; // the centre is on a wall: wall_violations counts it
            }
            let n = (b.pos.xy() - q) * (1.0 / dist);
            self.push_out(b, n, r - dist);
        }
        touched
    }

    /// Moves a body `depth` along unit normal `n` and reflects its velocity into it.
    #[inline]
    fn push_out(&self, b: &mut Body, n: Vec2, depth: f64) {
        b.pos.x += n.x * depth;
        b.pos.y += n.y * depth;
        let vn = b.vel.x * n.x + b.vel.y * n.y;
        if vn < 0.0 {
            let k = (1.0 + self.params.restitution) * vn;
            b.vel.x -= k * n.x;
            b.vel.y -= k * n.y;
        }
    }

    /// Pushes a body out of the wall cells of a grid it overlaps; true if it touched one.
    fn resolve_cells(&self, map: &GridMap, b: &mut Body) -> bool {
        let r = self.params.radius_m;
        let (cx, cy) = (cell_of(b.pos.x), cell_of(b.pos.y));
        let (fx, fy) = (b.pos.x - cx as f64 * CELL_M, b.pos.y - cy as f64 * CELL_M);
        let inside = fx >= r && fx <= CELL_M - r && fy >= r && fy <= CELL_M - r;
        if inside && map.is_free(cx, cy) {
            return false; // wholly inside one free cell: no wall within reach
        }
        let mut touched = false;
        let (c0, c1) = (cell_of(b.pos.x - r), cell_of(b.pos.x + r));
        let (r0, r1) = (cell_of(b.pos.y - r), cell_of(b.pos.y + r));
        for row in r0..=r1 {
            for col in c0..=c1 {
                if map.is_free(col, row) {
                    continue;
                }
                let (x0, y0) = (col as f64 * CELL_M, row as f64 * CELL_M);
                let q = Vec2::new(
                    b.pos.x.clamp(x0, x0 + CELL_M),
                    b.pos.y.clamp(y0, y0 + CELL_M),
                );
                let d = b.pos.xy() - q;
                let dist = d.norm();
                if dist >= r {
                    continue;
                }
                touched = true;
                if dist > 1e-9 {
                    self.push_out(b, d * (1.0 / dist), r - dist);
                }
            }
        }
        touched
    }

    /// Rebuilds the free bodies' grid if the free set changed or one of them moved
    /// more than half the margin since the last build: then no contact is missed.
    fn refresh_grid(&mut self, bodies: &[Body]) -> bool {
        let half = CONTACT_MARGIN_M / 2.0;
        let stale = self.built_at.len() != bodies.len()
            || self.built_free != self.free
            || self.free.iter().any(|&i| {
                let i = i as usize;
                (bodies[i].pos.xy() - self.built_at[i]).norm() > half
            });
        if !stale {
            return false;
        }
        self.built_at.clear();
        self.built_at.extend(bodies.iter().map(|b| b.pos.xy()));
        self.built_free.clone_from(&self.free);
        self.grid.rebuild(
            self.built_at
                .iter()
                .zip(bodies)
                .map(|(&p, b)| (p, b.motion == Motion::Free)),
        );
        true
    }

    /// How far across another body must be for a free body to be alone (m).
    fn alone_m(&self) -> f64 {
        2.0 * self.params.radius_m + CONTACT_MARGIN_M + ALONE_PUSH_M
    }

    /// Marks each free body alone or not (`alone_m`, `ALONE_DZ_M`), from the grid's
    /// built positions, the fixed bodies' places and everyone's height now.
    fn find_alone(&mut self, bodies: &[Body]) {
        self.alone.clear();
        self.alone.resize(bodies.len(), false);
        self.alone_z.clear();
        self.alone_z.extend(bodies.iter().map(|b| b.pos.z));
        let reach = self.alone_m();
        let limit2 = reach * reach;
        let tall = self.params.height_m + ALONE_DZ_M;
        for &i in &self.free {
            let i = i as usize;
            let (at, z) = (self.built_at[i], bodies[i].pos.z);
            let mut alone = true;
            let mut check = |q: Vec2, qz: f64| {
                let d = q - at;
                alone &= d.x * d.x + d.y * d.y >= limit2 || (qz - z).abs() >= tall;
            };
            self.fixed
                .for_each_within(at, reach, |j| check(bodies[j].pos.xy(), bodies[j].pos.z));
            let built = &self.built_at;
            self.grid.for_each_within(at, reach, |j| {
                if j != i {
                    check(built[j], bodies[j].pos.z);
                }
            });
            self.alone[i] = alone;
        }
    }

    /// Whether a free body climbed or sank more than `ALONE_CLIMB_M` since `alone` was
    /// worked out.
    fn climbed(&self, bodies: &[Body]) -> bool {
        self.free.iter().any(|&i| {
            let i = i as usize;
            (bodies[i].pos.z - self.alone_z[i]).abs() > ALONE_CLIMB_M
        })
    }
}

/// Separates two overlapping bodies and exchanges momentum along the normal.
fn resolve_pair(p: &BodyParams, a: &mut Body, b: &mut Body) -> bool {
    if (a.pos.z - b.pos.z).abs() >= p.height_m {
        return false;
    }
    let d = a.pos.xy() - b.pos.xy();
    let dist = d.norm();
    let min = 2.0 * p.radius_m;
    if dist >= min {
        return false;
    }
    let n = if dist > 1e-9 {
        d * (1.0 / dist)
    } else {
        Vec2::new(1.0, 0.0)
    };
    let inv = |m: Motion| {
        if m == Motion::Free {
            1.0 / p.mass_kg
        } else {
            0.0
        }
    };
    let (inv_a, inv_b) = (inv(a.motion), inv(b.motion));
    let total = inv_a + inv_b;
    if total == 0.0 {
        return true;
    }
    let overlap = min - dist;
    let (wa, wb) = (inv_a / total, inv_b / total);
    a.pos.x += n.x * overlap * wa;
    a.pos.y += n.y * overlap * wa;
    b.pos.x -= n.x * overlap * wb;
    b.pos.y -= n.y * overlap * wb;
    let rel = (a.vel.x - b.vel.x) * n.x + (a.vel.y - b.vel.y) * n.y;
    if rel < 0.0 {
        let impulse = -(1.0 + p.restitution) * rel / total;
        a.vel.x += impulse * inv_a * n.x;
        a.vel.y += impulse * inv_a * n.y;
        b.vel.x -= impulse * inv_b * n.x;
        b.vel.y -= impulse * inv_b * n.y;
    }
    true
}

impl Engine for PointMass {
    fn step(&mut self, map: &World, bodies: &mut [Body], forces: &[Vec3], dt: f64) -> StepReport {
        let mut report = StepReport::default();
        self.wall_contact.resize(bodies.len(), false);
        self.moved_by_contact.clear();
        self.moved_by_contact.resize(bodies.len(), false);
        self.free.clear();
        let mut fixed_changed = false;
        for (i, b) in bodies.iter().enumerate() {
            match b.motion {
                Motion::Free => self.free.push(i as u32),
                _ => self.wall_contact[i] = false,
            }
            fixed_changed |= self.fixed.set(i, b.motion == Motion::Fixed);
        }
        let free = std::mem::take(&mut self.free);
        // Integration first, in a loop of its own: each body's chain (sqrt, drag,
        // velocity, position) is independent, so the CPU overlaps them.
        for &i in &free {
            let i = i as usize;
            self.integrate(&mut bodies[i], forces[i], dt);
        }
        for &i in &free {
            let i = i as usize;
            let touching = self.resolve_walls(map, &mut bodies[i]);
            if touching && !self.wall_contact[i] {
                report.collisions += 1;
            }
            self.wall_contact[i] = touching;
            self.moved_by_contact[i] = touching;
        }
        self.pairs_now.clear();
        self.fixed.refresh(|i| bodies[i].pos.xy());
        self.free = free;
        if self.refresh_grid(bodies) || fixed_changed || self.climbed(bodies) {
            self.find_alone(bodies);
        }
        // Contacts are at 2r; the margin covers moves since the grid's build.
        let reach = 2.0 * self.params.radius_m + CONTACT_MARGIN_M;
        let mut near = std::mem::take(&mut self.near);
        for &i in &self.free {
            let i = i as usize;
            if self.alone[i] {
                continue;
            }
            let at = bodies[i].pos.xy();
            near.clear();
            self.fixed
                .for_each_within(at, reach, |j| near.push(j as u32));
            self.grid.for_each_within(at, reach, |j| {
                if j > i {
                    near.push(j as u32);
                }
            });
            for &j in &near {
                let j = j as usize;
                let (a, b) = if i < j {
                    let (lo, hi) = bodies.split_at_mut(j);
                    (&mut lo[i], &mut hi[0])
                } else {
                    let (lo, hi) = bodies.split_at_mut(i);
                    (&mut hi[0], &mut lo[j])
                };
                if resolve_pair(&self.params, a, b) {
                    self.pairs_now.push((i.min(j) as u32, i.max(j) as u32));
                    self.moved_by_contact[i] = true;
                    self.moved_by_contact[j] = true;
                }
            }
        }
        self.near = near;
        self.pairs_now.sort_unstable();
        self.pairs_now.dedup();
        for pair in &self.pairs_now {
            if self.pairs_before.binary_search(pair).is_err() {
                report.collisions += 2;
            }
        }
        std::mem::swap(&mut self.pairs_now, &mut self.pairs_before);
        // A body that touched no wall ended its wall search clear of every wall, and
        // nothing moved it since: only the others are looked up (the same count).
        for &i in &self.free {
            let b = &bodies[i as usize];
            if self.moved_by_contact[i as usize] && map.is_wall_at(b.pos.x, b.pos.y) {
                report.wall_violations += 1;
            }
        }
        report
    }
}
