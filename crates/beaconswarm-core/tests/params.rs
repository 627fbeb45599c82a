//! The parameter tree through the JSON entry point: values reach the model,
//! mistakes are named by their key path.

use beaconswarm_core::api;

fn config(model: serde_json::Value) -> String {
    let map = "#######\n#B....#\n#.###.#\n#.....#\n#######\n";
    serde_json::json!({"map": map, "robots": 6, "seed": 3, "model": model}).to_string()
}

fn run(model: serde_json::Value) -> serde_json::Value {
    serde_json::from_str(&api::run_trial(&config(model)).expect("runs")).unwrap()
}

#[test]
fn a_model_value_changes_the_trial_and_the_defaults_do_not() {
    let default = run(serde_json::json!({}));
    let same = run(serde_json::json!({"radio": {"range_m": 4.0}}));
    let longer = run(serde_json::json!({"radio": {"range_m": 5.0}}));
    assert_eq!(default, same, "stating a default changes nothing");
    assert_ne!(
        default["beacons"], longer["beacons"],
        "a 5 m radio builds another network"
    );
}

#[test]
fn an_unknown_key_is_named_by_its_path() {
    let err = api::check_trial(&config(serde_json::json!({"radio": {"range_mm": 5}}))).unwrap_err();
    assert!(err.contains("model.radio"), "{err}");
    assert!(err.contains("range_mm") && err.contains("range_m"), "{err}");
    assert!(
        !err.contains("line 1 column"),
        "no position in JSON the user never wrote: {err}"
    );
    let err = api::check_trial(&config(serde_json::json!({"radi": {}}))).unwrap_err();
    assert!(err.contains("radi") && err.contains("radio"), "{err}");
}

#[test]
fn a_bad_value_is_named_with_what_is_allowed() {
    let err = api::check_trial(&config(serde_json::json!({"radio": {"range_m": -1}}))).unwrap_err();
    assert!(err.starts_with("model.radio.range_m = -1"), "{err}");
    assert!(err.contains("> 0"), "{err}");
    let err =
        api::check_trial(&config(serde_json::json!({"radio": {"range_m": "far"}}))).unwrap_err();
    assert!(err.contains("model.radio.range_m"), "{err}");
    let err = api::check_trial(&config(
        serde_json::json!({"launch": {"policy": "sometimes"}}),
    ))
    .unwrap_err();
    assert!(
        err.contains("model.launch.policy") && err.contains("staggered"),
        "{err}"
    );
}

#[test]
fn the_reference_lists_every_parameter_with_its_default() {
    let entries: Vec<serde_json::Value> = serde_json::from_str(&api::model_reference()).unwrap();
    let range = entries
        .iter()
        .find(|e| e["key"] == "model.radio.range_m")
        .expect("listed");
    assert_eq!(range["default"], 4.0);
    assert_eq!(range["unit"], "m");
    assert!(entries
        .iter()
        .all(|e| !e["meaning"].as_str().unwrap().is_empty()));
}
