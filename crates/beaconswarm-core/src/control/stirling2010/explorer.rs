//! The explorer controller (Fig. 4): L = N + D, collision avoidance C, T = L + C;
//! attach and become a beacon when |T| <= epsilon.

use crate::control::message::{Dir, HOP_MAX};
use crate::control::{unit_dir, Activity, ExplorerObs, Heard, Message};
use crate::geom::Vec2;
use crate::params::AttachRule;

/// Explorer settings (I_r from the paper; the rest assumed, docs/model.md).
#[derive(Clone, Debug, PartialEq)]
pub struct ExplorerParams {
    /// Beacon interspace distance I_r (m).
    pub interspace_m: f64,
    /// How many directions a beacon's desired direction is one of (4: the paper's).
    pub directions: usize,
    /// Attach threshold epsilon on |T| (m).
    pub epsilon_m: f64,
    /// Collision-avoidance gain (m^2): |C| = gain (1/s - 1/range) at surface distance s.
    pub avoid_gain: f64,
    /// Surface distance beyond which obstacles and robots do not repel (m).
    pub avoid_range_m: f64,
    /// Body radius (m), to turn centre distances into surface distances.
    pub body_radius_m: f64,
    /// Robots whose height differs by more than this are not avoided (m).
    pub avoid_dz_m: f64,
    /// Weight of a new reading in the smoothed nearest-beacon vector (0..1].
    pub filter_alpha: f64,
    /// Seconds with no beacon in range before an explorer lands where it is.
    pub lost_land_s: f64,
    /// Robots are avoided as the distance sensors see them (3.4.1), not by range and
    /// bearing: the robot part of C is then always zero (the rays' part holds them).
    pub robots_by_rays: bool,
    /// Infrared range (m): a reading this long saw nothing.
    pub ir_range_m: f64,
    /// Flight endurance (s) of one battery charge; an explorer that has flown this
    /// long in all (every sortie counts) lands where it is (Sect. 1: 10-15 minutes).
    pub endurance_s: f64,
    /// Another beacon becomes the guide only when heard this much nearer than the
    /// current one (m): range noise must not flip the guide between two near-equal ones.
    pub guide_switch_margin_m: f64,
    /// A place is taken if a beacon other than the guide is heard this close to it (m).
    pub place_taken_m: f64,
    /// Within this of its place and not attaching, an explorer counts as holding (m;
    /// the flight-time breakdown only).
    pub hold_radius_m: f64,
    /// An explorer farther from its goal gives way to a nearer one (false: every
    /// explorer avoids every other, so two that head for one place both fly there).
    pub give_way: bool,
    /// Without giving way, an explorer held near its place this long takes the way (s;
    /// infinite: never, every explorer avoids every other alike for ever).
    pub give_way_after_s: f64,
    /// When to attach (`params::AttachRule`).
    pub attach_rule: AttachRule,
    /// Keep a guide that sends the explorer to a free place until it attaches there.
    pub guide_commit: bool,
    /// A climbing new beacon holds its place N + D relative to its guide (false: T = 0).
    pub climb_station: bool,
    /// When the search is over, follow the beacons home and land once the base is the
    /// guide (false: land where it is).
    pub return_home: bool,
    /// A guide not heard for up to this long is kept, flown by on the last reading
    /// (s; 0 with a perfect radio: an unheard guide is out of range).
    pub guide_hold_s: f64,
    /// A place is taken only by a beacon heard closer to the guide than this (m) and, when
    /// finite, with a forwards hop-count within one of the guide's: another the guide cannot
    /// hear, and a beacon at the place links the two across a radio gap
    /// (`scanner.bridge_gaps`: the radio range; infinite: every beacon counts, the cardinal rule).
    pub taken_within_m: f64,
    /// With a finite `taken_within_m`, the bridge only for a guide that is a frontier
    /// (reverse hop-count `HOP_MAX`; `scanner.bridge_frontiers_only`): one that is not has
    /// no empty direction, so its direction points on to a neighbour, and any beacon near
    /// the place takes it (false: the bridge for every guide).
    pub bridge_frontiers_only: bool,
    /// Fly to the place by way of the guide (`explorer.via_guide`): towards the guide until
    /// within this of the segment from the guide to the place (m; NaN: straight to L, the paper).
    pub via_radius_m: f64,
    /// An explorer told the search is over keeps it until a guide shows a frontier
    /// (`explorer.keep_search_over`; false: only while its guide says so, the paper).
    pub keep_told_over: bool,
    /// With `keep_told_over`, beacons heard but none with a reverse hop-count above 0 (no
    /// frontier in their network) tell the search is over as a redeploying beacon would
    /// (`scanner.over_without_frontier`; false: only a redeploying beacon's signal).
    pub over_without_frontier: bool,
    /// An explorer does not attach with a beacon heard within a body diameter of it
    /// (`scanner.attach_clear`: two bodies cannot hang there; false: the attach test alone).
    pub attach_clear: bool,
    /// An explorer that knows the search is over and has held still (its guide's reading
    /// within a body diameter of where it was) this long lands where it is (s; `scanner.over_still_land_s`;
    /// infinite: it flies on until it lands at the base or its battery is spent).
    pub over_still_land_s: f64,
}

