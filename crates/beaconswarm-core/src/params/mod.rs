//! The model's parameter tree: every figure of the simulation once, nested by
//! concern, with its unit, source, allowed values and meaning beside its
//! default (the `section!` tables below). Trial configs take it under `model`;
//! `beaconswarm params` prints it and docs/model.md's reference is generated
//! from it. Each part of the simulation derives what it reads from it (the
//! sensors' `SensorParams::from_model`, the paper's controllers'
//! `BeaconParams::from_model`, ...), so no figure is stated twice. The tree
//! depends on nothing else of the core.

mod profiles;
mod section;

pub use profiles::{Profile, PROFILES};
pub use section::{Domain, ParamDoc};

use section::{section, Check};
use serde::{Deserialize, Serialize};

/// The default inter-launch period (s): the paper's shortest corridor ILP and the
/// one default of every entry point.
pub const DEFAULT_ILP_S: f64 = 6.0;

section! {
    /// The simulation's clocks and its end rule.
    Sim "sim" {
        control_dt_s: f64 = 0.1, "s", "paper 3.1", Positive,
            "controller period: the robots' 10 Hz";
        physics_substeps: usize = 5, "", "assumed", AtLeastOne,
            "physics steps per control step (0.02 s: stable for the drag and PD gains)";
        finish_settle_s: f64 = 2.0, "s", "assumed (paper 3.5: 0)", NonNegative,
            "no message may change this long before a trial counts as finished (0: it ends \
             at the first tick nothing is airborne or pending, the paper's 'completion of the \
             algorithm' read literally, though hop-counts may still be changing)";
    }
}

section! {
    /// The robot's body and the air (the eye-bot).
    Body "body" {
        mass_kg: f64 = 0.5, "kg", "eye-bot", Positive, "mass";
        radius_m: f64 = 0.25, "m", "eye-bot", Positive, "body radius (a vertical cylinder)";
        height_m: f64 = 0.566, "m", "eye-bot", Positive, "body height";
        air_density: f64 = 1.205, "kg/m^3", "eye-bot (the design brief; paper App. B names rho, no value)",
            Positive, "air density rho";
        drag_area_m2: f64 = 0.2, "m^2", "eye-bot", NonNegative, "drag reference area A";
        drag_coefficient: f64 = 16.6, "", "eye-bot", NonNegative, "drag coefficient C_d";
        gravity: f64 = 9.81, "m/s^2", "physics", Positive, "gravity";
        restitution: f64 = 0.3, "", "assumed", Unit,
            "coefficient of restitution of contacts (a soft plastic frame)";
        noise_m: f64 = 0.025, "m", "paper App. B", NonNegative,
            "std of the Gaussian body noise per control step and horizontal axis";
        noise_kind: BodyNoise = BodyNoise::Position, "", "paper App. B (\"applied to the body state\")",
            Choice("position, force"),
            "how the body noise enters: position (a jump of the body state each control step, \
             App. B's text) or force (Eq. 1's noise term: a force held over the control step \
             whose displacement over that step has std noise_m, so the noise drifts the velocity)";
    }
}

section! {
    /// The building's third dimension.
    Building "building" {
        ceiling_m: f64 = 3.0, "m", "assumed", Positive,
            "ceiling height: one storey, explorers at 1.5 m pass under attached beacons";
    }
}

section! {
    /// The flight computer (App. B, Eq. 2) and the heights flown at.
    Flight "flight" {
        kp_xy: f64 = 1.5, "N/m", "assumed", NonNegative, "horizontal force per metre of T";
        kd_xy: f64 = 1.0, "N s/m", "assumed", NonNegative, "horizontal velocity damping";
        max_xy_n: f64 = 2.0, "N", "assumed", Positive,
            "largest horizontal control force: against the drag, a top speed of 1.0 m/s";
        kp_z: f64 = 4.0, "N/m", "assumed", NonNegative, "altitude proportional gain";
        kd_z: f64 = 2.0, "N s/m", "assumed", NonNegative, "altitude derivative gain";
        altitude_m: f64 = 1.5, "m", "assumed", Positive,
            "explorers' flight altitude: mid-height, clear of floor and ceiling beacons";
        hover_altitude_m: f64 = 2.4, "m", "assumed", Positive,
            "altitude at which hover-mode beacons hold, above the explorers";
    }
}

section! {
    /// Infrared distance sensors and the altimeter.
    Sensing "sensing" {
        ir_range_m: f64 = 3.5, "m", "paper 3.1", Positive,
            "infrared range S_r: a reading this long saw nothing";
        ir_std_m: f64 = 0.05, "m", "issue", NonNegative, "infrared noise (std)";
        altitude_std_m: f64 = 0.025, "m", "issue", NonNegative, "ultrasound altimeter noise (std)";
        sees_robots: bool = false, "", "assumed (real infrared sensors would)", Choice("true, false"),
            "an explorer's infrared rays also stop at other robots' bodies at its height \
             (false: walls only; robots are sensed by range and bearing)";
        rays_per_sensor: usize = 1, "", "paper 3.1 (one distance per sensor)", AtLeastOne,
            "rays each of the eight infrared sensors casts, spread evenly over its 45-degree \
             sector; it reports the nearest (3: a ring of 24, ARGoS's eye-bot proximity ring)";
        beacon_wall_samples: usize = 10, "", "assumed", AtLeastOne,
            "readings of each ray a new beacon averages where it hangs (its first second)";
    }
}

