//! The beacon controller (Figs. 2 and 3): label the four directions, keep the
//! searched-direction memory, relay the hop-count gradients, choose the phase
//! and the desired direction, and decide when to detach.
//!
//! Decisions the paper leaves open (docs/model.md, "Beacon rules"):
//! - open space iff some quadrant is free (two adjacent cardinals and the diagonal);
//! - a direction is recorded as searched when the beacon there signals the
//!   redeployment phase and has a forwards hop-count >= ours;
//! - the reverse gradient is emitted by every frontier and relayed by every beacon
//!   (it guides explorers to the nearest frontier); a second, room gradient is
//!   emitted and relayed by open-space beacons only and ends a room's deployment;
//! - in redeployment a beacon points to its highest-reverse neighbour while any
//!   frontier exists, else to its lowest-forwards neighbour (home), and detaches
//!   only while a frontier exists (there is somewhere to go).

use super::message::{Dir, Message, HOP_MAX, ROOM_HOP_MAX};
use super::Heard;
use crate::geom::Vec2;

/// Beacon settings (I_r from the paper; thresholds assumed, docs/model.md).
#[derive(Clone, Debug)]
pub struct BeaconParams {
    /// A cardinal reading shorter than this is an obstacle (m).
    pub obstacle_m: f64,
    /// A diagonal reading at least this long is free (m).
    pub diagonal_free_m: f64,
    /// No explorer may be this close when a beacon detaches (m).
    pub detach_clearance_m: f64,
    /// The inter-launch period: how long a beacon waits before detaching (s).
    pub ilp_s: f64,
    /// A beacon becomes the link in a direction when heard within this angle of it (degrees).
    pub sector_half_width_deg: f64,
    /// A link stays while heard within this wider angle (degrees): hysteresis
    /// against bearing noise flipping a neighbour in and out of a sector.
    pub sector_keep_deg: f64,
    /// Beacon interspace distance I_r (m): where a new beacon would go.
    pub interspace_m: f64,
    /// A direction is not empty if a beacon is heard this close to where a new one would go (m).
    pub occupied_radius_m: f64,
    /// A beacon becomes a new link only after this many readings of it have been
    /// averaged: one noisy bearing near a sector's edge must not make a link...
    pub link_min_readings: u16,
    /// ...unless it is heard this close to the direction (degrees): a new beacon
    /// placed on the lattice links at once, so its parent never sees a gap.
    pub link_sure_deg: f64,
    /// Strict depth-first order in corridors: a beacon sends explorers down its
    /// first unblocked direction clockwise, a branch being deployed or an empty
    /// place alike, and to the next only once that one is searched. False: fill
    /// every empty direction first, then the deepest branch.
    pub strict_dfs: bool,
    /// A frontier that hears no explorer for this many inter-launch periods
    /// (at least `frontier_patience_min_s`) gives its empty places up as searched:
    /// no robot is coming, so the chain redeploys and searches elsewhere (a ring
    /// longer than the chain is then searched from its other side, App. A).
    /// Infinite: never give up.
    pub frontier_patience_ilps: f64,
    /// The shortest patience (s), for short inter-launch periods.
    pub frontier_patience_min_s: f64,
}

impl Default for BeaconParams {
    fn default() -> Self {
        BeaconParams {
            obstacle_m: 3.25,
            diagonal_free_m: 3.2,
            detach_clearance_m: 2.0,
            ilp_s: 6.0,
            sector_half_width_deg: 30.0,
            sector_keep_deg: 40.0,
            interspace_m: 3.0,
            occupied_radius_m: 2.0,
            link_min_readings: 5,
            link_sure_deg: 15.0,
            strict_dfs: true,
            frontier_patience_ilps: 10.0,
            frontier_patience_min_s: 60.0,
        }
    }
}

/// What a beacon senses in one control step.
pub struct BeaconObs<'a> {
    /// Infrared readings N, NE, E, SE, S, SW, W, NW (m).
    pub dist: &'a [f64; 8],
    /// Every robot heard this tick (beacons and explorers).
    pub heard: &'a [Heard],
    /// Control period (s).
    pub dt: f64,
}