/// An explorer's own memory.
#[derive(Clone, Debug)]
pub struct ExplorerMemory {
    source: u32,
    n_smooth: Vec2,
    lost_s: f64,
    /// The guide's direction leads to a place where no beacon is heard: the explorer
    /// keeps this guide until it attaches there or the guide changes its direction.
    committed: bool,
    /// The guide's direction when the commitment was made.
    dir: Dir,
    /// What the last step did (the flight-time breakdown reads it).
    pub activity: Activity,
    /// The guide's last message, and for how long it has not been heard (s).
    guide_msg: Message,
    unheard_s: f64,
    /// Seconds the explorer has held near its place without attaching.
    held_s: f64,
    /// The beacon nearest the place other than the guide, and the guide, whose offset
    /// (the other minus the guide, in the compass frame: two beacons that do not move)
    /// the explorer averages, and the sum and count of its readings (`scanner.bridge_gaps`).
    other: (u32, u32),
    other_sum: Vec2,
    other_n: u32,
    /// The guide and direction whose segment to the place the explorer has reached
    /// (`explorer.via_guide`): from then on it flies to the place.
    via: (u32, Dir),
    /// A beacon said the search is over, and no guide has shown a frontier since.
    told_over: bool,
    /// With the search over: the guide and its reading where the explorer last moved, and
    /// for how long it has held still since (s).
    still_at: (u32, Vec2),
    still_s: f64,
}

impl Default for ExplorerMemory {
    fn default() -> Self {
        ExplorerMemory {
            source: u32::MAX,
            n_smooth: Vec2::default(),
            lost_s: 0.0,
            committed: false,
            dir: 0,
            activity: Activity::Travel,
            guide_msg: Message::default(),
            unheard_s: 0.0,
            held_s: 0.0,
            other: (u32::MAX, u32::MAX),
            other_sum: Vec2::default(),
            other_n: 0,
            via: (u32::MAX, 0),
            told_over: false,
            still_at: (u32::MAX, Vec2::default()),
            still_s: 0.0,
        }
    }
}

/// What the explorer does next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExplorerAction {
    /// Fly by translation vector T (m), telling neighbours how far its goal is (m).
    Fly { t: Vec2, goal_m: f64 },
    /// Ascend, attach and become a beacon with this forwards hop-count, holding the
    /// place relative to the guide during the climb.
    Attach { fwd: u8, station: Station },
    /// Land where it is: the search is over, or it is lost.
    Land,
    /// Land where it is: the battery is spent.
    LandSpent,
}

/// The potential-field push away from something at surface distance `s` (m).
fn push(s: f64, p: &ExplorerParams) -> f64 {
    p.avoid_gain * (1.0 / s.max(0.05) - 1.0 / p.avoid_range_m)
}

/// The wall part of the collision-avoidance vector C: away from near walls (rays).
/// Between two walls it cancels out, so it centres the explorer in a corridor.
pub fn wall_avoidance(obs: &ExplorerObs<'_>, p: &ExplorerParams) -> Vec2 {
    let mut c = Vec2::default();
    for (d, &u) in obs.dist.iter().zip(obs.ray_dirs) {
        let s = d - p.body_radius_m;
        if *d < p.ir_range_m && s < p.avoid_range_m {
            c += u * -push(s, p);
        }
    }
    c
}

/// The robot part of C: away from robots flying near. With `way`, an explorer nearer
/// its goal than another has way: the farther one avoids, the nearer does not, so
/// explorers converging on one empty place cannot hold each other off for ever.
pub fn robot_avoidance(obs: &ExplorerObs<'_>, goal_cm: u8, way: bool, p: &ExplorerParams) -> Vec2 {
    let mut c = Vec2::default();
    if p.robots_by_rays {
        return c;
    }
    for r in obs.heard {
        let dist = r.rel.norm();
        let s = dist - 2.0 * p.body_radius_m;
        let has_way = way && !r.msg.beacon && r.msg.goal_cm > goal_cm;
        if !has_way && r.dz.abs() < p.avoid_dz_m && s < p.avoid_range_m && dist > 1e-6 {
            c += r.rel * (-push(s, p) / dist);
        }
    }
    c
}

