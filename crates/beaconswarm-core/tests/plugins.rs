//! A controller pair added from outside the core, through the registry alone:
//! the trial, the JSON entry point and the coverage observer run it unchanged.

use beaconswarm_core::api;
use beaconswarm_core::control::{Algorithm, BeaconObs, Explore, ExplorerObs, Message, Relay};
use beaconswarm_core::geom::Vec2;
use beaconswarm_core::params::ModelParams;
use beaconswarm_core::trial::registry;

/// Explorers fly east, away from walls a little, for `FLY_S` seconds of flight,
/// then land; beacons only say they are there. Nobody ever attaches.
struct FlyEast;

const FLY_S: f64 = 20.0;

impl Algorithm for FlyEast {
    type Explorer = ();
    type Beacon = ();

    fn new(_: &ModelParams, _: f64) -> Self {
        FlyEast
    }
    fn explorer(&self) {}
    fn base(&self) {}

    fn explore(&self, _: &mut (), obs: &ExplorerObs<'_>) -> Explore<()> {
        if obs.flown_s > FLY_S {
            return Explore::Land { spent: false };
        }
        // Steer off the side walls: the north and south rays (0 and 4).
        let side = (obs.dist[4] - obs.dist[0]) * 0.5;
        Explore::Fly {
            t: Vec2::new(1.0, side),
            msg: Message::EXPLORER,
        }
    }

    fn relay(&self, _: &mut (), _: &BeaconObs<'_>) -> Relay {
        Relay {
            msg: Message {
                beacon: true,
                fwd: 1,
                ..Message::default()
            },
            detach: false,
            pending: false,
            detach_wait: false,
            gave_up: false,
            lost: None,
        }
    }

    fn message(&self, _: &()) -> Message {
        Message::default()
    }
}

fn trial_json(algorithm: &str, cameras: &str) -> String {
    let map = format!("{w}\n#B{c}#\n{w}\n", w = "#".repeat(22), c = ".".repeat(19));
    serde_json::json!({
        "map": map, "robots": 3, "ilp_s": 2.0, "seed": 5, "time_cap_s": 120.0,
        "algorithm": algorithm,
        "model": {"coverage": {"cameras": cameras}},
    })
    .to_string()
}

fn run(algorithm: &str, cameras: &str) -> serde_json::Value {
    let out = api::run_trial(&trial_json(algorithm, cameras)).expect("trial runs");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn a_registered_controller_runs_and_is_measured_by_every_camera() {
    registry::register::<FlyEast>("fly_east");
    assert!(registry::names().contains(&"fly_east".to_string()));
    let all = run("fly_east", "all");
    assert_eq!(all["algorithm"], "fly_east");
    assert_eq!(all["end_reason"], "finished", "everyone landed: {all}");
    assert_eq!(all["landed"], 3);
    assert_eq!(all["beacons_final"], 1, "only the base");
    // 20 s of flight at up to 1 m/s east of the base: the cameras saw well past
    // the base's own disc (3.5 m of a 57 m corridor).
    let beacons_only = run("fly_east", "beacons");
    let base_only = beacons_only["coverage"].as_f64().unwrap();
    let flown = all["coverage"].as_f64().unwrap();
    assert!(base_only < 0.15, "the base alone sees {base_only}");
    assert!(flown > base_only + 0.15, "cameras in the air saw {flown}");
    // Flight time is the three robots' 20 s each, plus take-off and landing.
    let flight = all["flight_time_s"].as_f64().unwrap();
    assert!((60.0..80.0).contains(&flight), "flight time {flight}");
}

#[test]
fn an_unknown_algorithm_is_refused_with_the_names_there_are() {
    let err = api::run_trial(&trial_json("no_such_thing", "beacons")).unwrap_err();
    assert!(
        err.contains("no_such_thing") && err.contains("stirling2010"),
        "{err}"
    );
}
