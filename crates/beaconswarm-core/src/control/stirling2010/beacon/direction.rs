//! Where a beacon points explorers (Fig. 2) and the hop-count gradients it relays.

use super::{BeaconMemory, BeaconParams, Label};
use crate::control::message::{Dir, Message, HOP_MAX};

/// The labelled beacon direction whose message maximises `key`; ties go clockwise from North.
pub(super) fn best_dir<const K: usize>(
    labels: &[Label; K],
    allowed: impl Fn(usize) -> bool,
    key: impl Fn(&Message) -> i32,
) -> Option<Dir> {
    let mut best: Option<(i32, Dir)> = None;
    for (d, label) in labels.iter().enumerate() {
        if let Label::Beacon(link) = *label {
            let v = key(&link.msg);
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
pub(super) fn lattice<'a, const K: usize>(
    labels: &'a [Label; K],
) -> impl Iterator<Item = Message> + 'a {
    labels.iter().filter_map(move |l| match *l {
        Label::Beacon(link) => Some(link.msg),
        _ => None,
    })
}

/// Forwards hop-count from the neighbours: the smallest known plus one (the base: 1).
/// A beacon cut off from the base takes only a route shorter than the one it lost,
/// until `hold_s` has passed (its own deeper neighbours still repeat the old one).
pub(super) fn forwards<const K: usize>(
    mem: &mut BeaconMemory<K>,
    links: impl Iterator<Item = Message>,
    dt: f64,
    hold_s: f64,
) -> u8 {
    if mem.is_base {
        return 1;
    }
    let lost = mem.lost_fwd;
    let shortest = if lost > 0 {
        mem.cut_off_s += dt;
        let shortest = links
            .filter(|m| m.fwd > 0 && m.fwd < lost)
            .map(|m| m.fwd)
            .min();
        if shortest.is_some() || mem.cut_off_s + 1e-9 >= hold_s {
            mem.lost_fwd = 0;
        }
        shortest
    } else {
        links.filter(|m| m.fwd > 0).map(|m| m.fwd).min()
    };
    match shortest {
        Some(m) if m < HOP_MAX - 1 => m + 1,
        _ => 0,
    }
}

/// A relayed maximum-minus-one gradient, or `max` at a source.
pub(super) fn relay_max(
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

/// Whether desired direction `dir` (of `k`), sent by the neighbour in our direction `d`,
/// points back at us (D ~ -N): within `steps` directions of the opposite of `d`
/// (0: exactly the opposite, `(d + 2) % 4` at k = 4).
pub(super) fn points_back(dir: Dir, d: usize, k: usize, steps: usize) -> bool {
    let off = (usize::from(dir) + k - (d + k / 2) % k) % k;
    off.min(k - off) <= steps
}

/// Whether a neighbour sending `m` lies deeper than forwards hop-count `fwd`: higher,
/// or unknown (0).
fn deeper_than(m: &Message, fwd: u8) -> bool {
    m.fwd == 0 || m.fwd > fwd
}

/// Whether an unblocked neighbour lies deeper (higher or unknown forwards hop-count).
pub(super) fn has_deeper_unblocked<const K: usize>(
    mem: &BeaconMemory<K>,
    labels: &[Label; K],
    blocked: &impl Fn(usize) -> bool,
) -> bool {
    labels.iter().enumerate().any(|(d, l)| match *l {
        Label::Beacon(link) => !blocked(d) && deeper_than(&link.msg, mem.fwd),
        _ => false,
    })
}

/// Whether the link in direction `d` is deeper and points back at us (D ~ -N, Fig. 3):
/// explorers sent there would be sent straight back. A corridor beacon does not send
/// explorers that way (a room beside a corridor, steering by the reverse gradient,
/// points at the door beacon while the door beacon, steering by the forwards one,
/// points into the room: explorers crowd the door for ever).
/// Always false with `skip_pointing_back` off (`beacon.skip_pointing_back`: Fig. 2's rule).
pub(super) fn deeper_points_back<const K: usize>(
    mem: &BeaconMemory<K>,
    labels: &[Label; K],
    d: usize,
    p: &BeaconParams,
) -> bool {
    if !p.skip_pointing_back {
        return false;
    }
    let steps = p.points_back_steps;
    match labels[d] {
        Label::Beacon(link) => {
            let m = link.msg;
            points_back(m.dir, d, K, steps) && deeper_than(&m, mem.fwd)
        }
        _ => false,
    }
}

/// The desired direction for the phase (Fig. 2), or `None` to keep the last one.
pub(super) fn choose_direction<const K: usize>(
    mem: &BeaconMemory<K>,
    labels: &[Label; K],
    empty: Option<usize>,
    blocked: &impl Fn(usize) -> bool,
    p: &BeaconParams,
) -> Option<Dir> {
    let unknown_deepest = |m: &Message| if m.fwd == 0 { 128 } else { m.fwd as i32 };
    if !mem.redeploying {
        // A failed neighbour's place first: what lies beyond it is cut off.
        if let Some(d) = (0..K).find(|&d| mem.gap[d] && mem.empty[d]) {
            return Some(d as Dir);
        }
        if p.strict_dfs && !mem.open_space {
            let onward = |d: usize| match labels[d] {
                Label::Empty => mem.empty[d],
                Label::Beacon(link) => {
                    // Knowing no depth of its own (cut off from the base), a beacon
                    // calls no neighbour deeper: two such, each sending explorers to
                    // the other unless it points back, flip their directions for ever.
                    let deeper = mem.fwd > 0 && deeper_than(&link.msg, mem.fwd);
                    deeper && !blocked(d) && !deeper_points_back(mem, labels, d, p)
                }
                _ => false,
            };
            if let Some(d) = (0..K).find(|&d| onward(d)) {
                return Some(d as Dir);
            }
        }
        if let Some(d) = empty {
            return Some(d as Dir);
        }
        let deploy = if mem.open_space {
            best_dir(labels, |d| !blocked(d), |m| m.rev as i32)
        } else {
            let sends_back = |d: usize| deeper_points_back(mem, labels, d, p);
            best_dir(labels, |d| !blocked(d) && !sends_back(d), unknown_deepest)
        };
        if deploy.is_some() {
            return deploy;
        }
    }
    if mem.rev > 0 && !p.redeploy_home {
        return best_dir(labels, |_| true, |m| m.rev as i32);
    }
    best_dir(
        labels,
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
