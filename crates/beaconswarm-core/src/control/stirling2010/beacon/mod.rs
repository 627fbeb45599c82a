//! The beacon controller (Figs. 2 and 3): label the four directions (or K, the
//! scanner's, Sect. 5), keep the searched-direction memory, relay the hop-count
//! gradients, choose the phase and the desired direction, and decide when to detach.
//! Every rule is written once over K directions; K = 4 is the paper's.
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

mod direction;
mod labels;
#[cfg(test)]
mod tests;

pub use labels::{is_open_space, label_directions, Label, Link, LostLink};

use super::super::message::{Dir, Message};
use super::super::message::{HOP_MAX, ROOM_HOP_MAX};
use super::super::{unit_dir, BeaconObs};
use crate::geom::Vec2;
use direction::{
    choose_direction, forwards, has_deeper_unblocked, lattice, points_back, relay_max,
};
use labels::{NeighbourTrack, ScanFacts};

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
    /// The scanner's readings stop at this range: a reading this long saw no wall (m).
    pub scan_range_m: f64,
    /// A direction is empty only if no wall the scan saw lies this close to where a new
    /// beacon would go (m): a body radius, the paper's "a robot fits there" across the
    /// direction as well as along it (docs/model.md, "Scanner beacons"; never binding at K = 4).
    pub spot_clearance_m: f64,
    /// The clearance is the way's, not the place's alone: no wall the scan saw may lie within
    /// `spot_clearance_m` of the segment from the beacon to the place (`scanner.path_fits`).
    pub path_clearance: bool,
    /// With `path_clearance`, a wall a scan ray met counts as reaching half-way to the next
    /// ray on either side at that range (`scanner.path_between_rays`).
    pub path_between_rays: bool,
    /// A neighbour's desired direction points back at us (D ~ -N) when within this many
    /// directions of the opposite one (0: exactly the opposite, the cardinal rule).
    pub points_back_steps: usize,
    /// A beacon becomes the link in a direction when heard within this angle of it: the
    /// angle's cosine (`beacon.sector_half_width_deg`; cosines kept, not degrees, so a
    /// step compares dot products and computes no cosine).
    pub sector_half_width_cos: f64,
    /// A link stays while heard within this wider angle (its cosine): hysteresis
    /// against bearing noise flipping a neighbour in and out of a sector.
    pub sector_keep_cos: f64,
    /// Beacon interspace distance I_r (m): where a new beacon would go.
    pub interspace_m: f64,
    /// A direction is not empty if a beacon is heard this close to where a new one would go (m).
    pub occupied_radius_m: f64,
    /// A beacon becomes a new link only after this many readings of it have been
    /// averaged: one noisy bearing near a sector's edge must not make a link...
    pub link_min_readings: u16,
    /// ...unless it is heard this close to the direction (degrees): a new beacon
    /// placed on the lattice links at once, so its parent never sees a gap (its cosine).
    pub link_sure_cos: f64,
    /// Strict depth-first order in corridors: a beacon sends explorers down its
    /// first unblocked direction clockwise, a branch being deployed or an empty
    /// place alike, and to the next only once that one is searched. False: fill
    /// every empty direction first, then the deepest branch.
    pub strict_dfs: bool,
    /// The one-ILP wait before detaching runs from the moment the beacon enters its
    /// redeployment phase (the waits of a chain's beacons overlap); false: from the
    /// moment every detach condition holds (a chain's beacons leave one ILP apart).
    pub wait_from_phase: bool,
    /// A redeploying beacon points home, to its lowest forwards hop-count neighbour
    /// (Fig. 2); false: to its highest reverse hop-count neighbour while a frontier exists.
    pub redeploy_home: bool,
    /// An open-space beacon's phase follows the room gradient (its room has no frontier
    /// left); false: the reverse hop-count, 0 when no frontier is left anywhere (3.3.1).
    pub room_phase: bool,
    /// The paper's searched memory (3.3.1, Fig. 3): a corridor beacon records a direction
    /// as searched when a deeper neighbour there points back at it, for good, and an
    /// open-space beacon records none; false: the phase bit (beacon rule 4).
    pub searched_points_back: bool,
    /// The paper's corridor test (3.3): a corridor beacon reads two opposite directions
    /// closer than I_r (3.0 m); every other beacon is in open space. False: beacon rule 3.
    pub opposing_walls_test: bool,
    /// An empty direction with a beacon heard near its place is labelled occupied (false:
    /// the paper's three labels).
    pub occupied_label: bool,
    /// A corridor beacon does not send explorers to a deeper link that points back at it
    /// (false: Fig. 2, the unblocked neighbour with the highest hop-count).
    pub skip_pointing_back: bool,
    /// A redeploying beacon detaches only while a frontier exists (reverse hop-count > 0
    /// and not falling); false: the paper's neighbour test alone (3.3.1).
    pub detach_needs_frontier: bool,
    /// A frontier that hears no explorer for this many inter-launch periods
    /// (at least `frontier_patience_min_s`) gives its empty places up as searched:
    /// no robot is coming, so the chain redeploys and searches elsewhere (a ring
    /// longer than the chain is then searched from its other side, App. A).
    /// Infinite: never give up.
    pub frontier_patience_ilps: f64,
    /// The shortest patience (s), for short inter-launch periods.
    pub frontier_patience_min_s: f64,
    /// A link heard nothing from for this long is declared failed (s); until then it
    /// is held with its last message (a lost packet is not a lost neighbour). It is
    /// also how long a beacon cut off from the base refuses longer routes home.
    pub silence_timeout_s: f64,
    /// A beacon that declares a neighbour failed asks for a replacement in its place
    /// (false: it treats the place as searched, and what lay beyond is cut off).
    pub repair: bool,
    /// The demand launch's request (docs/model.md, "Launching by need"): a frontier
    /// asks only while it hears fewer than this many explorers; 0: no request is ever sent.
    pub ask_k: u16,
    /// A beacon relays a deeper link's request towards the base only while it hears
    /// fewer than this many explorers (`u16::MAX`: whatever it hears).
    pub relay_k: u16,
    /// The quiet cue of the detach wait: an eligible beacon detaches once it hears no
    /// explorer, instead of after one ILP.
    pub quiet_detach: bool,
    /// The quiet cue's least wait (s): its links must hear it redeploying before it leaves.
    pub quiet_announce_s: f64,
    /// The crowd hold (`launch.crowd_k`): a beacon hearing at least this many explorers
    /// holds the cue launches and, through the base's echo, every detach; 0: no hold.
    pub crowd_k: u16,
}

