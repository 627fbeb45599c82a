//! Floor plans as occupancy rasters: rays, line of sight, contacts, coverage and
//! whole trials on walls at any angle, and the plan's checks at the JSON boundary.

use beaconswarm_core::api;
use beaconswarm_core::geom::Vec2;
use beaconswarm_core::metrics::Coverage;
use beaconswarm_core::sensing::ray_dirs;
use beaconswarm_core::trial::{run_trial, TrialConfig};
use beaconswarm_core::world::{self, GridMap, Kind, Level, Raster, SizeParams, World, CELL_M};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A raster of `w` x `h` m at `res`, floor where `free(x, y)` holds at a pixel's centre.
fn raster(res: f64, w: f64, h: f64, free: impl Fn(f64, f64) -> bool, base: Vec2) -> Raster {
    let (cols, rows) = ((w / res).round() as usize, (h / res).round() as usize);
    let pixels: Vec<bool> = (0..rows * cols)
        .map(|i| {
            free(
                ((i % cols) as f64 + 0.5) * res,
                ((i / cols) as f64 + 0.5) * res,
            )
        })
        .collect();
    let mut plan = Raster::from_free(res, cols, rows, &pixels).unwrap();
    plan.place_base(base).unwrap();
    plan
}

/// A grid map drawn into a raster at `res` (each 3 m cell becomes 3 / res pixels a side).
fn rasterised(map: &GridMap, res: f64) -> Raster {
    let (w, h) = (map.width() as f64 * CELL_M, map.height() as f64 * CELL_M);
    let base = World::Grid(map.clone()).base_point();
    raster(res, w, h, |x, y| !map.is_wall_at(x, y), base)
}

/// A corridor `width` m wide and `length` m long from `start`, at `bearing` degrees
/// clockwise from north; its unit axis and the unit normal to its walls.
struct Corridor {
    start: Vec2,
    axis: Vec2,
    normal: Vec2,
    width: f64,
    length: f64,
}

impl Corridor {
    fn new(start: Vec2, bearing: f64, width: f64, length: f64) -> Self {
        let axis = Vec2::from_bearing(bearing.to_radians());
        Corridor {
            start,
            axis,
            normal: Vec2::new(-axis.y, axis.x),
            width,
            length,
        }
    }

    fn contains(&self, p: Vec2) -> bool {
        let rel = p - self.start;
        let along = rel.dot(self.axis);
        (0.0..=self.length).contains(&along) && rel.dot(self.normal).abs() <= self.width / 2.0
    }

    fn at(&self, along: f64) -> Vec2 {
        self.start + self.axis * along
    }
}

/// An L of two 2.4 m corridors turned by `turn` degrees: east 24 m, then south 18 m.
fn oblique_l(turn: f64, res: f64) -> (Raster, [Corridor; 2]) {
    let start = Vec2::new(6.0, 6.0);
    let first = Corridor::new(start, 90.0 + turn, 2.4, 24.0);
    let second = Corridor::new(first.at(22.8), 180.0 + turn, 2.4, 18.0);
    let base = first.at(1.5);
    let plan = raster(
        res,
        48.0,
        48.0,
        |x, y| first.contains(Vec2::new(x, y)) || second.contains(Vec2::new(x, y)),
        base,
    );
    (plan, [first, second])
}

#[test]
fn a_grid_and_its_raster_read_the_same_rays_and_sight_lines() {
    let map = world::generate(Kind::Mixed, Level::Medium, &SizeParams::default(), 3).unwrap();
    let plan = rasterised(&map, 0.05);
    let (grid, fine) = (World::Grid(map.clone()), World::Raster(plan));
    let free = map.free_cells();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..300 {
        let (c, r) = free[rng.gen_range(0..free.len())];
        let (x, y) = GridMap::cell_centre(c, r);
        let p = Vec2::new(x + rng.gen_range(-1.4..1.4), y + rng.gen_range(-1.4..1.4));
        for d in ray_dirs() {
            let (a, b) = (grid.ray(p, d, 10.0), fine.ray(p, d, 10.0));
            assert!(
                (a - b).abs() < 1e-9,
                "at {p:?} along {d:?}: {a} against {b}"
            );
        }
        let q = Vec2::new(
            p.x + rng.gen_range(-6.0..6.0),
            p.y + rng.gen_range(-6.0..6.0),
        );
        assert_eq!(
            grid.line_of_sight(p, q),
            fine.line_of_sight(p, q),
            "{p:?} to {q:?}"
        );
    }
}