section! {
    /// The radio and its range-and-bearing sensor.
    Radio "radio" {
        range_m: f64 = 4.0, "m", "paper 3.1", Positive,
            "radio and relative-positioning range C_r (3-D distance, line of sight)";
        range_std_m: f64 = 0.17, "m", "issue", NonNegative,
            "relative range noise (std) at range_ref_m, proportional to range";
        range_ref_m: f64 = 3.0, "m", "issue", Positive, "the range the range noise was measured at";
        bearing_std_deg: f64 = 6.1, "deg", "issue", NonNegative, "relative bearing noise (std)";
        packet_loss: f64 = 0.0, "", "assumed (0: a perfect radio)", Unit,
            "probability that a message is lost, independently per receiver and tick";
    }
}

section! {
    /// Faults injected into the robots (docs/model.md, "Failures and repair").
    Faults "faults" {
        beacon_per_h: f64 = 0.0, "1/h", "assumed (0: none)", NonNegative,
            "failure rate of an attached beacon (not the base): it stops and falls to the floor";
        explorer_per_h: f64 = 0.0, "1/h", "assumed (0: none)", NonNegative,
            "failure rate of a robot in the air: it stops and falls to the floor";
        battery_spread: f64 = 0.0, "", "assumed (0: identical batteries)", NonNegative,
            "std of each robot's battery capacity relative to the nominal endurance \
             (drawn once per robot, clipped to 0.1..1.9)";
    }
}

section! {
    /// The beacon controller's rules (Figs. 2-3; docs/model.md, "Beacon rules").
    Beacon "beacon" {
        interspace_m: f64 = 3.0, "m", "paper 3.3", Positive,
            "beacon interspace I_r: where a new beacon goes (the obstacle threshold is I_r + body radius)";
        diagonal_free_m: f64 = 3.2, "m", "assumed", Positive,
            "a diagonal reading at least this long is free (open-space test)";
        detach_clearance_m: f64 = 2.0, "m", "assumed", NonNegative,
            "no explorer may be this close when a beacon detaches";
        sector_half_width_deg: f64 = 30.0, "deg", "assumed", Angle,
            "a beacon becomes the link in a direction when heard within this angle of it";
        sector_keep_deg: f64 = 40.0, "deg", "assumed", Angle,
            "a link stays while heard within this wider angle (hysteresis)";
        occupied_radius_m: f64 = 2.0, "m", "assumed", NonNegative,
            "a direction is occupied if a beacon is heard this close to where a new one would go";
        link_min_readings: u16 = 5, "", "assumed", AtLeastOne,
            "readings averaged before a beacon becomes a new link...";
        link_sure_deg: f64 = 15.0, "deg", "assumed", Angle,
            "...unless it is heard this close to the direction";
        strict_dfs: bool = true, "", "assumed (paper Fig. 2: false)", Choice("true, false"),
            "corridors searched strictly depth-first: a junction sends explorers down its first \
             unblocked branch clockwise, a branch being deployed or an empty place alike \
             (false: Fig. 2 literally, every empty direction first, then the deepest neighbour)";
        frontier_patience_ilps: f64 = f64::INFINITY, "ILPs", "paper 3.3.1 (no rule gives up)",
            NonNegativeOrInf,
            "a frontier that hears no explorer this many inter-launch periods gives its places \
             up, so a chain that ran out of robots redeploys (\"inf\": never, the paper; 10 \
             is issue 9's extension)";
        frontier_patience_min_s: f64 = 60.0, "s", "assumed", NonNegative,
            "the shortest such patience, for short inter-launch periods";
        attach_s: f64 = 0.0, "s", "assumed (the paper gives none)", NonNegative,
            "time the ceiling attachment takes once a robot is at its perch, motors on \
             (Roberts et al. 2008's mechanism; 0: the climb is all there is)";
        silence_timeout_s: f64 = 2.0, "s", "assumed (docs/model.md, failures)", NonNegative,
            "a lattice link heard nothing from this long is declared failed; until then it is \
             held with its last message (20 ticks: 30 % packet loss fakes it with p = 3e-11)";
        detach_wait_from: WaitStart = WaitStart::Eligible, "", "paper 3.3.1 (our reading)",
            Choice("eligible, phase"),
            "when the one-ILP wait before detaching starts: eligible (once every detach \
             condition holds, so a chain's beacons leave one ILP apart) or phase (on entering \
             the redeployment phase: the waits of a chain's beacons overlap)";
        redeploy_direction: RedeployDirection = RedeployDirection::Reverse, "",
            "assumed (paper Fig. 2: home)", Choice("reverse, home"),
            "where a redeploying beacon points: reverse (its highest reverse hop-count \
             neighbour while a frontier exists, else home) or home (its lowest forwards \
             hop-count neighbour, Fig. 2)";
        open_space_phase: OpenSpacePhase = OpenSpacePhase::Room, "",
            "assumed (paper 3.3.1: reverse)", Choice("room, reverse"),
            "what ends an open-space beacon's deployment phase: room (its room gradient is 0: \
             no frontier left in its room, so a room can redeploy while corridors grow) or \
             reverse (its reverse hop-count is 0: no frontier left anywhere, 3.3.1)";
        searched_rule: SearchedRule = SearchedRule::Phase, "", "assumed (paper 3.3.1: points_back)",
            Choice("phase, points_back"),
            "when a beacon records a direction as searched: phase (its link there redeploys \
             with a forwards hop-count >= ours, beacon rule 4) or points_back (the paper: a \
             deeper neighbour there points back at it, D ~ -N, stored for good; open-space \
             beacons record none)";
        detach_cue: DetachCue = DetachCue::Ilp, "", "paper 3.3.1", Choice("ilp, quiet"),
            "what a beacon that may detach waits for: ilp (one inter-launch period, the paper) \
             or quiet (until it hears no explorer at all: the adaptive launches' cue, so no \
             period is needed; docs/model.md, \"Launching by need\")";
        quiet_announce_s: f64 = 1.0, "s", "assumed (ten messages)", NonNegative,
            "quiet cue: the least time a beacon announces its redeployment phase before it \
             detaches, so that its links hear it leave and record its place as searched";
        corridor_test: CorridorTest = CorridorTest::FreeQuadrant, "",
            "assumed (paper 3.3: opposing_walls)", Choice("free_quadrant, opposing_walls"),
            "what makes a beacon an open-space one: free_quadrant (no two opposite readings \
             meet walls and two adjacent cardinals and the diagonal between are free, beacon \
             rule 3) or opposing_walls (the paper: a corridor beacon detects two opposing walls \
             closer than 3.0 m = I_r; every other beacon is in open space)";
        occupied_label: bool = true, "", "assumed (paper Fig. 3: three labels)", Choice("true, false"),
            "an empty direction where a beacon is heard near the place a new one would go is \
             labelled occupied, not empty (false: the paper's three labels, beacon, obstacle, \
             empty)";
        skip_pointing_back: bool = true, "", "assumed (paper Fig. 2: false)", Choice("true, false"),
            "a corridor beacon does not send explorers to a deeper neighbour that points back \
             at it (false: the unblocked neighbour with the highest hop-count, Fig. 2)";
        detach_needs_frontier: bool = true, "", "assumed (paper 3.3.1: false)", Choice("true, false"),
            "a redeploying beacon detaches only while a frontier exists somewhere (reverse \
             hop-count > 0, not falling) (false: the paper, every neighbour's forwards hop-count \
             lower or equal is enough)";
        repair: bool = true, "", "paper 5 (future work)", Choice("true, false"),
            "a beacon that declares a neighbour failed asks for a replacement in its place \
             (false: the place counts as searched, and what lay beyond is cut off)";
    }
}