/// How a beacon labels one cardinal direction (Fig. 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Label {
    Empty,
    Obstacle,
    /// No link, but a beacon is heard near where a new one would go (an irregular lattice).
    Occupied,
    /// A beacon there: its index in `BeaconObs::heard`.
    Beacon(usize),
}

/// A beacon's own memory.
#[derive(Clone, Debug)]
pub struct BeaconMemory {
    pub is_base: bool,
    pub fwd: u8,
    pub rev: u8,
    pub room_rev: u8,
    pub searched: [bool; 4],
    pub redeploying: bool,
    pub open_space: bool,
    pub dir: Dir,
    /// The source address of the lattice neighbour in each direction (`u32::MAX`: none).
    pub links: [u32; 4],
    /// The directions labelled empty and unblocked: where this frontier wants a beacon.
    pub empty: [bool; 4],
    /// Running averages of where the beacons heard are.
    track: NeighbourTrack,
    wait_s: f64,
    /// Seconds this frontier has heard no explorer.
    idle_s: f64,
}

/// The most beacons whose positions a beacon averages (a lattice has 4 near ones).
const TRACKED: usize = 8;
/// Readings after which a neighbour's average stops growing its memory.
const TRACK_MAX_N: u16 = 50;

/// Running averages of the relative positions of the beacons heard. Beacons do not
/// move, so averaging a neighbour's readings over time removes most of the range and
/// bearing noise; without it, labels near a threshold flip from step to step and the
/// hop-counts, phase and detach decisions flicker with them (DESIGN.md).
#[derive(Clone, Copy, Debug)]
struct NeighbourTrack {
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

/// What a beacon decided this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeaconDecision {
    /// The message to broadcast.
    pub msg: Message,
    /// Detach now and fly again as an explorer.
    pub detach: bool,
    /// Waiting to detach (eligible; the inter-launch wait or a near explorer holds it).
    pub wants_detach: bool,
    /// The beacon may still change the network: it wants to detach, or it is a
    /// frontier still waiting, within its patience, for an explorer.
    pub pending: bool,
    /// This step the beacon gave its empty places up (no explorer came).
    pub gave_up: bool,
}

impl BeaconMemory {
    /// A new beacon; the base starts at forwards hop-count 1.
    pub fn new(is_base: bool, fwd: u8) -> Self {
        BeaconMemory {
            is_base,
            fwd: if is_base { 1 } else { fwd },
            rev: 0,
            room_rev: 0,
            searched: [false; 4],
            redeploying: false,
            open_space: false,
            dir: 0,
            links: [u32::MAX; 4],
            empty: [false; 4],
            track: NeighbourTrack::default(),
            wait_s: 0.0,
            idle_s: 0.0,
        }
    }

    /// The message this beacon broadcasts.
    pub fn message(&self) -> Message {
        Message {
            beacon: true,
            redeploying: self.redeploying,
            dir: self.dir,
            fwd: self.fwd,
            rev: self.rev,
            room_rev: self.room_rev,
            goal_cm: 0,
        }
    }
}

/// Whether `h` is heard within the angle whose cosine is `cos_limit` of cardinal
/// direction `d` (a dot product: no atan2 per neighbour and direction).
fn within(rel: Vec2, d: usize, cos_limit: f64) -> bool {
    let len = rel.norm();
    if len == 0.0 {
        return d == 2; // a zero vector's bearing is pi: South
    }
    rel.dot(super::dir_vec(d as Dir)) >= cos_limit * len
}