#[test]
fn a_corridor_at_thirty_degrees_reads_the_distances_to_its_walls() {
    let res = 0.05;
    let (plan, [corridor, _]) = oblique_l(30.0, res);
    let world = World::Raster(plan);
    let mut checked = 0;
    for along in [3.0, 7.5, 12.25] {
        for offset in [-0.6, 0.0, 0.45] {
            let p = corridor.at(along) + corridor.normal * offset;
            for d in ray_dirs() {
                let (across, ahead) = (d.dot(corridor.normal), d.dot(corridor.axis));
                let side = (corridor.width / 2.0 - offset * across.signum()) / across.abs();
                // the corridor's west end is a wall too; its east end opens into the L
                let end = if ahead < 0.0 {
                    along / -ahead
                } else {
                    f64::INFINITY
                };
                let want = side.min(end);
                if want > 10.0 {
                    continue; // nearly along the corridor
                }
                let got = world.ray(p, d, 30.0);
                // A wall drawn in pixels: its edge lies within a pixel's diagonal.
                let facing = if side < end { across } else { ahead };
                let slack = res * std::f64::consts::SQRT_2 / facing.abs();
                assert!(
                    (got - want).abs() <= slack,
                    "at {along} m, {offset} m off the axis, along {d:?}: {got} m, want {want} m"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 50, "{checked} rays checked");
}

#[test]
fn coverage_counts_the_free_area_of_a_plan_only() {
    // A 6 m x 4.5 m room from (1.5, 1.5) in a 9 m x 9 m plan: 6 x 4.5 / 0.25 = 108 squares
    // of floor, in 3 x 2 cells of the lattice (all 9 cells of the plan are partly wall).
    let room = |x: f64, y: f64| (1.5..7.5).contains(&x) && (1.5..6.0).contains(&y);
    let plan = raster(0.05, 9.0, 9.0, room, Vec2::new(4.5, 3.75));
    let world = World::Raster(plan);
    let mut cov = Coverage::new(&world, 0.5);
    assert_eq!(cov.shape().3, 108);
    cov.see_disc(&world, Vec2::new(2.0, 2.0), 2.0);
    assert!(cov.fraction() > 0.0 && cov.fraction() < 1.0);
    assert!(cov.cell_fraction() < 1.0);
    cov.see_disc(&world, Vec2::new(4.5, 3.75), 20.0);
    assert_eq!(cov.fraction(), 1.0, "one camera sees the whole room");
    assert!(cov.complete() && cov.cells_complete());
}

/// A hall of `w` x `h` m turned by `turn` degrees about its centre, in a plan twice its size.
fn turned_hall(w: f64, h: f64, turn: f64, res: f64) -> Raster {
    let side = 1.5 * w.max(h);
    let centre = Vec2::new(side / 2.0, side / 2.0);
    let (sin, cos) = turn.to_radians().sin_cos();
    let inside = |x: f64, y: f64| {
        let rel = Vec2::new(x, y) - centre;
        let (u, v) = (rel.x * cos + rel.y * sin, -rel.x * sin + rel.y * cos);
        u.abs() <= w / 2.0 && v.abs() <= h / 2.0
    };
    raster(res, side, side, inside, centre)
}

#[test]
fn robots_search_a_turned_hall_and_never_enter_its_walls() {
    for seed in [1, 2] {
        let mut cfg = TrialConfig::paper(turned_hall(15.0, 12.0, 30.0, 0.05), 12, seed);
        cfg.time_cap_s = 900.0;
        let r = run_trial(cfg);
        assert_eq!(r.wall_violations, 0, "seed {seed}");
        assert!(
            r.beacons.len() >= 6,
            "seed {seed}: {} beacons",
            r.beacons.len()
        );
        assert!(r.coverage > 0.6, "seed {seed}: coverage {}", r.coverage);
        for b in &r.beacons {
            let clear = World::Raster(turned_hall(15.0, 12.0, 30.0, 0.05))
                .as_raster()
                .unwrap()
                .nearest_wall(Vec2::new(b.x, b.y), 0.25 - 1e-6);
            assert!(
                clear.is_none(),
                "seed {seed}: beacon {} overlaps a wall",
                b.id
            );
        }
    }
}

#[test]
fn the_paper_rules_stop_at_an_oblique_corridor_narrower_than_the_lattice() {
    // At 30 degrees every cardinal ray of the base meets a wall within 3 m: the base
    // sees no empty direction, so no robot is called (the paper's first limitation).
    let (plan, _) = oblique_l(30.0, 0.05);
    let mut cfg = TrialConfig::paper(plan, 8, 1);
    cfg.time_cap_s = 300.0;
    let r = run_trial(cfg);
    assert_eq!(r.beacons.len(), 1, "the base alone");
    assert_eq!(r.flight_time_s, 0.0);
}

/// A trial config's JSON with `map` as given.
fn config_json(map: serde_json::Value, extra: serde_json::Value) -> String {
    let mut c = serde_json::json!({"map": map, "robots": 4, "time_cap_s": 60.0});
    for (k, v) in extra.as_object().unwrap() {
        c[k] = v.clone();
    }
    c.to_string()
}

/// A plan object: a 3 m x 3 m room in a wall a pixel thick, 0.1 m pixels, its south-west
/// corner at (-1.5, 10) m of the map's frame; `base` in that frame.
fn room_plan(base: [f64; 2]) -> serde_json::Value {
    let plan = raster(
        0.1,
        3.0,
        3.0,
        |x, y| (0.1..2.9).contains(&x) && (0.1..2.9).contains(&y),
        Vec2::new(1.5, 1.5),
    );
    serde_json::json!({"resolution_m": 0.1, "width": 30, "height": 30,
                       "runs": plan.runs(), "base": base, "origin": [-1.5, 10.0]})
}

#[test]
fn a_plan_in_a_config_runs_and_its_mistakes_are_named() {
    let ok = api::run_trial(&config_json(room_plan([-0.5, 11.0]), serde_json::json!({})));
    let r: serde_json::Value = serde_json::from_str(&ok.unwrap()).unwrap();
    assert_eq!(r["wall_violations"], 0);
    let base = &r["beacons"][0];
    assert!(
        (base["x"].as_f64().unwrap() - 1.0).abs() < 1e-9,
        "x east of the west edge"
    );
    assert!(
        (base["y"].as_f64().unwrap() - 2.0).abs() < 1e-9,
        "y south of the north edge"
    );
    let err = |map: serde_json::Value, extra: serde_json::Value| {
        api::check_trial(&config_json(map, extra)).unwrap_err()
    };
    let e = err(room_plan([-1.45, 11.0]), serde_json::json!({}));
    assert!(
        e.contains("map.base: (-1.45, 11.00) m is inside a wall"),
        "{e}"
    );
    let e = err(room_plan([-1.3, 11.0]), serde_json::json!({}));
    assert!(e.contains("does not fit"), "{e}");
    let e = err(room_plan([1.5, 1.5]), serde_json::json!({}));
    assert!(e.contains("outside the plan"), "{e}");
    let mut bad = room_plan([0.0, 11.5]);
    bad["runs"] = serde_json::json!([10, 10]);
    assert!(err(bad, serde_json::json!({})).contains("map.runs"));
    let mut bad = room_plan([0.0, 11.5]);
    bad.as_object_mut().unwrap().remove("resolution_m");
    assert!(err(bad, serde_json::json!({})).contains("resolution_m"));
    let limits = serde_json::json!({"limits": {"raster_cells": 100}});
    let e = err(room_plan([0.0, 11.5]), limits);
    assert!(e.contains("limits.raster_cells"), "{e}");
    let e = api::audit_trial(&config_json(room_plan([0.0, 11.5]), serde_json::json!({})));
    assert!(e.unwrap_err().contains("3 m cells"));
}
