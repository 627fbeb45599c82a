//! How a beacon labels its four directions (Fig. 3), or the scanner's K, and keeps its lattice links,
//! from averaged readings of the beacons it hears.

use super::{BeaconMemory, BeaconParams};
use crate::control::{unit_dir, BeaconObs, Heard, Message};
use crate::geom::Vec2;

/// How a beacon labels one cardinal direction (Fig. 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Label {
    Empty,
    Obstacle,
    /// No link, but a beacon is heard near where a new one would go (an irregular lattice).
    Occupied,
    /// A beacon there, the link in that direction.
    Beacon(Link),
}

/// A lattice link: the neighbour's radio source and its message (this step's, or the
/// last one heard while a silent link is held).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Link {
    pub source: u32,
    pub msg: Message,
}

/// A link declared failed this step: silent for longer than the timeout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LostLink {
    /// The direction it was the link in.
    pub dir: usize,
    /// The last message heard from it.
    pub last: Link,
    /// Heard for `WATCH_AFTER_S` while this beacon hangs: its silence can mean a failure.
    pub established: bool,
}

/// Readings after which a neighbour's average stops growing its memory.
const TRACK_MAX_N: u16 = 50;
/// A link's silence can mean a failure once it has been heard this long while this
/// beacon hangs (s): longer than a neighbour's climb to its perch (about 2 s), so a
/// neighbour heard only as one of the two climbed, which may hang just out of range,
/// is never declared failed.
const WATCH_AFTER_S: f64 = 3.0;

/// Running averages of the relative positions of the beacons heard. Beacons do not
/// move, so averaging a neighbour's readings over time removes most of the range and
/// bearing noise; without it, labels near a threshold flip from step to step and the
/// hop-counts, phase and detach decisions flicker with them (DESIGN.md).
/// At most `cap` of them: twice the labelled directions (8 on the paper's lattice,
/// which has 4 near ones).
#[derive(Clone, Debug, Default)]
pub(super) struct NeighbourTrack {
    slots: Vec<(u32, Vec2, u16)>,
    spare: Vec<(u32, Vec2, u16)>,
    cap: usize,
    /// This step's beacons heard, in the order heard, as the labels read them
    /// (worked out once a step: each is looked at for every direction).
    seen: Vec<Seen>,
}

/// A beacon heard this step: its averaged relative position (its reading if it is
/// not tracked), that position's length, and how many readings the average holds.
#[derive(Clone, Copy, Debug)]
struct Seen {
    source: u32,
    rel: Vec2,
    len: f64,
    readings: u16,
    msg: Message,
}

impl NeighbourTrack {
    /// An empty track of at most `cap` beacons.
    pub(super) fn new(cap: usize) -> Self {
        NeighbourTrack {
            slots: Vec::with_capacity(cap),
            spare: Vec::with_capacity(cap),
            cap,
            seen: Vec::new(),
        }
    }

    /// Adds this step's readings of the beacons heard (the first `cap`); forgets those
    /// no longer heard; and lists every beacon heard as [`Seen`].
    fn update(&mut self, heard: &[Heard]) {
        std::mem::swap(&mut self.slots, &mut self.spare);
        self.slots.clear();
        self.seen.clear();
        for h in heard.iter().filter(|h| h.msg.beacon) {
            let (rel, readings) = if self.slots.len() == self.cap {
                (h.rel, 0) // beyond the cap: not tracked
            } else {
                let (mean, n) = match find(&self.spare, h.source) {
                    Some((mean, n)) => (
                        mean + (h.rel - mean) * (1.0 / f64::from(n + 1)),
                        (n + 1).min(TRACK_MAX_N),
                    ),
                    None => (h.rel, 1),
                };
                self.slots.push((h.source, mean, n));
                (mean, n)
            };
            self.seen.push(Seen {
                source: h.source,
                rel,
                len: rel.norm(),
                readings,
                msg: h.msg,
            });
        }
    }