/// Labels the four directions (Fig. 3) and updates the lattice links: a direction's
/// link is kept while heard within `sector_keep_deg`; an empty one takes the nearest
/// beacon heard within `sector_half_width_deg`. Without a link: obstacle or empty.
pub fn label_directions(
    mem: &mut BeaconMemory,
    obs: &BeaconObs<'_>,
    p: &BeaconParams,
) -> [Label; 4] {
    let mut labels = [Label::Empty; 4];
    let (strict, keep, sure) = (
        p.sector_half_width_deg.to_radians().cos(),
        p.sector_keep_deg.to_radians().cos(),
        p.link_sure_deg.to_radians().cos(),
    );
    mem.track.update(obs.heard);
    let track = mem.track;
    let rel = |h: &Heard| track.rel(h);
    let beacons = || obs.heard.iter().enumerate().filter(|(_, h)| h.msg.beacon);
    for (d, label) in labels.iter_mut().enumerate() {
        let kept = beacons().find(|(_, h)| h.source == mem.links[d] && within(rel(h), d, keep));
        if let Some((k, _)) = kept {
            *label = Label::Beacon(k);
        }
    }
    for d in 0..4 {
        if labels[d] != Label::Empty {
            continue;
        }
        let taken = |k: usize| labels.contains(&Label::Beacon(k));
        let settled = |h: &Heard| track.readings(h) >= p.link_min_readings;
        let accepted =
            |h: &Heard| within(rel(h), d, strict) && (settled(h) || within(rel(h), d, sure));
        let nearest = beacons()
            .filter(|&(k, h)| !taken(k) && accepted(h))
            .min_by(|a, b| rel(a.1).norm().total_cmp(&rel(b.1).norm()));
        if let Some((k, _)) = nearest {
            labels[d] = Label::Beacon(k);
        }
    }
    for (d, label) in labels.iter_mut().enumerate() {
        mem.links[d] = match *label {
            Label::Beacon(k) => obs.heard[k].source,
            _ => u32::MAX,
        };
        let spot = super::dir_vec(d as Dir) * p.interspace_m;
        if *label == Label::Empty && obs.dist[2 * d] < p.obstacle_m {
            *label = Label::Obstacle;
        } else if *label == Label::Empty
            && beacons().any(|(_, h)| (rel(h) - spot).norm() < p.occupied_radius_m)
        {
            *label = Label::Occupied;
        }
    }
    labels
}

/// Open space: some quadrant is free (two adjacent cardinals and the diagonal between).
pub fn is_open_space(dist: &[f64; 8], p: &BeaconParams) -> bool {
    (0..4).any(|q| {
        let (a, diag, b) = (2 * q, 2 * q + 1, (2 * q + 2) % 8);
        dist[a] >= p.obstacle_m && dist[b] >= p.obstacle_m && dist[diag] >= p.diagonal_free_m
    })
}

/// The labelled beacon direction whose message maximises `key`; ties go clockwise from North.
fn best_dir(
    labels: &[Label; 4],
    heard: &[Heard],
    allowed: impl Fn(usize) -> bool,
    key: impl Fn(&Message) -> i32,
) -> Option<Dir> {
    let mut best: Option<(i32, Dir)> = None;
    for (d, label) in labels.iter().enumerate() {
        if let Label::Beacon(k) = *label {
            let v = key(&heard[k].msg);
            if allowed(d) && best.is_none_or(|(bv, _)| v > bv) {
                best = Some((v, d as Dir));
            }
        }
    }
    best.map(|(_, d)| d)
}

/// The messages of the lattice neighbours: the beacons that label a direction.
/// The network is the paper's square lattice: a beacon heard near a diagonal
/// (across a corner, say) is not one of its links.
fn lattice<'a>(labels: &'a [Label; 4], heard: &'a [Heard]) -> impl Iterator<Item = Message> + 'a {
    labels.iter().filter_map(move |l| match *l {
        Label::Beacon(k) => Some(heard[k].msg),
        _ => None,
    })
}

/// Forwards hop-count from the neighbours: the smallest known plus one (the base: 1).
fn forwards(mem: &BeaconMemory, links: impl Iterator<Item = Message>) -> u8 {
    if mem.is_base {
        return 1;
    }
    match links.filter(|m| m.fwd > 0).map(|m| m.fwd).min() {
        Some(m) if m < HOP_MAX - 1 => m + 1,
        _ => 0,
    }
}

/// A relayed maximum-minus-one gradient, or `max` at a source.
fn relay_max(
    source: bool,
    max: u8,
    links: impl Iterator<Item = Message>,
    value: impl Fn(&Message) -> u8,
) -> u8 {
    if source {
        return max;
    }
    links
        .map(|m| value(&m))
        .max()
        .unwrap_or(0)
        .saturating_sub(1)
}