section! {
    /// The explorer controller's rules (Fig. 4; docs/model.md, "Explorer rules").
    Explorer "explorer" {
        epsilon_m: f64 = 0.3, "m", "assumed", Any,
            "attach threshold epsilon on |T| (negative: never attach)";
        avoid_gain: f64 = 0.4, "m^2", "assumed", NonNegative,
            "collision-avoidance gain: |C| = gain (1/s - 1/range) at surface distance s";
        avoid_range_m: f64 = 1.0, "m", "assumed", Positive,
            "surface distance beyond which walls and robots do not repel";
        avoid_dz_m: f64 = 1.0, "m", "assumed", NonNegative,
            "robots whose height differs by more than this are not avoided";
        filter_alpha: f64 = 0.3, "", "assumed", Unit,
            "weight of a new reading in the smoothed nearest-beacon vector";
        lost_land_s: f64 = 10.0, "s", "assumed (the paper: inf)", NonNegativeOrInf,
            "seconds with no beacon heard before an explorer lands where it is (\"inf\": \
             never, the paper has no such rule)";
        avoid_robots: RobotAvoidance = RobotAvoidance::RangeBearing, "",
            "assumed (paper 3.4.1: rays)", Choice("range_bearing, rays"),
            "how explorers sense robots to avoid: range_bearing (the relative-positioning \
             sensor) or rays (the paper: C from the distance sensors alone, which then see \
             robots' bodies as well as walls)";
        guide_switch_margin_m: f64 = 0.5, "m", "assumed (paper 3.4.1: 0)", NonNegative,
            "another beacon becomes the guide only when heard this much nearer";
        place_taken_m: f64 = 1.5, "m", "assumed", NonNegative,
            "a place is taken if a beacon other than the guide is heard this close to it";
        attach_rule: AttachRule = AttachRule::Separate, "", "assumed (paper 3.4.1: total)",
            Choice("separate, total, total_away"),
            "when an explorer attaches: total (|T| = |L + C| <= epsilon, robots' avoidance \
             included, the paper), total_away (that, and its guide more than I_r / 2 away: \
             where D ~ -N, the paper's second sentence) or separate (|L + C_walls| <= epsilon and |C_robots| <= \
             epsilon and the guide more than I_r / 2 away: a crowd is no place for a beacon)";
        guide_commit: bool = false, "", "paper 3.4.1 (the nearest beacon)", Choice("true, false"),
            "an explorer keeps the guide that sends it to a free place until it attaches \
             there or the guide changes its direction (false: the nearest beacon, always)";
        climb_station: bool = true, "", "paper 3.2 (drift control on the beacons)",
            Choice("true, false"),
            "a new beacon holds its place N + D relative to its guide while it climbs \
             (false: no horizontal command during the climb, T = 0)";
        search_over: SearchOver = SearchOver::ReturnToBase, "", "paper 3.3.1",
            Choice("return_to_base, land_here"),
            "what an explorer does when its guide says the search is over: land_here, or \
             return_to_base (follow the beacons home and land once the base is its guide)";
        give_way: bool = false, "", "paper 3.4.1 (every explorer avoids every other)",
            Choice("true, false"),
            "an explorer farther from its goal always gives way to a nearer one (issue 9's \
             rule; false: all avoid all alike, the paper, until a standoff's timeout)";
        give_way_after_s: f64 = 10.0, "s", "assumed (explorer.lost_land_s; paper: inf)",
            NonNegativeOrInf,
            "with give_way false, an explorer held near its place this long without \
             attaching takes the way all the same (it stops avoiding explorers farther from \
             their goal): its own clock breaks a symmetric standoff (\"inf\": never)";
        hold_radius_m: f64 = 1.0, "m", "assumed (the avoidance range)", NonNegative,
            "within this of its place and not attaching, an explorer counts as holding \
             (the flight-time breakdown, and the clock of give_way_after_s)";
        via_guide: bool = false, "", "paper 3.4.1 (T = L + C: straight to the place)",
            Choice("true, false"),
            "an explorer flies to its place by way of its guide: towards the guide (N) until \
             it is within via_radius_m of the guide's segment to the place (N to N + D), then \
             to the place (false: straight to L = N + D, the paper)";
        via_radius_m: f64 = 0.3, "m", "assumed (explorer.epsilon_m: at a point)", NonNegative,
            "with via_guide, how near the segment from the guide to the place an explorer must \
             come before it flies to the place";
        keep_search_over: bool = false, "", "paper 3.3.1 (the guide's signal)",
            Choice("true, false"),
            "an explorer told by a beacon that the search is over keeps that until a guide \
             shows a frontier (reverse hop-count > 0): it flies home by the beacon with the \
             lowest forwards hop-count it hears and lands once the base is its guide (false: \
             only while its guide says so, and a beacon not yet redeploying sends it out again)";
    }
}