    fn find(&self, source: u32) -> Option<(Vec2, u16)> {
        find(&self.slots, source)
    }
}

/// Whether `rel` (of length `len`) lies within the angle whose cosine is `cos_limit` of
/// direction `d` of `k` (a dot product: no atan2 per neighbour and direction).
fn within(rel: Vec2, len: f64, d: usize, k: usize, cos_limit: f64) -> bool {
    if len == 0.0 {
        return d == k / 2; // a zero vector's bearing is pi: South
    }
    rel.dot(unit_dir(d, k)) >= cos_limit * len
}

/// Labels the four directions (Fig. 3) and updates the lattice links: a direction's
/// link is kept while heard within `beacon.sector_keep_deg`, and held with its last message
/// while it is silent (not heard at all: a packet lost, or the robot failed) for less
/// than `silence_timeout_s`; then it is lost (at most one per step, returned), and
/// whether it was established says if its silence can mean a failure.
/// An empty direction takes the nearest beacon heard within `beacon.sector_half_width_deg`.
/// Without a link: obstacle or empty.
pub fn label_directions<const K: usize>(
    mem: &mut BeaconMemory<K>,
    obs: &BeaconObs<'_>,
    p: &BeaconParams,
) -> ([Label; K], Option<LostLink>) {
    let mut labels = [Label::Empty; K];
    let (strict, keep, sure) = (p.sector_half_width_cos, p.sector_keep_cos, p.link_sure_cos);
    mem.track.update(obs.heard);
    let track = std::mem::take(&mut mem.track);
    let beacons = &track.seen;
    let link = |h: &Seen| {
        Label::Beacon(Link {
            source: h.source,
            msg: h.msg,
        })
    };
    let mut lost = None;
    for (d, label) in labels.iter_mut().enumerate() {
        let source = mem.links[d];
        if let Some(h) = beacons
            .iter()
            .find(|h| h.source == source && within(h.rel, h.len, d, K, keep))
        {
            *label = link(h);
            mem.silent_s[d] = 0.0;
            mem.linked_s[d] += if obs.attached { obs.dt } else { 0.0 };
        } else if source != u32::MAX && !obs.heard.iter().any(|h| h.source == source) {
            mem.silent_s[d] += obs.dt;
            let last = Link {
                source,
                msg: mem.link_msgs[d],
            };
            if mem.silent_s[d] + 1e-9 < p.silence_timeout_s || lost.is_some() {
                *label = Label::Beacon(last);
            } else {
                let established = mem.linked_s[d] + 1e-9 >= WATCH_AFTER_S;
                lost = Some(LostLink {
                    dir: d,
                    last,
                    established,
                });
            }
        }
    }
    for d in 0..K {
        if !matches!(labels[d], Label::Empty) {
            continue;
        }
        let taken = |h: &Seen| {
            labels
                .iter()
                .any(|l| matches!(l, Label::Beacon(k) if k.source == h.source))
        };
        let settled = |h: &Seen| h.readings >= p.link_min_readings;
        let accepted = |h: &Seen| {
            within(h.rel, h.len, d, K, strict) && (settled(h) || within(h.rel, h.len, d, K, sure))
        };
        let nearest = beacons
            .iter()
            .filter(|h| !taken(h) && accepted(h))
            .min_by(|a, b| a.len.total_cmp(&b.len));
        if let Some(h) = nearest {
            labels[d] = link(h);
        }
    }
    for (d, label) in labels.iter_mut().enumerate() {
        let link = match *label {
            Label::Beacon(k) => (k.source, k.msg),
            _ => (u32::MAX, Message::default()),
        };
        if link.0 != mem.links[d] {
            mem.linked_s[d] = 0.0;
        }
        (mem.links[d], mem.link_msgs[d]) = link;
        if let Some((at, _)) = track.find(link.0) {
            mem.link_rel[d] = at;
        }
        if !matches!(label, Label::Beacon(_)) {
            mem.silent_s[d] = 0.0;
        }
        let spot = unit_dir(d, K) * p.interspace_m;
        if matches!(label, Label::Empty) && obs.scan[2 * d] < p.obstacle_m {
            *label = Label::Obstacle;
        } else if p.occupied_label
            && matches!(label, Label::Empty)
            && beacons
                .iter()
                .any(|h| (h.rel - spot).norm() < p.occupied_radius_m)
        {
            *label = Label::Occupied;
        }
    }
    mem.track = track;
    mem.scan_facts.update(obs.scan, p);
    offer_clearest(&mut labels, &mem.scan_facts.clearance, p);
    (labels, lost)
}