/// One control step of a beacon.
pub fn step(mem: &mut BeaconMemory, obs: &BeaconObs<'_>, p: &BeaconParams) -> BeaconDecision {
    let labels = label_directions(mem, obs, p);
    mem.open_space = is_open_space(obs.dist, p);
    record_searched(mem, &labels, obs.heard);
    let (patient, gave_up) = give_up_if_starved(mem, &labels, obs, p);
    let blocked = |d: usize| mem.searched[d] || labels[d] == Label::Obstacle;
    mem.empty = std::array::from_fn(|d| labels[d] == Label::Empty && !blocked(d));
    let empty = (0..4).find(|&d| mem.empty[d]);
    let frontier = empty.is_some();

    mem.fwd = forwards(mem, lattice(&labels, obs.heard));
    let last_rev = mem.rev;
    mem.rev = relay_max(frontier, HOP_MAX, lattice(&labels, obs.heard), |m| m.rev);
    mem.room_rev = if mem.open_space {
        relay_max(frontier, ROOM_HOP_MAX, lattice(&labels, obs.heard), |m| {
            m.room_rev
        })
    } else {
        0
    };
    mem.redeploying = if mem.open_space {
        mem.room_rev == 0
    } else {
        !frontier && !has_deeper_unblocked(mem, &labels, obs.heard, &blocked)
    };
    mem.dir =
        choose_direction(mem, &labels, obs.heard, empty, &blocked, p.strict_dfs).unwrap_or(mem.dir);

    // A falling reverse hop-count is a frontier gone, counting down: no place to go.
    let eligible = !mem.is_base
        && mem.redeploying
        && mem.rev > 0
        && mem.rev >= last_rev
        && mem.fwd > 0
        && lattice(&labels, obs.heard).all(|m| m.fwd > 0 && m.fwd <= mem.fwd);
    mem.wait_s = if eligible { mem.wait_s + obs.dt } else { 0.0 };
    let explorer_near = obs
        .heard
        .iter()
        .any(|h| !h.msg.beacon && h.rel.norm() < p.detach_clearance_m);
    BeaconDecision {
        msg: mem.message(),
        detach: eligible && mem.wait_s + 1e-9 >= p.ilp_s && !explorer_near,
        wants_detach: eligible,
        pending: eligible || patient,
        gave_up,
    }
}

/// A frontier that asks for a beacon (its desired direction points at an empty
/// place) and has heard no explorer for its patience records its empty places as
/// searched (given up); hearing an explorer, or a link in its redeployment phase
/// no shallower than itself (whose robot may be about to fly), resets the count. Frontiers that send
/// explorers elsewhere (a junction whose first branch is being searched) wait.
/// Returns (still waiting within its patience, gave up this step).
fn give_up_if_starved(
    mem: &mut BeaconMemory,
    labels: &[Label; 4],
    obs: &BeaconObs<'_>,
    p: &BeaconParams,
) -> (bool, bool) {
    let d = usize::from(mem.dir & 3);
    let asking = labels[d] == Label::Empty && !mem.searched[d];
    // A redeploying link no shallower than us is a supply on its way: it may detach
    // and fly (a shallower one cannot while we, deeper, hold on: that would deadlock).
    let supply = obs.heard.iter().any(|h| {
        let releasing = h.msg.redeploying && h.msg.fwd >= mem.fwd && mem.links.contains(&h.source);
        !h.msg.beacon || releasing
    });
    mem.idle_s = if asking && !supply {
        mem.idle_s + obs.dt
    } else {
        0.0
    };
    let patience = (p.frontier_patience_ilps * p.ilp_s).max(p.frontier_patience_min_s);
    if mem.idle_s + 1e-9 >= patience {
        for (searched, label) in mem.searched.iter_mut().zip(labels) {
            *searched |= *label == Label::Empty;
        }
        mem.idle_s = 0.0;
        return (false, true);
    }
    (asking && patience.is_finite(), false)
}

/// Records as searched each direction whose beacon is redeploying with forwards >= ours.
fn record_searched(mem: &mut BeaconMemory, labels: &[Label; 4], heard: &[Heard]) {
    if mem.fwd == 0 {
        return;
    }
    for (d, label) in labels.iter().enumerate() {
        if let Label::Beacon(k) = *label {
            let m = heard[k].msg;
            if m.redeploying && m.fwd >= mem.fwd {
                mem.searched[d] = true;
            } else if !m.redeploying {
                // A link back in deployment has found more to search: the memory
                // matters only for places a redeployed beacon has left empty.
                mem.searched[d] = false;
            }
        }
    }
}

