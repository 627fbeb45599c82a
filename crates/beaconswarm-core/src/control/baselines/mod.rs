//! Baselines to measure the paper's algorithm against (docs/model.md, "Baselines"):
//! an uninformed random walk that leaves beacons behind, and potential-field
//! dispersion that keeps every robot flying. Both are [`Algorithm`]s, picked by
//! name like the paper's; the other baselines are launch policies of the paper's
//! algorithm (`trial/launch.rs`).

pub mod potential_field;
pub mod random_walk;

use super::{Heard, Message, Relay};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A beacon that only says it is there (forwards hop-count 1: no gradient).
fn still_beacon() -> Relay {
    Relay {
        msg: beacon_message(),
        detach: false,
        pending: false,
        detach_wait: false,
        gave_up: false,
        lost: None,
    }
}

/// The message of a baseline's beacon.
fn beacon_message() -> Message {
    Message {
        beacon: true,
        fwd: 1,
        ..Message::default()
    }
}

/// A robot's own random stream, seeded from the noise of its first readings (as a
/// real robot seeds its generator from sensor noise): deterministic for a given
/// trial seed, different for every robot and sortie, and no global state.
fn seeded_by_noise(dist: &[f64; 8], heard: &[Heard], flown_s: f64) -> ChaCha8Rng {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325; // FNV-1a over the readings' bits
    let bits = dist
        .iter()
        .map(|d| d.to_bits())
        .chain(
            heard
                .iter()
                .flat_map(|r| [r.rel.x.to_bits(), r.rel.y.to_bits()]),
        )
        .chain([flown_s.to_bits()]);
    for b in bits {
        h = (h ^ b).wrapping_mul(0x0100_0000_01b3);
    }
    ChaCha8Rng::seed_from_u64(h)
}