/// One control step of an explorer.
pub fn step(mem: &mut ExplorerMemory, obs: &ExplorerObs<'_>, p: &ExplorerParams) -> ExplorerAction {
    if obs.flown_s > p.endurance_s {
        return ExplorerAction::LandSpent;
    }
    let held = held_guide(mem, obs, p);
    let Some(beacon) = held.or_else(|| choose_guide(mem, obs.heard, p)) else {
        mem.lost_s += obs.dt;
        mem.activity = Activity::Lost;
        mem.source = u32::MAX;
        mem.committed = false;
        let c = wall_avoidance(obs, p) + robot_avoidance(obs, NO_GOAL_CM, p.give_way, p);
        return if mem.lost_s > p.lost_land_s {
            ExplorerAction::Land
        } else {
            ExplorerAction::Fly {
                t: c,
                goal_m: NO_GOAL_M,
            }
        };
    };
    mem.lost_s = 0.0;
    if beacon.source != mem.source {
        mem.source = beacon.source;
        mem.n_smooth = beacon.rel;
    } else if held.is_none() {
        mem.n_smooth = mem.n_smooth + (beacon.rel - mem.n_smooth) * p.filter_alpha;
    }
    mem.guide_msg = beacon.msg;
    let n = mem.n_smooth;
    let told = beacon.msg.says_search_over();
    if p.keep_told_over {
        // A frontier anywhere in the guide's network (reverse hop-count > 0) clears it.
        // With `over_without_frontier`, no frontier in any heard beacon's network sets it: a
        // beacon with a deeper branch never redeploys, and with no frontier none detaches.
        let no_frontier =
            p.over_without_frontier && obs.heard.iter().all(|h| !h.msg.beacon || h.msg.rev == 0);
        mem.told_over = told || no_frontier || (mem.told_over && beacon.msg.rev == 0);
    }
    let over = told || mem.told_over;
    if over && p.over_still_land_s.is_finite() {
        // Nothing is left to fill: an explorer held in one spot (a field's minimum, a
        // queue that does not move) lands there rather than fly until its battery is spent.
        if mem.still_at.0 == beacon.source && (n - mem.still_at.1).norm() < 2.0 * p.body_radius_m {
            mem.still_s += obs.dt;
        } else {
            mem.still_at = (beacon.source, n);
            mem.still_s = 0.0;
        }
        if mem.still_s + 1e-9 >= p.over_still_land_s {
            return ExplorerAction::Land;
        }
    }
    if over && !told && p.return_home && beacon.msg.fwd != 1 {
        // Told the search is over by a beacon since passed, and guided now by one that has
        // not entered its redeployment (it points outwards, to its deepest neighbour): the
        // way home is the heard beacon nearest the base by the forwards hop-count.
        let home = obs
            .heard
            .iter()
            .filter(|h| h.msg.beacon && h.msg.fwd > 0)
            .min_by_key(|h| h.msg.fwd)
            .map_or(n, |h| h.rel);
        let t = home + wall_avoidance(obs, p) + robot_avoidance(obs, NO_GOAL_CM, p.give_way, p);
        mem.activity = Activity::Travel;
        return ExplorerAction::Fly {
            t,
            goal_m: NO_GOAL_M,
        };
    }
    if over && (!p.return_home || beacon.msg.fwd == 1) {
        // Nothing is left to fill. Flying home (3.3.1), the explorer follows the beacons,
        // which now point home, and lands once the base is its guide: in the base's
        // area, not on one spot above it (that crowd was why issue 9 landed explorers
        // where they were, `land_here`).
        return ExplorerAction::Land;
    }
    let l = place(n, beacon.msg.dir, p);
    mem.committed = !place_taken(mem, obs.heard, &beacon, l, p);
    mem.dir = beacon.msg.dir;
    let walls = wall_avoidance(obs, p);
    // Without giving way, an explorer held near its place for `give_way_after_s` takes
    // the way all the same (its own clock breaks a symmetric standoff).
    let way = p.give_way || mem.held_s + 1e-9 >= p.give_way_after_s;
    let robots = robot_avoidance(obs, goal_cm(l.norm()), way, p);
    let t = steer(mem, n, l, beacon.source, beacon.msg.dir, p) + walls + robots;
    let under = p.attach_clear
        && obs
            .heard
            .iter()
            .any(|h| h.msg.beacon && h.rel.norm() < 2.0 * p.body_radius_m);
    let settled = !over && !under && settles(l, walls, robots, n, p);
    mem.activity = if !settled && l.norm() < p.hold_radius_m {
        Activity::Hold
    } else {
        Activity::Travel
    };
    mem.held_s = if mem.activity == Activity::Hold {
        mem.held_s + obs.dt
    } else {
        0.0
    };
    if settled {
        return ExplorerAction::Attach {
            fwd: next_hop(beacon.msg),
            station: Station {
                guide: beacon.source,
                dir: beacon.msg.dir,
                n_smooth: n,
            },
        };
    }
    ExplorerAction::Fly {
        t,
        goal_m: l.norm(),
    }
}