section! {
    /// The scanner generalisation of the paper's beacons (Sect. 5; docs/model.md,
    /// "Scanner beacons"): `stirling2010_scanner` reads these, `stirling2010` none.
    Scanner "scanner" {
        directions: usize = 16, "", "assumed (paper 5: a higher angular resolution)",
            Choice("4, 8, 16, 32"),
            "K, the labelled directions, clockwise from North 360/K degrees apart; a beacon \
             scans 2K rays (the directions and their bisectors, as the paper's eight rays are \
             the four directions and the diagonals) and sends its desired direction as one of K";
        sector_half_width_deg: f64 = 11.25, "deg", "assumed (180/K at K = 16)", Angle,
            "a beacon becomes the link in a direction when heard within this angle of it \
             (half the spacing of the directions: the sectors tile the circle; at most 180/K, \
             so set it with the directions)";
        sector_keep_deg: f64 = 15.0, "deg", "assumed (beacon.sector_keep_deg x 4/K at K = 16: 10; \
             widened to keep the hysteresis above the bearing noise)", Angle,
            "a link stays while heard within this wider angle (hysteresis)";
        link_sure_deg: f64 = 5.0, "deg", "assumed", Angle,
            "a beacon heard this close to a direction becomes its link at once";
        occupied_radius_m: f64 = 2.5, "m", "assumed", NonNegative,
            "a direction is occupied if a beacon is heard this close to where a new one would \
             go (2.5 m: the places two steps, 45 degrees, from a neighbour at K = 16 are 2.3 m \
             from it, so new beacons go at least about 67 degrees apart around a beacon)";
        guide_commit: bool = true, "", "assumed (explorer.guide_commit: false)", Choice("true, false"),
            "the scanner's explorers keep the guide that sends them to a free place until they \
             attach there or it changes its direction (explorer.guide_commit for the scanner: on \
             a network that is no lattice, a frontier's place can lie nearer a beacon the \
             frontier cannot hear, which the nearest-beacon rule then follows)";
        points_back_steps: usize = 1, "", "assumed (D ~ -N to 360/K at K = 16)", Any,
            "a neighbour's desired direction points back at a beacon (D ~ -N) when it is \
             within this many directions of the opposite one";
        bridge_gaps: bool = true, "", "assumed (paper 3.1: a radio range of 4 m; \
             explorer.place_taken_m counts every beacon)", Choice("true, false"),
            "an explorer's place counts as taken only by a beacon that could be its guide's \
             link (its offset from the guide, averaged over the explorer's readings, shorter \
             than the radio range; forwards hop-counts within one): the guide offers the place as empty, so a beacon near it is one the guide \
             cannot hear, the other end of a radio gap, and a beacon at the place links the \
             two (false: any beacon within explorer.place_taken_m takes it)";
        give_way: bool = true, "", "assumed (explorer.give_way: false, the paper's; issue 9's \
             rule)", Choice("true, false"),
            "the scanner's explorers give way to one nearer its goal (explorer.give_way for \
             the scanner): with every explorer avoiding every other alike, the queue behind \
             the first explorer at a corridor's frontier pushes it past its place and out of \
             radio range, and it lands lost, a robot the chain then lacks";
        via_guide: bool = false, "", "assumed (explorer.via_guide: false, the paper's)",
            Choice("true, false"),
            "the scanner's explorers fly to their place by way of their guide \
             (explorer.via_guide for the scanner)";
        keep_search_over: bool = false, "", "assumed (explorer.keep_search_over: false, the paper's)",
            Choice("true, false"),
            "the scanner's explorers keep a search-over signal until a guide shows a frontier \
             (explorer.keep_search_over for the scanner)";
        path_fits: bool = false, "", "assumed (paper 3.3.1, rule 1: a robot fits at I_r)",
            Choice("true, false"),
            "a direction is a place only if no wall the scan met lies within a body radius of \
             the way there, the segment from the beacon to the place (false: of the place \
             alone): a body must pass, and the new beacon's radio link back runs along it";
        bridge_frontiers_only: bool = false, "", "assumed (scanner.bridge_gaps: the bridge for \
             every guide)", Choice("true, false"),
            "with bridge_gaps, the bridge only for a guide that is a frontier (its reverse \
             hop-count the maximum): one that is not has no empty direction, its direction points \
             on to a neighbour, and any beacon within explorer.place_taken_m of the place takes \
             it, whatever its hop-count (the scanner's links are one per sector, not mutual, so \
             a link's hop-count can be two more than the guide's: attaching there stacks a \
             beacon on it; false: the bridge for every guide)";
        over_without_frontier: bool = false, "", "assumed (paper 3.3.1: the search is over \
             when a redeploying beacon says so)", Choice("true, false"),
            "with keep_search_over, an explorer that hears beacons but none with a reverse \
             hop-count above 0 (no frontier in any heard beacon's network) takes the search as \
             over, as if a beacon had said so (false: only a redeploying beacon's signal): a \
             beacon with a deeper branch never enters redeployment, and with no frontier left \
             no beacon detaches, so near the base no beacon ever says so";
        attach_clear: bool = false, "", "assumed (paper 3.4.1: the attach test alone)",
            Choice("true, false"),
            "an explorer does not attach while it hears a beacon within a body diameter \
             (2 body.radius_m, horizontally) of it: two bodies cannot hang there, and a beacon \
             hung beside another is a stack (false: the attach test alone)";
        path_between_rays: bool = false, "", "assumed (scanner.path_fits: the rays' hit points \
             alone)", Choice("true, false"),
            "with path_fits, a wall a scan ray met counts as reaching half-way to the next ray \
             on either side at that range (the scan cannot tell where between two rays a wall \
             ends, and a door's jamb ends there): the way to a place must clear those points \
             by a body radius as well";
        over_still_land_s: f64 = f64::INFINITY, "s", "assumed (explorer.lost_land_s: 10 s)",
            NonNegativeOrInf,
            "an explorer that knows the search is over and has held still this long (its \
             guide's reading within a body diameter of where it was) lands where it is: nothing is left to \
             fill, and one held at a field's minimum under its guide would fly until its \
             battery is spent (infinite: it flies on)";
    }
}