/// What a beacon's scan tells that the labels do not change: each direction's place
/// clearance ([`spot_clearance`]) and whether the beacon is in open space. A hanging
/// beacon's scan does not change (its walls do not move), so they are worked out again
/// only for a scan other than the one they hold (the parameters are the trial's, fixed).
#[derive(Clone, Debug)]
pub(super) struct ScanFacts<const K: usize> {
    scan: Vec<f64>,
    /// Whether `scan` has been read (no facts are known before the first step).
    known: bool,
    clearance: [f64; K],
    pub(super) open_space: bool,
}

impl<const K: usize> Default for ScanFacts<K> {
    fn default() -> Self {
        ScanFacts {
            scan: Vec::new(),
            known: false,
            clearance: [f64::INFINITY; K],
            open_space: false,
        }
    }
}

impl<const K: usize> ScanFacts<K> {
    /// The facts of `scan`, worked out unless they are known already.
    fn update(&mut self, scan: &[f64], p: &BeaconParams) {
        if self.known && self.scan.as_slice() == scan {
            return;
        }
        self.scan.clear();
        self.scan.extend_from_slice(scan);
        self.known = true;
        let place = |d: usize| unit_dir(d, K) * p.interspace_m;
        self.clearance = std::array::from_fn(|d| spot_clearance(scan, d, K, place(d), p));
        self.open_space = is_open_space(scan, K, p);
    }
}

/// Of the empty directions, keeps as places only those a body fits (clearance at least
/// `spot_clearance_m`) and, among places that exclude each other (closer than
/// `occupied_radius_m`: a beacon at one would occupy the other), the clearest, ties to
/// the first clockwise; the rest are labelled obstacle (not a place). At K = 4 neither
/// binds: no two cardinal places are within 4.2 m, and what the other rays meet lies at
/// least I_r sin 45 = 2.1 m from a place (docs/model.md, "Scanner beacons").
fn offer_clearest<const K: usize>(
    labels: &mut [Label; K],
    clearances: &[f64; K],
    p: &BeaconParams,
) {
    let place = |d: usize| unit_dir(d, K) * p.interspace_m;
    let clearance: [f64; K] = std::array::from_fn(|d| {
        if matches!(labels[d], Label::Empty) {
            clearances[d]
        } else {
            f64::NEG_INFINITY
        }
    });
    let fits = |d: usize| clearance[d] >= p.spot_clearance_m;
    let offered: [bool; K] = std::array::from_fn(|d| {
        fits(d)
            && (0..K).all(|e| {
                e == d
                    || !fits(e)
                    || (place(e) - place(d)).norm() >= p.occupied_radius_m
                    || clearance[e] < clearance[d]
                    || (clearance[e] == clearance[d] && e > d)
            })
    });
    for (label, offer) in labels.iter_mut().zip(offered) {
        if matches!(label, Label::Empty) && !offer {
            *label = Label::Obstacle;
        }
    }
}