/// Where the explorer heads: its place L, or with `explorer.via_guide` its guide N until it
/// has come within `via_radius_m` of the segment from the guide to the place. The radio
/// hears a guide only in line of sight and the guide's scan found its direction clear, so
/// the way through the guide is clear of walls; the straight line to L is not (from a room
/// to a place along the corridor beyond its door it cuts the door's frame).
fn steer(
    mem: &mut ExplorerMemory,
    n: Vec2,
    l: Vec2,
    guide: u32,
    dir: Dir,
    p: &ExplorerParams,
) -> Vec2 {
    if p.via_radius_m.is_nan() || mem.via == (guide, dir) {
        return l;
    }
    // The explorer's distance from the segment N..L (it is at the origin).
    let d = l - n;
    let along = (-n.dot(d) / d.dot(d).max(1e-12)).clamp(0.0, 1.0);
    if (n + d * along).norm() <= p.via_radius_m {
        mem.via = (guide, dir);
        return l;
    }
    n
}

/// Whether the explorer attaches here. The paper's rule (Sect. 3.4.1) is |T| <= epsilon
/// with T = L + C. Ours lets the walls centre the place but asks the robots' part of C
/// to vanish on its own (a long L held off by other robots is a crowd, not a place for a
/// beacon) and the guide to lie beyond I_r / 2.
fn settles(l: Vec2, walls: Vec2, robots: Vec2, n: Vec2, p: &ExplorerParams) -> bool {
    let away = n.norm() > p.interspace_m / 2.0;
    let eps = p.epsilon_m;
    match p.attach_rule {
        AttachRule::Total => (l + walls + robots).norm() <= eps,
        AttachRule::TotalAway => (l + walls + robots).norm() <= eps && away,
        AttachRule::Separate => (l + walls).norm() <= eps && robots.norm() <= eps && away,
    }
}

/// The beacon that guides the explorer: the nearest heard (Sect. 3.4.1), with two
/// kinds of persistence. The current guide stays until another is heard
/// `guide_switch_margin_m` nearer (the hysteresis of any filtered range sensor), and
/// for good while it sends the explorer to a free place: in a lattice bent by
/// placement errors, a free place can lie nearer another beacon than the one that
/// asks for it, and switching there sends the explorer away from it again.
pub fn choose_guide(mem: &ExplorerMemory, heard: &[Heard], p: &ExplorerParams) -> Option<Heard> {
    let range = |h: &Heard| h.rel.norm();
    let beacons = || heard.iter().filter(|h| h.msg.beacon);
    let nearest = beacons().min_by(|a, b| range(a).total_cmp(&range(b)))?;
    let current = beacons().find(|h| h.source == mem.source);
    match current {
        Some(cur) if p.guide_commit && mem.committed && cur.msg.dir == mem.dir => Some(*cur),
        Some(cur) if range(cur) <= range(nearest) + p.guide_switch_margin_m => Some(*cur),
        _ => Some(*nearest),
    }
}

/// The guide as last heard, if it is silent this step (not heard at all) and has been
/// for no longer than the hold: a lossy radio drops messages, and one lost message
/// must not send the explorer to another guide's place and back. Its reading is the
/// smoothed one (no new reading comes in).
fn held_guide(
    mem: &mut ExplorerMemory,
    obs: &ExplorerObs<'_>,
    p: &ExplorerParams,
) -> Option<Heard> {
    if p.guide_hold_s <= 0.0 {
        return None;
    }
    let silent = mem.source != u32::MAX && obs.heard.iter().all(|h| h.source != mem.source);
    mem.unheard_s = if silent { mem.unheard_s + obs.dt } else { 0.0 };
    (silent && mem.unheard_s <= p.guide_hold_s + 1e-9).then_some(Heard {
        source: mem.source,
        rel: mem.n_smooth,
        dz: 0.0,
        msg: mem.guide_msg,
    })
}