/// A beacon's own memory, over its `K` labelled directions.
#[derive(Clone, Debug)]
pub struct BeaconMemory<const K: usize = 4> {
    pub is_base: bool,
    pub fwd: u8,
    pub rev: u8,
    pub room_rev: u8,
    pub searched: [bool; K],
    pub redeploying: bool,
    pub open_space: bool,
    pub dir: Dir,
    /// The demand launch's request: sent towards the base (always false unless on).
    pub demand: bool,
    /// The crowd hold: sent towards the base (always false unless `crowd_k` is set).
    pub crowd: bool,
    /// The crowd hold passed outwards: this beacon does not detach meanwhile.
    pub held: bool,
    /// The source address of the lattice neighbour in each direction (`u32::MAX`: none).
    pub links: [u32; K],
    /// The directions labelled empty and unblocked: where this frontier wants a beacon.
    pub empty: [bool; K],
    /// The last message of each direction's link.
    link_msgs: [Message; K],
    /// Where each direction's link was last heard (averaged; relative, m).
    link_rel: [Vec2; K],
    /// Seconds each direction's link has been silent (not heard at all).
    silent_s: [f64; K],
    /// Seconds each direction's link has been heard while this beacon hangs: only an
    /// established link's silence means a failure.
    linked_s: [f64; K],
    /// Where a failed neighbour was: this beacon wants a replacement there first.
    pub gap: [bool; K],
    /// Cut off from the base: the forwards hop-count it had (0: not cut off). Until a
    /// route shorter than that is heard, or the timeout has passed, it sends 0, so
    /// the hop-counts beyond a failure cannot count up for ever through each other.
    lost_fwd: u8,
    cut_off_s: f64,
    /// Running averages of where the beacons heard are.
    track: NeighbourTrack,
    /// What the scan tells (worked out once while it does not change).
    scan_facts: ScanFacts<K>,
    wait_s: f64,
    /// Seconds this frontier has heard no explorer.
    idle_s: f64,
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
    /// This step the beacon declared the neighbour with this radio source failed.
    pub lost: Option<u32>,
}