section! {
    /// The random-walk baseline (`control/random_walk.rs`): explorers fly straight,
    /// turn at random on walls and robots, attach where no beacon is heard within I_r.
    RandomWalk "random_walk" {
        speed_m: f64 = 1.0, "m", "assumed", Positive,
            "|T| of straight flight: the flight computer's top speed (1.0 m/s) is reached at 1.33 m";
        turn_clearance_m: f64 = 0.5, "m", "assumed", NonNegative,
            "surface distance to a wall or robot ahead at which the explorer turns";
        min_flight_s: f64 = 2.0, "s", "assumed", NonNegative,
            "flight before a robot may attach (it must leave the base first)";
    }
}

section! {
    /// The potential-field baseline (`control/potential_field.rs`; Howard, Mataric &
    /// Sukhatme 2002b): every robot is pushed away from walls and robots, 1/r^2.
    PotentialField "potential_field" {
        wall_gain_m3: f64 = 1.0, "m^3", "assumed", NonNegative,
            "wall push k in T = k / d^2 per infrared ray reading d (1 m of T at 1 m)";
        robot_gain_m3: f64 = 1.0, "m^3", "assumed", NonNegative,
            "robot push k in T = k / r^2 per robot heard at range r";
        max_t_m: f64 = 2.0, "m", "assumed", Positive,
            "largest |T| (the flight computer saturates at 1.33 m anyway)";
    }
}

