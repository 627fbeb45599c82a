//! How a beacon labels its four directions (Fig. 3) and keeps its lattice links,
//! from averaged readings of the beacons it hears.

use super::{BeaconMemory, BeaconParams};
use crate::control::{dir_vec, BeaconObs, Dir, Heard, Message};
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

/// The most beacons whose positions a beacon averages (a lattice has 4 near ones).
const TRACKED: usize = 8;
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
#[derive(Clone, Copy, Debug)]
pub(super) struct NeighbourTrack {
    slots: [(u32, Vec2, u16); TRACKED],
    len: usize,
}

impl Default for NeighbourTrack {
    fn default() -> Self {
        NeighbourTrack {
            slots: [(u32::MAX, Vec2::default(), 0); TRACKED],
            len: 0,
        }
    }
}

impl NeighbourTrack {
    /// Adds this step's readings of the beacons heard; forgets those no longer heard.
    fn update(&mut self, heard: &[Heard]) {
        let old = *self;
        self.len = 0;
        for h in heard.iter().filter(|h| h.msg.beacon) {
            if self.len == TRACKED {
                break;
            }
            let (mean, n) = match old.find(h.source) {
                Some((mean, n)) => (
                    mean + (h.rel - mean) * (1.0 / f64::from(n + 1)),
                    (n + 1).min(TRACK_MAX_N),
                ),
                None => (h.rel, 1),
            };
            self.slots[self.len] = (h.source, mean, n);
            self.len += 1;
        }
    }

    fn find(&self, source: u32) -> Option<(Vec2, u16)> {
        self.slots[..self.len]
            .iter()
            .find(|s| s.0 == source)
            .map(|s| (s.1, s.2))
    }

    /// How many readings of `h` the average holds (0 if it is not tracked).
    fn readings(&self, h: &Heard) -> u16 {
        self.find(h.source).map_or(0, |(_, n)| n)
    }

    /// The averaged relative position of `h` (its reading if it is not tracked).
    fn rel(&self, h: &Heard) -> Vec2 {
        self.find(h.source).map_or(h.rel, |(mean, _)| mean)
    }
}

/// Whether `h` is heard within the angle whose cosine is `cos_limit` of cardinal
/// direction `d` (a dot product: no atan2 per neighbour and direction).
fn within(rel: Vec2, d: usize, cos_limit: f64) -> bool {
    let len = rel.norm();
    if len == 0.0 {
        return d == 2; // a zero vector's bearing is pi: South
    }
    rel.dot(dir_vec(d as Dir)) >= cos_limit * len
}

/// Labels the four directions (Fig. 3) and updates the lattice links: a direction's
/// link is kept while heard within `sector_keep_deg`, and held with its last message
/// while it is silent (not heard at all: a packet lost, or the robot failed) for less
/// than `silence_timeout_s`; then it is lost (at most one per step, returned), and
/// whether it was established says if its silence can mean a failure.
/// An empty direction takes the nearest beacon heard within `sector_half_width_deg`.
/// Without a link: obstacle or empty.
pub fn label_directions(
    mem: &mut BeaconMemory,
    obs: &BeaconObs<'_>,
    p: &BeaconParams,
) -> ([Label; 4], Option<LostLink>) {
    let mut labels = [Label::Empty; 4];
    let (strict, keep, sure) = (
        p.sector_half_width_deg.to_radians().cos(),
        p.sector_keep_deg.to_radians().cos(),
        p.link_sure_deg.to_radians().cos(),
    );
    mem.track.update(obs.heard);
    let track = mem.track;
    let rel = |h: &Heard| track.rel(h);
    let beacons = || obs.heard.iter().filter(|h| h.msg.beacon);
    let link = |h: &Heard| {
        Label::Beacon(Link {
            source: h.source,
            msg: h.msg,
        })
    };
    let mut lost = None;
    for (d, label) in labels.iter_mut().enumerate() {
        let source = mem.links[d];
        if let Some(h) = beacons().find(|h| h.source == source && within(rel(h), d, keep)) {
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
    for d in 0..4 {
        if labels[d] != Label::Empty {
            continue;
        }
        let taken = |h: &Heard| {
            labels
                .iter()
                .any(|l| matches!(l, Label::Beacon(k) if k.source == h.source))
        };
        let settled = |h: &Heard| track.readings(h) >= p.link_min_readings;
        let accepted =
            |h: &Heard| within(rel(h), d, strict) && (settled(h) || within(rel(h), d, sure));
        let nearest = beacons()
            .filter(|h| !taken(h) && accepted(h))
            .min_by(|a, b| rel(a).norm().total_cmp(&rel(b).norm()));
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
        if !matches!(label, Label::Beacon(_)) {
            mem.silent_s[d] = 0.0;
        }
        let spot = dir_vec(d as Dir) * p.interspace_m;
        if *label == Label::Empty && obs.dist[2 * d] < p.obstacle_m {
            *label = Label::Obstacle;
        } else if *label == Label::Empty
            && beacons().any(|h| (rel(h) - spot).norm() < p.occupied_radius_m)
        {
            *label = Label::Occupied;
        }
    }
    (labels, lost)
}

/// Open space: some quadrant is free (two adjacent cardinals and the diagonal between).
pub fn is_open_space(dist: &[f64; 8], p: &BeaconParams) -> bool {
    (0..4).any(|q| {
        let (a, diag, b) = (2 * q, 2 * q + 1, (2 * q + 2) % 8);
        dist[a] >= p.obstacle_m && dist[b] >= p.obstacle_m && dist[diag] >= p.diagonal_free_m
    })
}