impl<const K: usize> BeaconMemory<K> {
    /// A new beacon; the base starts at forwards hop-count 1.
    pub fn new(is_base: bool, fwd: u8) -> Self {
        BeaconMemory {
            is_base,
            fwd: if is_base { 1 } else { fwd },
            rev: 0,
            room_rev: 0,
            searched: [false; K],
            redeploying: false,
            open_space: false,
            dir: 0,
            demand: false,
            crowd: false,
            held: false,
            links: [u32::MAX; K],
            empty: [false; K],
            link_msgs: [Message::default(); K],
            link_rel: [Vec2::default(); K],
            silent_s: [0.0; K],
            linked_s: [0.0; K],
            gap: [false; K],
            lost_fwd: 0,
            cut_off_s: 0.0,
            track: NeighbourTrack::new(2 * K),
            scan_facts: ScanFacts::default(),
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
            demand: self.demand,
            crowd: self.crowd,
            held: self.held,
        }
    }
}

/// One control step of a beacon.
pub fn step<const K: usize>(
    mem: &mut BeaconMemory<K>,
    obs: &BeaconObs<'_>,
    p: &BeaconParams,
) -> BeaconDecision {
    let before = (mem.links, mem.link_msgs);
    let (labels, lost) = label_directions(mem, obs, p);
    mem.open_space = mem.scan_facts.open_space;
    record_searched(mem, &labels, p);
    let failed = lost.filter(|&l| on_silent(mem, l, p));
    for (gap, label) in mem.gap.iter_mut().zip(&labels) {
        *gap &= matches!(label, Label::Empty);
    }
    if route_home_lost(mem, before, &labels, lost) {
        mem.lost_fwd = mem.fwd;
        mem.cut_off_s = 0.0;
    }
    let (patient, gave_up) = give_up_if_starved(mem, &labels, obs, p);
    // The paper's open-space beacons label every direction unblocked (3.3.1).
    let literal_open = p.searched_points_back && mem.open_space;
    let searched = if literal_open {
        [false; K]
    } else {
        mem.searched
    };
    let blocked = |d: usize| searched[d] || matches!(labels[d], Label::Obstacle);
    mem.empty = std::array::from_fn(|d| matches!(labels[d], Label::Empty) && !blocked(d));
    let empty = (0..K).find(|&d| mem.empty[d]);
    let frontier = empty.is_some();

    mem.fwd = forwards(mem, lattice(&labels), obs.dt, p.silence_timeout_s);
    let last_rev = mem.rev;
    mem.rev = relay_max(frontier, HOP_MAX, lattice(&labels), |m| m.rev);
    mem.room_rev = if mem.open_space {
        relay_max(frontier, ROOM_HOP_MAX, lattice(&labels), |m| m.room_rev)
    } else {
        0
    };
    mem.redeploying = if mem.open_space {
        if p.room_phase {
            mem.room_rev == 0
        } else {
            mem.rev == 0
        }
    } else {
        !frontier && !has_deeper_unblocked(mem, &labels, &blocked)
    };
    mem.dir = choose_direction(mem, &labels, empty, &blocked, p).unwrap_or(mem.dir);
    let explorers = obs.heard.iter().filter(|h| !h.msg.beacon).count();
    mem.demand = p.ask_k > 0 && requests(mem, &labels, explorers, p);
    mem.crowd = p.crowd_k > 0 && holds(mem, &labels, explorers, p);
    mem.held = p.crowd_k > 0 && (mem.crowd || link_sends(mem, &labels, Towards::Out, |m| m.held));

    // A falling reverse hop-count is a frontier gone, counting down: no place to go.
    let eligible = !mem.is_base
        && mem.redeploying
        && (!p.detach_needs_frontier || (mem.rev > 0 && mem.rev >= last_rev))
        && mem.fwd > 0
        && lattice(&labels).all(|m| m.fwd > 0 && m.fwd <= mem.fwd);
    let waiting = if p.wait_from_phase {
        !mem.is_base && mem.redeploying
    } else {
        eligible
    };
    mem.wait_s = if waiting { mem.wait_s + obs.dt } else { 0.0 };
    let explorer_near = obs
        .heard
        .iter()
        .any(|h| !h.msg.beacon && h.rel.norm() < p.detach_clearance_m);
    let ready = if p.quiet_detach {
        explorers == 0 && mem.wait_s + 1e-9 >= p.quiet_announce_s
    } else {
        mem.wait_s + 1e-9 >= p.ilp_s
    };
    BeaconDecision {
        msg: mem.message(),
        detach: eligible && ready && !explorer_near && !mem.held,
        wants_detach: eligible,
        pending: eligible || patient,
        gave_up,
        lost: failed.map(|l| l.last.source),
    }
}