section! {
    /// The power model (App. C) and the battery.
    Energy "energy" {
        motors_w: f64 = 110.0, "W", "issue (paper App. C)", NonNegative, "motors while airborne";
        ground_electronics_w: f64 = 0.5, "W", "issue (paper App. C)", NonNegative,
            "electronics on the ground (waiting or landed)";
        beacon_electronics_w: f64 = 5.0, "W", "issue (paper App. C)", NonNegative,
            "electronics of a beacon";
        flying_electronics_w: f64 = 10.0, "W", "issue (paper App. C)", NonNegative,
            "electronics in flight";
        endurance_s: f64 = 900.0, "s", "paper 1 (10-15 minutes)", Positive,
            "flight one battery charge gives, all sorties together; then the explorer lands";
    }
}

section! {
    /// The coverage metric: whose cameras see, how far, on what raster.
    Coverage "coverage" {
        cameras: Cameras = Cameras::Beacons, "", "paper 3.5", Choice("beacons, all"),
            "whose downward cameras count: beacons (the paper) or every robot in the air too";
        camera_radius_m: f64 = 3.5, "m", "assumed (S_r)", Positive,
            "radius of a camera's disc on the floor, blocked by walls";
        raster_m: f64 = 0.5, "m", "assumed", Positive, "side of a coverage raster square";
    }
}

section! {
    /// When the robots take off.
    Launch "launch" {
        clear_radius_m: f64 = 0.0, "m", "assumed (0: off)", NonNegative,
            "a robot takes off only when no robot in the air is this close to the take-off \
             spot below the base (congestion at the base; 0: robots rise through each other's \
             spot unchecked, as before)";
        policy: LaunchPolicy = LaunchPolicy::Staggered, "", "paper 3.4.1",
            Choice("staggered, all_at_once, one_at_a_time, density, demand, gated, bench_scatter"),
            "staggered: robot i at i x ILP; all_at_once: every robot at 0 s; \
             one_at_a_time: a robot once the one before has attached or landed; \
             density: the next robot once the base hears fewer than density_k explorers; \
             demand: the next robot once a frontier's request reaches the base; gated: the \
             next robot once the base hears fewer than gated_k explorers and a request reaches \
             it that only the asking frontier holds back (docs/model.md, \"Launching by \
             need\"); bench_scatter: the benchmark workload (docs/performance.md)";
        density_k: u16 = 1, "explorers", "assumed (paper 5: perceived robot density)", AtLeastOne,
            "density: the next robot takes off once the base beacon hears fewer than this many \
             explorers (1: none in its radio range)";
        demand_k: u16 = 1, "explorers", "assumed (issue 25: no explorer already on its way)",
            AtLeastOne,
            "demand: a frontier asks, and a beacon passes a deeper frontier's request on towards \
             the base, only while it hears fewer than this many explorers (1: any explorer heard \
             on the way holds the request)";
        gated_k: u16 = 1, "explorers", "assumed (issue 25's census)", AtLeastOne,
            "gated: the next robot takes off once the base hears fewer than this many \
             explorers and a frontier's request reaches it (a frontier asks while it hears no \
             explorer; beacons on the way relay the request whatever they hear)";
        crowd_k: u16 = 0, "explorers", "assumed (issue 25's jams; 0: off)", NonNegative,
            "a beacon that hears at least this many explorers sends a hold, which beacons pass \
             on towards the base as they pass a request; under density, demand and gated the \
             base releases no robot while it holds, and under any policy the base's hold, \
             echoed outwards, keeps every beacon from detaching (0: no hold, as before)";
        spot_m: f64 = 1.0, "m", "assumed (twice the body's diameter)", NonNegative,
            "density and demand: the base releases a robot only when it hears no explorer within \
             this horizontal distance of the take-off spot below it (the last one has climbed \
             out of the way)";
    }
}

/// Whose cameras count towards coverage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Cameras {
    /// Attached beacons' cameras (the paper's measure).
    Beacons,
    /// Every robot's camera, in the air or attached (for algorithms without beacons).
    All,
}

/// When the robots take off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LaunchPolicy {
    /// Robot i launches at i x ILP (the paper's temporal incremental deployment).
    Staggered,
    /// Every robot launches at once (an inter-launch period of 0 for the take-offs;
    /// beacons still wait the ILP before they detach).
    AllAtOnce,
    /// The next robot launches only once the one before has attached (or landed):
    /// the incremental deployment of Howard, Mataric & Sukhatme (2002a).
    OneAtATime,
    /// The next robot launches once the base beacon hears fewer than `density_k`
    /// explorers (the paper's Sect. 5: perceived robot density).
    Density,
    /// The next robot launches once a frontier's request (the message's demand bit,
    /// relayed by the beacons) reaches the base: a frontier asks and no explorer is on
    /// its way (`demand_k`).
    Demand,
    /// Density at the base (`gated_k`), gated by a frontier's request that only the
    /// asking frontier holds back (it hears an explorer coming).
    Gated,
    /// The benchmark workload, not a search: every robot airborne at once over a
    /// random free cell, explorers that never attach or land, run to the time cap.
    BenchScatter,
}

