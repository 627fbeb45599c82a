//! The 3-byte message every robot broadcasts at 10 Hz (Sect. 3.1: 240 bit/s).
//!
//! Bits: role 1 | phase 1 | direction 2 | forwards 7 | reverse 7 | room reverse 6 = 24,
//! and one documented extra bit, the demand launch's request (bit 24), which is 0 under
//! every other launch policy: their messages stay within the paper's 3 bytes. The crowd
//! hold of the cue launches (`launch.crowd_k`, off by default) is bit 28, and its echo
//! outwards from the base, which holds every detach, bit 29.
//! The scanner's desired direction, one of K (docs/model.md, "Scanner beacons"), sends
//! its bits above 2 in bits 25-27 (log2 K bits in all: 4 at K = 16); a cardinal
//! direction leaves them 0.

/// A direction, clockwise from North: of four, 0 N, 1 E, 2 S, 3 W; of K (the scanner),
/// 360/K degrees apart.
pub type Dir = u8;

/// What a robot tells its radio neighbours.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Message {
    /// True for a beacon, false for an explorer (explorers send only this).
    pub beacon: bool,
    /// True when the beacon is in its redeployment phase.
    pub redeploying: bool,
    /// The beacon's desired direction.
    pub dir: Dir,
    /// Forwards hop-count: 1 at the base, 0 = unknown (7 bits).
    pub fwd: u8,
    /// Reverse hop-count: 127 at a frontier, 0 = no frontier (7 bits).
    pub rev: u8,
    /// Room reverse hop-count: relayed by open-space beacons only, 63 at an open-space frontier (6 bits).
    pub room_rev: u8,
    /// An explorer's distance to its goal in centimetres, capped at 127; sent in the
    /// forwards hop-count's bits (an explorer has none). Nearer explorers have way.
    pub goal_cm: u8,
    /// The demand launch's request (the 25th bit): this beacon, or a deeper one whose
    /// request it relays, asks for a robot and no explorer is heard on the way.
    pub demand: bool,
    /// The crowd hold (bit 28, `launch.crowd_k`): this beacon, or a deeper one whose hold
    /// it passes on, hears a crowd of explorers; the base launches no robot meanwhile.
    pub crowd: bool,
    /// The crowd hold passed outwards (bit 29): the base, or a shallower beacon whose hold
    /// this one passes on, holds a crowd; no beacon detaches meanwhile.
    pub held: bool,
}

/// The largest forwards or reverse hop-count (7 bits).
pub const HOP_MAX: u8 = 127;
/// The largest room reverse hop-count (6 bits).
pub const ROOM_HOP_MAX: u8 = 63;

impl Message {
    /// An explorer's message: "I am an explorer".
    pub const EXPLORER: Message = Message {
        beacon: false,
        redeploying: false,
        dir: 0,
        fwd: 0,
        rev: 0,
        room_rev: 0,
        goal_cm: 127,
        demand: false,
        crowd: false,
        held: false,
    };

    /// An explorer's message with its distance to its goal (m).
    pub fn explorer(goal_m: f64) -> Message {
        Message {
            goal_cm: (goal_m * 100.0).round().clamp(0.0, 127.0) as u8,
            ..Message::EXPLORER
        }
    }

    /// The message as the bits sent over the radio: 24, or 25 with a request.
    pub fn pack(self) -> u32 {
        (self.beacon as u32)
            | (self.redeploying as u32) << 1
            | ((self.dir & 3) as u32) << 2
            | ((if self.beacon { self.fwd } else { self.goal_cm } & 0x7f) as u32) << 4
            | ((self.rev & 0x7f) as u32) << 11
            | ((self.room_rev & 0x3f) as u32) << 18
            | (self.demand as u32) << 24
            | ((self.dir >> 2 & 7) as u32) << 25
            | (self.crowd as u32) << 28
            | (self.held as u32) << 29
    }

    /// The message the 24 bits carry.
    pub fn unpack(bits: u32) -> Message {
        let beacon = bits & 1 != 0;
        let hop = (bits >> 4 & 0x7f) as u8;
        Message {
            beacon,
            redeploying: bits >> 1 & 1 != 0,
            dir: (bits >> 2 & 3 | (bits >> 25 & 7) << 2) as u8,
            fwd: if beacon { hop } else { 0 },
            rev: (bits >> 11 & 0x7f) as u8,
            room_rev: (bits >> 18 & 0x3f) as u8,
            goal_cm: if beacon { 0 } else { hop },
            demand: bits >> 24 & 1 != 0,
            crowd: bits >> 28 & 1 != 0,
            held: bits >> 29 & 1 != 0,
        }
    }

    /// The base beacon's "search over: land here" signal (forwards 1, redeploying, no frontier).
    pub fn says_land_here(self) -> bool {
        self.says_search_over() && self.fwd == 1
    }

    /// Any beacon's "search over" (redeploying, and no frontier left in its network:
    /// nothing will detach or be filled any more).
    pub fn says_search_over(self) -> bool {
        self.beacon && self.redeploying && self.rev == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_fit_in_three_bytes_and_round_trip() {
        let m = Message {
            beacon: true,
            redeploying: true,
            dir: 3,
            fwd: 127,
            rev: 127,
            room_rev: 63,
            goal_cm: 0,
            demand: false,
            crowd: false,
            held: false,
        };
        assert!(m.pack() < 1 << 24, "without a request: the paper's 3 bytes");
        assert_eq!(Message::unpack(m.pack()), m);
        let asking = Message { demand: true, ..m };
        assert!(asking.pack() < 1 << 25, "a request is the one extra bit");
        assert!(asking.pack() >= 1 << 24);
        assert_eq!(Message::unpack(asking.pack()), asking);
        let m = Message {
            beacon: true,
            redeploying: false,
            dir: 1,
            fwd: 5,
            rev: 120,
            room_rev: 7,
            goal_cm: 0,
            demand: false,
            crowd: false,
            held: false,
        };
        assert_eq!(Message::unpack(m.pack()), m);
        let scan = Message { dir: 13, ..m };
        assert_eq!(
            Message::unpack(scan.pack()),
            scan,
            "a direction of 16 round-trips"
        );
        assert!(scan.pack() < 1 << 28);
        let holding = Message {
            crowd: true,
            held: true,
            ..m
        };
        assert_eq!(Message::unpack(holding.pack()), holding);
        assert_eq!(
            holding.pack() >> 28,
            0b11,
            "the hold and its echo: bits 28, 29"
        );
        let e = Message::explorer(0.42);
        assert_eq!(Message::unpack(e.pack()), e);
        assert_eq!(e.goal_cm, 42);
    }
}