/// Whether this beacon sends the demand launch's request towards the base, hearing
/// `explorers` explorers: it asks itself (its desired direction points at its own empty
/// place) while it hears fewer than `ask_k`, or a deeper link (higher known forwards
/// hop-count) sends a request and it hears fewer than `relay_k` (fewer: none is on its
/// way here). Requests flow only towards lower forwards hop-counts, so they cannot
/// circle in a loop, and reach the base within a tick per hop.
fn requests<const K: usize>(
    mem: &BeaconMemory<K>,
    labels: &[Label; K],
    explorers: usize,
    p: &BeaconParams,
) -> bool {
    let asks = mem.empty[usize::from(mem.dir) % K] && explorers < usize::from(p.ask_k);
    let relayed =
        explorers < usize::from(p.relay_k) && link_sends(mem, labels, Towards::Base, |m| m.demand);
    asks || relayed
}

/// Which way a bit travels through the lattice: in from deeper links (a request, the
/// crowd hold), or out from shallower ones (the hold's echo). One way only, so that no
/// bit can keep itself alive around a loop.
#[derive(Clone, Copy)]
enum Towards {
    /// From links of a higher known forwards hop-count than ours.
    Base,
    /// From links of a lower one.
    Out,
}

/// Whether a lattice link on the side `from` names sends the bit `sends` reads.
fn link_sends<const K: usize>(
    mem: &BeaconMemory<K>,
    labels: &[Label; K],
    from: Towards,
    sends: impl Fn(&Message) -> bool,
) -> bool {
    let side = |m: &Message| match from {
        Towards::Base => m.fwd > mem.fwd,
        Towards::Out => m.fwd > 0 && m.fwd < mem.fwd,
    };
    mem.fwd > 0 && lattice(labels).any(|m| side(&m) && sends(&m))
}

/// Whether this beacon sends the crowd hold towards the base: it hears at least
/// `crowd_k` explorers, or a deeper link sends the hold (it flows as a request does).
fn holds<const K: usize>(
    mem: &BeaconMemory<K>,
    labels: &[Label; K],
    explorers: usize,
    p: &BeaconParams,
) -> bool {
    explorers >= usize::from(p.crowd_k) || link_sends(mem, labels, Towards::Base, |m| m.crowd)
}

/// A link silent past the timeout. A young one is simply gone: one of the two may
/// have heard the other only as it climbed. An established neighbour still deploying
/// never leaves on its own: it is declared failed (true), and its place becomes a gap
/// to refill first if the repair is on. A redeploying one may have detached and flown
/// out of range unheard (a lossy radio can miss the few messages it sends as it
/// leaves; its labels need not show us as its link): its place is recorded as
/// searched, as when it is heard leaving, and so is a failed neighbour's when the
/// repair is off.
fn on_silent<const K: usize>(mem: &mut BeaconMemory<K>, l: LostLink, p: &BeaconParams) -> bool {
    if !l.established {
        return false; // heard only briefly: gone out of range after a climb, as before
    }
    let failed = !l.last.msg.redeploying;
    let refill = failed && p.repair;
    mem.gap[l.dir] = refill;
    mem.searched[l.dir] = !refill;
    failed
}