/// When an explorer attaches (Sect. 3.4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AttachRule {
    /// |L + C_walls| <= epsilon, |C_robots| <= epsilon and the guide beyond I_r / 2.
    Separate,
    /// |T| = |L + C| <= epsilon: the paper's rule, robots' avoidance included.
    Total,
    /// |T| <= epsilon with the guide beyond I_r / 2: the paper's "D ~ -N" as a condition.
    TotalAway,
}

/// What an explorer does once its guide says the search is over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchOver {
    /// Land where it is.
    LandHere,
    /// Follow the beacons home and land once the base is its guide (Sect. 3.3.1).
    ReturnToBase,
}

/// What a beacon that may detach waits for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DetachCue {
    /// One inter-launch period (Sect. 3.3.1).
    Ilp,
    /// Until it hears no explorer (the adaptive launches' cue).
    Quiet,
}

/// When a redeploying beacon's one-ILP wait before detaching starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaitStart {
    /// Once every detach condition holds (a chain's beacons leave one ILP apart).
    Eligible,
    /// On entering the redeployment phase (a chain's waits overlap).
    Phase,
}

/// What ends an open-space beacon's deployment phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OpenSpacePhase {
    /// Its room gradient is 0: its room has no frontier left (beacon rule 8).
    Room,
    /// Its reverse hop-count is 0: no frontier is left anywhere (3.3.1).
    Reverse,
}

/// When a beacon records a direction as searched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchedRule {
    /// Its link there redeploys with a forwards hop-count >= ours (beacon rule 4).
    Phase,
    /// A deeper neighbour there points back at it (Fig. 3), stored for good.
    PointsBack,
}

/// What makes a beacon a corridor or an open-space beacon.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CorridorTest {
    /// Open space iff some quadrant is free and no opposite pair meets walls (rule 3).
    FreeQuadrant,
    /// Corridor iff two opposite readings are closer than 3.0 m (paper 3.3).
    OpposingWalls,
}

/// How explorers sense the robots they avoid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotAvoidance {
    /// By the relative-positioning sensor (range and bearing).
    RangeBearing,
    /// By the distance sensors, which see robots' bodies (paper 3.4.1).
    Rays,
}

/// How the body noise enters the dynamics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyNoise {
    /// A jump of the body's position each control step.
    Position,
    /// A force held over each control step (Eq. 1's noise term).
    Force,
}

/// Where a redeploying beacon points explorers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RedeployDirection {
    /// Its highest reverse hop-count neighbour while a frontier exists, else home.
    Reverse,
    /// Its lowest forwards hop-count neighbour (Fig. 2).
    Home,
}

/// Every model figure of a trial; `Default` gives the documented defaults.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelParams {
    pub sim: Sim,
    pub body: Body,
    pub building: Building,
    pub flight: Flight,
    pub sensing: Sensing,
    pub radio: Radio,
    pub beacon: Beacon,
    pub explorer: Explorer,
    pub scanner: Scanner,
    pub random_walk: RandomWalk,
    pub potential_field: PotentialField,
    pub energy: Energy,
    pub coverage: Coverage,
    pub launch: Launch,
    pub faults: Faults,
}

impl ModelParams {
    /// Every parameter's documentation, sections in order, as (section key, doc).
    pub fn docs() -> Vec<(&'static str, &'static ParamDoc)> {
        let sections: [(&str, &[ParamDoc]); 15] = [
            (Sim::KEY, Sim::DOCS),
            (Body::KEY, Body::DOCS),
            (Building::KEY, Building::DOCS),
            (Flight::KEY, Flight::DOCS),
            (Sensing::KEY, Sensing::DOCS),
            (Radio::KEY, Radio::DOCS),
            (Beacon::KEY, Beacon::DOCS),
            (Explorer::KEY, Explorer::DOCS),
            (Scanner::KEY, Scanner::DOCS),
            (RandomWalk::KEY, RandomWalk::DOCS),
            (PotentialField::KEY, PotentialField::DOCS),
            (Energy::KEY, Energy::DOCS),
            (Coverage::KEY, Coverage::DOCS),
            (Launch::KEY, Launch::DOCS),
            (Faults::KEY, Faults::DOCS),
        ];
        sections
            .into_iter()
            .flat_map(|(key, docs)| docs.iter().map(move |d| (key, d)))
            .collect()
    }

    /// Refuses values outside their allowed range, naming the key path (`model.x.y`).
    pub fn check(&self) -> Result<(), String> {
        self.sim.check()?;
        self.body.check()?;
        self.building.check()?;
        self.flight.check()?;
        self.sensing.check()?;
        self.radio.check()?;
        self.beacon.check()?;
        self.explorer.check()?;
        self.scanner.check()?;
        self.random_walk.check()?;
        self.potential_field.check()?;
        self.energy.check()?;
        self.coverage.check()?;
        self.launch.check()?;
        self.faults.check()?;
        self.check_geometry()
    }