/// Whether an unblocked neighbour lies deeper (higher or unknown forwards hop-count).
fn has_deeper_unblocked(
    mem: &BeaconMemory,
    labels: &[Label; 4],
    heard: &[Heard],
    blocked: &impl Fn(usize) -> bool,
) -> bool {
    labels.iter().enumerate().any(|(d, l)| match *l {
        Label::Beacon(k) => !blocked(d) && (heard[k].msg.fwd == 0 || heard[k].msg.fwd > mem.fwd),
        _ => false,
    })
}

/// Whether the link in direction `d` is deeper and points back at us (D ~ -N, Fig. 3):
/// explorers sent there would be sent straight back. A corridor beacon does not send
/// explorers that way (a room beside a corridor, steering by the reverse gradient,
/// points at the door beacon while the door beacon, steering by the forwards one,
/// points into the room: explorers crowd the door for ever).
fn deeper_points_back(mem: &BeaconMemory, labels: &[Label; 4], heard: &[Heard], d: usize) -> bool {
    match labels[d] {
        Label::Beacon(k) => {
            let m = heard[k].msg;
            usize::from(m.dir) == (d + 2) % 4 && (m.fwd == 0 || m.fwd > mem.fwd)
        }
        _ => false,
    }
}

/// The desired direction for the phase (Fig. 2), or `None` to keep the last one.
fn choose_direction(
    mem: &BeaconMemory,
    labels: &[Label; 4],
    heard: &[Heard],
    empty: Option<usize>,
    blocked: &impl Fn(usize) -> bool,
    strict_dfs: bool,
) -> Option<Dir> {
    let unknown_deepest = |m: &Message| if m.fwd == 0 { 128 } else { m.fwd as i32 };
    if !mem.redeploying {
        if strict_dfs && !mem.open_space {
            let onward = |d: usize| match labels[d] {
                Label::Empty => mem.empty[d],
                Label::Beacon(k) => {
                    let deeper = heard[k].msg.fwd == 0 || heard[k].msg.fwd > mem.fwd;
                    deeper && !blocked(d) && !deeper_points_back(mem, labels, heard, d)
                }
                _ => false,
            };
            if let Some(d) = (0..4).find(|&d| onward(d)) {
                return Some(d as Dir);
            }
        }
        if let Some(d) = empty {
            return Some(d as Dir);
        }
        let deploy = if mem.open_space {
            best_dir(labels, heard, |d| !blocked(d), |m| m.rev as i32)
        } else {
            let sends_back = |d: usize| deeper_points_back(mem, labels, heard, d);
            best_dir(
                labels,
                heard,
                |d| !blocked(d) && !sends_back(d),
                unknown_deepest,
            )
        };
        if deploy.is_some() {
            return deploy;
        }
    }
    if mem.rev > 0 {
        return best_dir(labels, heard, |_| true, |m| m.rev as i32);
    }
    best_dir(
        labels,
        heard,
        |_| true,
        |m| {
            if m.fwd == 0 {
                i32::MIN
            } else {
                -(m.fwd as i32)
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec2;

    fn beacon_at(source: u32, rel: Vec2, msg: Message) -> Heard {
        Heard {
            source,
            rel,
            dz: 0.0,
            msg,
        }
    }

    /// One step of a beacon with these readings and neighbours, default settings.
    fn step_once(mem: &mut BeaconMemory, dist: &[f64; 8], heard: &[Heard]) -> BeaconDecision {
        step(
            mem,
            &BeaconObs {
                dist,
                heard,
                dt: 0.1,
            },
            &BeaconParams::default(),
        )
    }

    fn msg(fwd: u8, dir: Dir, redeploying: bool) -> Message {
        Message {
            beacon: true,
            redeploying,
            dir,
            fwd,
            rev: 0,
            room_rev: 0,
            goal_cm: 0,
        }
    }

    /// A corridor running north-south: walls east and west, open north and south.
    const NS_CORRIDOR: [f64; 8] = [3.5, 2.1, 1.5, 2.1, 3.5, 2.1, 1.5, 2.1];

    #[test]
    fn fig3_north_neighbour_pointing_back_is_recorded_as_searched() {
        // Beacon b (hop-count 4) with n north of it (hop-count 5) pointing south, redeploying.
        let heard = [
            beacon_at(1, Vec2::new(0.0, -3.0), msg(5, 2, true)),
            beacon_at(2, Vec2::new(0.0, 3.0), msg(3, 0, false)),
        ];
        let mut mem = BeaconMemory::new(false, 4);
        let out = step_once(&mut mem, &NS_CORRIDOR, &heard);
        assert!(mem.searched[0], "north is recorded as searched");
        assert!(!mem.open_space);
        assert!(mem.redeploying, "no deeper unblocked direction: redeploy");
        assert_eq!(mem.fwd, 4);
        assert_eq!(
            out.msg.dir, 2,
            "points back, to the lowest forwards neighbour"
        );
    }

    #[test]
    fn deployment_points_to_the_first_empty_direction_clockwise() {
        // A junction: walls north only; beacon south (came from there), east and west empty.
        let dist = [1.5, 2.1, 3.5, 2.1, 3.5, 2.1, 3.5, 2.1];
        let heard = [beacon_at(1, Vec2::new(0.0, 3.0), msg(2, 0, false))];
        let mut mem = BeaconMemory::new(false, 3);
        let out = step_once(&mut mem, &dist, &heard);
        assert!(!mem.open_space, "a junction is a corridor beacon");
        assert_eq!(
            out.msg.dir, 1,
            "east is the first empty direction clockwise from north"
        );
        assert_eq!(
            out.msg.rev, HOP_MAX,
            "a frontier emits the reverse gradient"
        );
    }

    #[test]
    fn dead_end_redeploys_and_detaches_after_the_wait() {
        // Walls N, E, W; the only neighbour is south with a lower hop-count; a frontier exists elsewhere.
        let dist = [1.5, 2.1, 1.5, 2.1, 3.5, 2.1, 1.5, 2.1];
        let mut south = msg(7, 0, false);
        south.rev = 100;
        let heard = [beacon_at(1, Vec2::new(0.0, 3.0), south)];
        let p = BeaconParams {
            ilp_s: 1.0,
            ..BeaconParams::default()
        };
        let mut mem = BeaconMemory::new(false, 8);
        let mut detached_at = None;
        for tick in 0..20 {
            let out = step(
                &mut mem,
                &BeaconObs {
                    dist: &dist,
                    heard: &heard,
                    dt: 0.1,
                },
                &p,
            );
            assert!(out.msg.redeploying);
            assert_eq!(out.msg.dir, 2);
            if out.detach && detached_at.is_none() {
                detached_at = Some(tick);
            }
        }
        assert_eq!(
            detached_at,
            Some(9),
            "detaches once the inter-launch period has passed"
        );
    }

    #[test]
    fn a_beacon_with_a_deeper_neighbour_never_detaches() {
        let dist = NS_CORRIDOR;
        let mut deeper = msg(6, 0, false);
        deeper.rev = 120;
        let heard = [
            beacon_at(1, Vec2::new(0.0, -3.0), deeper),
            beacon_at(2, Vec2::new(0.0, 3.0), msg(4, 0, false)),
        ];
        let mut mem = BeaconMemory::new(false, 5);
        for _ in 0..200 {
            let out = step_once(&mut mem, &dist, &heard);
            assert!(!out.detach && !out.wants_detach);
            assert_eq!(
                out.msg.dir, 0,
                "guides explorers deeper (higher forwards hop-count)"
            );
        }
    }

    #[test]
    fn open_space_follows_the_reverse_gradient() {
        let dist = [3.5; 8];
        let mut north = msg(3, 0, false);
        north.rev = 120;
        north.room_rev = 60;
        let mut east = msg(3, 0, false);
        east.rev = 125;
        east.room_rev = 62;
        let heard = [
            beacon_at(1, Vec2::new(0.0, -3.0), north),
            beacon_at(2, Vec2::new(3.0, 0.0), east),
            beacon_at(3, Vec2::new(0.0, 3.0), msg(2, 0, false)),
            beacon_at(4, Vec2::new(-3.0, 0.0), msg(3, 0, false)),
        ];
        let mut mem = BeaconMemory::new(false, 3);
        let out = step_once(&mut mem, &dist, &heard);
        assert!(mem.open_space);
        assert_eq!((out.msg.rev, out.msg.room_rev), (124, 61));
        assert_eq!(out.msg.dir, 1, "towards the highest reverse hop-count");
    }
}