/// Whether a beacon other than the guide is heard near the place `l` (relative, m).
/// With `scanner.bridge_gaps` (a finite `taken_within_m`) only the one nearest the place
/// counts, and only if it could be a link of the guide: its averaged offset from the guide
/// shorter than `taken_within_m` and its forwards hop-count within one of the guide's (the
/// gradient of linked beacons; unknown, 0, counts as within). The guide offers the place as
/// empty, so it hears no beacon that near it: one it cannot hear (beyond its radio range,
/// or hop-counts apart) is the far end of a radio gap, which a beacon at the place links.
/// The offset is averaged over the readings since that pair was first heard: the two
/// beacons do not move, and one reading's range noise near the radio range must not flip
/// the verdict. With `scanner.bridge_frontiers_only` the bridge is for a guide that is a
/// frontier alone (reverse hop-count `HOP_MAX`): only a frontier offers an empty place; the
/// direction of any other points on to a neighbour, and a beacon near its place is that
/// neighbour, whatever its hop-count (the scanner's links are one per sector, not mutual,
/// so a link's hop-count can be two more than the guide's).
fn place_taken(
    mem: &mut ExplorerMemory,
    heard: &[Heard],
    guide: &Heard,
    l: Vec2,
    p: &ExplorerParams,
) -> bool {
    let near = |h: &&Heard| {
        h.msg.beacon && h.source != guide.source && (h.rel - l).norm() < p.place_taken_m
    };
    if !p.taken_within_m.is_finite() {
        return heard.iter().any(|h| near(&h));
    }
    let Some(other) = heard
        .iter()
        .filter(near)
        .min_by(|a, b| (a.rel - l).norm().total_cmp(&(b.rel - l).norm()))
    else {
        mem.other = (u32::MAX, u32::MAX);
        return false;
    };
    if mem.other != (other.source, guide.source) {
        mem.other = (other.source, guide.source);
        mem.other_sum = Vec2::default();
        mem.other_n = 0;
    }
    mem.other_sum += other.rel - guide.rel;
    mem.other_n += 1;
    let apart = (mem.other_sum * (1.0 / f64::from(mem.other_n))).norm();
    if p.bridge_frontiers_only && guide.msg.rev < HOP_MAX {
        // No empty direction: the guide points on to a neighbour (the depth-first order's
        // deeper link, or redeployment's), the beacon at its place.
        return true;
    }
    let (g, o) = (guide.msg.fwd, other.msg.fwd);
    let hops_apart = g > 0 && o > 0 && o.abs_diff(g) > 1;
    apart < p.taken_within_m && !hops_apart
}

/// Where a new beacon holds itself while it climbs to the ceiling: its place
/// relative to the beacon that guided it there, as the explorer saw it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Station {
    guide: u32,
    dir: Dir,
    n_smooth: Vec2,
}

impl Station {
    /// The translation that holds the place this step: L = N + D with the guide's
    /// direction at the moment of attaching, plus the walls' part of C (a climbing
    /// robot keeps station on its relative-positioning sensor; without it, body
    /// noise drifts the new beacon during the climb).
    pub fn steer(&mut self, obs: &ExplorerObs<'_>, p: &ExplorerParams) -> Vec2 {
        let walls = wall_avoidance(obs, p);
        let Some(guide) = obs.heard.iter().find(|h| h.source == self.guide) else {
            return walls;
        };
        self.n_smooth = self.n_smooth + (guide.rel - self.n_smooth) * p.filter_alpha;
        place(self.n_smooth, self.dir, p) + walls
    }
}

/// The desired location L = N + D (Sect. 3.4.1): `dir` of the beacon at `n`, I_r along.
fn place(n: Vec2, dir: Dir, p: &ExplorerParams) -> Vec2 {
    n + unit_dir(usize::from(dir), p.directions) * p.interspace_m
}

/// An explorer with no place to go tells its neighbours a goal this far (m; sent as the
/// cap, `NO_GOAL_CM`): it gives way to every explorer that has one.
const NO_GOAL_M: f64 = 9.9;
/// The same in a message's centimetres (the 7-bit field's cap).
const NO_GOAL_CM: u8 = 127;

/// A goal distance as sent in a message (cm, capped at 127).
fn goal_cm(m: f64) -> u8 {
    Message::explorer(m).goal_cm
}

/// The forwards hop-count a new beacon starts with: one more than the beacon it came from.
pub fn next_hop(m: Message) -> u8 {
    if m.fwd == 0 || m.fwd >= HOP_MAX {
        0
    } else {
        m.fwd + 1
    }
}