    /// Relations between figures that no single value's range can state.
    fn check_geometry(&self) -> Result<(), String> {
        let (b, f) = (&self.body, &self.flight);
        let top = self.building.ceiling_m - b.height_m / 2.0;
        for (key, z) in [
            ("altitude_m", f.altitude_m),
            ("hover_altitude_m", f.hover_altitude_m),
        ] {
            if !(b.height_m / 2.0..=top).contains(&z) {
                return Err(format!(
                    "model.flight.{key} = {z}: must lie between half the body's height ({}) \
                     and the ceiling less half of it ({top})",
                    b.height_m / 2.0
                ));
            }
        }
        if self.beacon.sector_keep_deg < self.beacon.sector_half_width_deg {
            return Err(format!(
                "model.beacon.sector_keep_deg = {}: must be at least sector_half_width_deg ({})",
                self.beacon.sector_keep_deg, self.beacon.sector_half_width_deg
            ));
        }
        if ![4, 8, 16, 32].contains(&self.scanner.directions) {
            return Err(format!(
                "model.scanner.directions = {}: must be one of 4, 8, 16, 32",
                self.scanner.directions
            ));
        }
        // The sectors tile the circle at most (docs/model.md, "Scanner beacons"): a wider
        // one, left at K = 16's figure with more directions, keeps links a step or more off
        // their bearing and sends explorers where the neighbour is not.
        let tile = 180.0 / self.scanner.directions as f64;
        if self.scanner.sector_half_width_deg > tile + 1e-9 {
            return Err(format!(
                "model.scanner.sector_half_width_deg = {}: with scanner.directions = {} the \
                 sectors would overlap: must be at most 180/K = {tile} (set the scanner's \
                 sector angles with its directions)",
                self.scanner.sector_half_width_deg, self.scanner.directions
            ));
        }
        if self.scanner.sector_keep_deg < self.scanner.sector_half_width_deg {
            return Err(format!(
                "model.scanner.sector_keep_deg = {}: must be at least sector_half_width_deg ({})",
                self.scanner.sector_keep_deg, self.scanner.sector_half_width_deg
            ));
        }
        Ok(())
    }

    /// The parameter reference as JSON: one entry per parameter, with its default.
    pub fn reference_json() -> String {
        let defaults = serde_json::to_value(ModelParams::default()).unwrap_or_default();
        let entries: Vec<serde_json::Value> = Self::docs()
            .into_iter()
            .map(|(section, d)| {
                serde_json::json!({
                    "key": format!("model.{section}.{}", d.key),
                    "default": defaults[section][d.key],
                    "unit": d.unit,
                    "source": d.source,
                    "allowed": d.domain.describe(),
                    "meaning": d.doc,
                })
            })
            .collect();
        serde_json::to_string(&entries).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_is_documented_once() {
        let value = serde_json::to_value(ModelParams::default()).unwrap();
        let mut leaves: Vec<String> = Vec::new();
        for (section, fields) in value.as_object().unwrap() {
            for key in fields.as_object().unwrap().keys() {
                leaves.push(format!("{section}.{key}"));
            }
        }
        let mut documented: Vec<String> = ModelParams::docs()
            .iter()
            .map(|(s, d)| format!("{s}.{}", d.key))
            .collect();
        leaves.sort();
        documented.sort();
        assert_eq!(leaves, documented);
    }

    #[test]
    fn defaults_pass_their_own_checks_and_bad_values_are_named() {
        ModelParams::default().check().unwrap();
        let mut m = ModelParams::default();
        m.radio.range_m = -1.0;
        assert!(m.check().unwrap_err().starts_with("model.radio.range_m"));
        let mut m = ModelParams::default();
        m.flight.altitude_m = 3.5;
        assert!(m
            .check()
            .unwrap_err()
            .starts_with("model.flight.altitude_m"));
    }

    #[test]
    fn scanner_sectors_may_not_overlap() {
        let mut m = ModelParams::default();
        m.scanner.directions = 32;
        let err = m.check().unwrap_err();
        assert!(
            err.starts_with("model.scanner.sector_half_width_deg = 11.25") && err.contains("5.625"),
            "{err}"
        );
        m.scanner.sector_half_width_deg = 5.625;
        m.scanner.sector_keep_deg = 7.5;
        m.check().unwrap();
        // Fewer directions leave gaps between the sectors, as the cardinal 30 degrees do.
        let mut m = ModelParams::default();
        m.scanner.directions = 8;
        m.check().unwrap();
    }

    #[test]
    fn a_partial_tree_keeps_the_other_defaults() {
        let m: ModelParams = serde_json::from_str(r#"{"radio": {"range_m": 5}}"#).unwrap();
        assert_eq!(m.radio.range_m, 5.0);
        assert_eq!(m.radio.bearing_std_deg, 6.1);
        assert_eq!(m.body, Body::default());
    }
}