/// Whether this beacon's route home has just gone: a link that offered a shorter
/// forwards hop-count than ours was declared failed, or now says it has none, and no
/// other link offers one.
fn route_home_lost<const K: usize>(
    mem: &BeaconMemory<K>,
    (links, msgs): ([u32; K], [Message; K]),
    labels: &[Label; K],
    lost: Option<LostLink>,
) -> bool {
    let had = mem.fwd;
    let offers = |m: &Message| m.fwd > 0 && m.fwd < had;
    if mem.is_base || had == 0 || lattice(labels).any(|m| offers(&m)) {
        return false;
    }
    let failed = lost.is_some_and(|l| offers(&l.last.msg));
    let unknown = (0..K).any(|d| {
        matches!(labels[d], Label::Beacon(k) if k.source == links[d] && k.msg.fwd == 0)
            && offers(&msgs[d])
    });
    failed || unknown
}

/// A frontier that asks for a beacon (its desired direction points at an empty
/// place) and has heard no explorer for its patience records its empty places as
/// searched (given up); hearing an explorer, or a link in its redeployment phase
/// no shallower than itself (whose robot may be about to fly), resets the count. Frontiers that send
/// explorers elsewhere (a junction whose first branch is being searched) wait.
/// Returns (still waiting within its patience, gave up this step).
fn give_up_if_starved<const K: usize>(
    mem: &mut BeaconMemory<K>,
    labels: &[Label; K],
    obs: &BeaconObs<'_>,
    p: &BeaconParams,
) -> (bool, bool) {
    let d = usize::from(mem.dir) % K;
    let asking = matches!(labels[d], Label::Empty) && !mem.searched[d];
    // A redeploying link no shallower than us is a supply on its way: it may detach
    // and fly (a shallower one cannot while we, deeper, hold on: that would deadlock;
    // nor can one that knows no route home, forwards 0, as beyond a failure).
    let supply = obs.heard.iter().any(|h| {
        let m = h.msg;
        let releasing =
            m.redeploying && m.fwd > 0 && m.fwd >= mem.fwd && mem.links.contains(&h.source);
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
            *searched |= matches!(label, Label::Empty);
        }
        mem.idle_s = 0.0;
        return (false, true);
    }
    // A frontier cut off from the base (forwards 0) waits for no one: only explorers
    // already beyond the failure could come, and while they fly the trial goes on.
    (asking && patience.is_finite() && mem.fwd > 0, false)
}

/// Records as searched each direction whose beacon is redeploying with forwards >= ours
/// (while it is there the flag follows its phase); with `searched_points_back`, the
/// paper's rule for corridor beacons instead: a deeper neighbour whose desired direction
/// points back here (D ~ -N, Fig. 3), stored for good.
fn record_searched<const K: usize>(
    mem: &mut BeaconMemory<K>,
    labels: &[Label; K],
    p: &BeaconParams,
) {
    if mem.fwd == 0 || (p.searched_points_back && mem.open_space) {
        return;
    }
    for (d, label) in labels.iter().enumerate() {
        if let Label::Beacon(link) = *label {
            let m = link.msg;
            // The directions whose places the link occupies (docs/model.md, "Scanner
            // beacons"): at K = 4 only its own, d (the next cardinal place lies at least
            // 3 sin 50 = 2.3 m from a link within the sectors' 40 degrees).
            let at = mem.link_rel[d];
            let near = |e: usize| {
                e == d || (unit_dir(e, K) * p.interspace_m - at).norm() < p.occupied_radius_m
            };
            for e in (0..K).filter(|&e| near(e)) {
                if p.searched_points_back {
                    mem.searched[e] |=
                        m.fwd > mem.fwd && points_back(m.dir, d, K, p.points_back_steps);
                } else if m.redeploying && m.fwd >= mem.fwd {
                    mem.searched[e] = true;
                } else if !m.redeploying {
                    // A link back in deployment has found more to search: the memory
                    // matters only for places a redeployed beacon has left empty.
                    mem.searched[e] = false;
                }
            }
        }
    }
}