/// How far the place `spot` (I_r along direction `d` of `k`) lies from the walls the
/// `2k` rays of `scan` met (infinite if none did), the ray along `d` aside: its own test
/// is the obstacle threshold.
/// With `path_clearance`, how far the segment from the beacon to the place lies from them:
/// a body flies that way to the place, and a new beacon's radio link back runs along it.
fn spot_clearance(scan: &[f64], d: usize, k: usize, spot: Vec2, p: &BeaconParams) -> f64 {
    let rays = 2 * k;
    let along = spot * (1.0 / spot.dot(spot).max(1e-12));
    let from = |wall: Vec2| {
        if p.path_clearance {
            (wall - spot * wall.dot(along).clamp(0.0, 1.0)).norm()
        } else {
            (wall - spot).norm()
        }
    };
    // With `path_between_rays`, a wall a ray met may reach half-way to the next ray on
    // either side at that range: the scan cannot tell where between two rays it ends.
    let half = std::f64::consts::PI / rays as f64;
    let (s, c) = half.sin_cos();
    scan.iter()
        .enumerate()
        .filter(|&(j, &r)| j != 2 * d && r + 1e-9 < p.scan_range_m)
        .map(|(j, &r)| {
            let ray = unit_dir(j, rays);
            let on = from(ray * r);
            if p.path_clearance && p.path_between_rays {
                on.min(from(ray.turned(s, c) * r))
                    .min(from(ray.turned(-s, c) * r))
            } else {
                on
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// Open space: some quadrant is free. Of the 2k rays of `scan` (directions at even
/// indices, bisectors at odd ones), the k/2 + 1 that span 90 degrees from some
/// direction: its directions at least the obstacle threshold, its bisectors at least
/// `diagonal_free_m`; and no two opposite directions meet walls (the paper's corridor).
/// At k = 4: two adjacent cardinals and the diagonal between. With `opposing_walls_test`
/// (`beacon.corridor_test = "opposing_walls"`, 3.3): open space unless two opposite
/// directions read walls closer than I_r.
pub fn is_open_space(scan: &[f64], k: usize, p: &BeaconParams) -> bool {
    if p.opposing_walls_test {
        // 3.3: "two opposing walls ... closer than 3.0 m" form a corridor beacon.
        let near = |j: usize| scan[2 * j] < p.interspace_m;
        return !(0..k / 2).any(|e| near(e) && near(e + k / 2));
    }
    let rays = 2 * k;
    // The paper's own corridor test (3.3): walls on two opposite sides. At k = 4 a free
    // quadrant leaves none (each opposite pair has one of its two directions).
    let opposite_walls =
        (0..k / 2).any(|e| scan[2 * e] < p.obstacle_m && scan[2 * (e + k / 2)] < p.obstacle_m);
    !opposite_walls
        && (0..k).any(|q| {
            (0..=k / 2).all(|i| {
                let j = (2 * q + i) % rays;
                let least = if j.is_multiple_of(2) {
                    p.obstacle_m
                } else {
                    p.diagonal_free_m
                };
                scan[j] >= least
            })
        })
}

fn find(slots: &[(u32, Vec2, u16)], source: u32) -> Option<(Vec2, u16)> {
    slots.iter().find(|s| s.0 == source).map(|s| (s.1, s.2))
}

#[cfg(test)]
mod path_tests {
    use super::*;

    #[test]
    fn the_papers_corridor_test_calls_a_junction_open_space_and_a_dead_end_a_corridor() {
        // N, NE, E, SE, S, SW, W, NW: a T junction (wall north, corridors east, south and
        // west, the corners' diagonals blocked) and a dead end open to the west.
        let t_junction = [1.5, 2.1, 3.5, 2.1, 3.5, 2.1, 3.5, 2.1];
        let dead_end = [1.5, 2.1, 1.5, 2.1, 1.5, 2.1, 3.5, 2.1];
        let rule3 = BeaconParams::default();
        let paper = BeaconParams {
            opposing_walls_test: true,
            ..BeaconParams::default()
        };
        assert!(
            !is_open_space(&t_junction, 4, &rule3),
            "rule 3: no free quadrant"
        );
        assert!(
            is_open_space(&t_junction, 4, &paper),
            "3.3: no two opposing walls"
        );
        assert!(!is_open_space(&dead_end, 4, &rule3));
        assert!(
            !is_open_space(&dead_end, 4, &paper),
            "north and south walls oppose"
        );
    }

    #[test]
    fn a_jamb_beside_the_way_blocks_the_place_only_with_path_clearance() {
        // K = 16, 32 rays: the ray 11.25 degrees east of North meets a wall 1.1 m out (a
        // door's jamb), 0.21 m from the way North to the place 3 m out, 1.9 m from the place.
        const K: usize = 16;
        let mut scan = [3.5; 2 * K];
        scan[1] = 1.1;
        let spot = unit_dir(0, K) * 3.0;
        let place_only = BeaconParams::default();
        let way = BeaconParams {
            path_clearance: true,
            ..BeaconParams::default()
        };
        let at_place = spot_clearance(&scan, 0, K, spot, &place_only);
        let on_way = spot_clearance(&scan, 0, K, spot, &way);
        assert!(at_place > 1.8, "{at_place}");
        assert!(
            (on_way - 1.1 * (11.25f64).to_radians().sin()).abs() < 1e-9,
            "{on_way}"
        );
        assert!(on_way < way.spot_clearance_m && at_place >= place_only.spot_clearance_m);
    }

    #[test]
    fn the_scan_facts_follow_a_changed_scan() {
        const K: usize = 4;
        let p = BeaconParams::default();
        let (corridor, room) = ([3.5, 3.5, 1.0, 3.5, 3.5, 3.5, 1.0, 3.5], [3.5; 2 * K]);
        let mut facts = ScanFacts::<K>::default();
        for scan in [&corridor, &corridor, &room, &corridor] {
            facts.update(scan, &p);
            let place = |d: usize| unit_dir(d, K) * p.interspace_m;
            for d in 0..K {
                assert_eq!(facts.clearance[d], spot_clearance(scan, d, K, place(d), &p));
            }
            assert_eq!(facts.open_space, is_open_space(scan, K, &p));
        }
        assert!(!is_open_space(&corridor, K, &p) && is_open_space(&room, K, &p));
    }

    #[test]
    fn a_jamb_that_ends_between_two_rays_blocks_the_way_only_with_path_between_rays() {
        // K = 16: the ray 22.5 degrees east of North meets a jamb 0.8 m out, 0.31 m from the
        // way North (a body fits); the ray at 11.25 degrees passes. The jamb may reach
        // half-way to it (16.9 degrees): 0.23 m from the way, less than a body radius.
        const K: usize = 16;
        let mut scan = [3.5; 2 * K];
        scan[2] = 0.8;
        let spot = unit_dir(0, K) * 3.0;
        let way = BeaconParams {
            path_clearance: true,
            ..BeaconParams::default()
        };
        let between = BeaconParams {
            path_between_rays: true,
            ..way.clone()
        };
        let hits = spot_clearance(&scan, 0, K, spot, &way);
        let halves = spot_clearance(&scan, 0, K, spot, &between);
        assert!(
            (hits - 0.8 * 22.5f64.to_radians().sin()).abs() < 1e-9,
            "{hits}"
        );
        assert!(
            (halves - 0.8 * 16.875f64.to_radians().sin()).abs() < 1e-9,
            "{halves}"
        );
        assert!(hits >= way.spot_clearance_m && halves < between.spot_clearance_m);
        // Without path_fits the switch does nothing: the place alone is tested.
        let place_only = BeaconParams {
            path_between_rays: true,
            ..BeaconParams::default()
        };
        assert_eq!(
            spot_clearance(&scan, 0, K, spot, &place_only),
            spot_clearance(&scan, 0, K, spot, &BeaconParams::default())
        );
    }
}
