//! Property tests of the core's entry points (api.rs): whatever map text, size
//! parameters or trial config they get, they return Ok or a one-line Err and never
//! panic. The suite runs a few hundred cases; `scripts/fuzz.sh` runs many more
//! (PROPTEST_CASES sets the number of cases of every property).

use beaconswarm_core::api;
use proptest::prelude::*;
use serde_json::json;

/// Cases per property: 200 in the suite, PROPTEST_CASES in the longer run.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200)
}

/// Characters a map text is drawn from: the format's own, comments, and mistakes.
fn map_char() -> impl Strategy<Value = char> {
    prop_oneof![
        8 => Just('#'),
        8 => Just('.'),
        1 => Just('B'),
        2 => Just('\n'),
        1 => Just(' '),
        1 => Just(';'),
        1 => Just('\t'),
        1 => Just('\r'),
        1 => Just('\u{feff}'),
        1 => any::<char>(),
    ]
}

/// Any text made of map-like characters.
fn map_text() -> impl Strategy<Value = String> {
    prop::collection::vec(map_char(), 0..300).prop_map(|v| v.into_iter().collect())
}

/// A rectangular map of walls and floor with one base cell (often valid, sometimes split).
fn grid_map() -> impl Strategy<Value = String> {
    (1usize..10, 1usize..10).prop_flat_map(|(w, h)| {
        (
            prop::collection::vec(prop::bool::weighted(0.7), w * h),
            0..w * h,
            Just((w, h)),
        )
            .prop_map(|(free, base, (w, h))| {
                let mut text = "#".repeat(w + 2) + "\n";
                for r in 0..h {
                    text.push('#');
                    for c in 0..w {
                        let i = r * w + c;
                        text.push(if i == base {
                            'B'
                        } else if free[i] {
                            '.'
                        } else {
                            '#'
                        });
                    }
                    text.push_str("#\n");
                }
                text + &"#".repeat(w + 2)
            })
    })
}

/// Sizes around the edges that matter: tiny, the limits, and beyond any limit.
fn size_value() -> impl Strategy<Value = u64> {
    prop_oneof![
        6 => 0u64..12,
        2 => 12u64..60,
        1 => Just(1_001u64),
        1 => Just(100_001u64),
        1 => Just(1_000_001u64),
        1 => Just(u64::MAX),
    ]
}

/// Numbers a trial config may hold, including ones it must refuse.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.01f64..60.0,
        1 => Just(0.0),
        1 => -10.0f64..0.0,
        1 => Just(1e300),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(86_400.5),
    ]
}

/// A one-line error: no panic message, no newline.
fn one_line(e: &str) -> bool {
    !e.contains('\n') && !e.is_empty()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn any_map_text_parses_or_is_refused(text in map_text()) {
        match api::parse_map(&text, "m") {
            Ok(canonical) => prop_assert_eq!(api::parse_map(&canonical, "m"), Ok(canonical.clone())),
            Err(e) => prop_assert!(one_line(&e) && e.starts_with("m:"), "{}", e),
        }
    }

    #[test]
    fn any_size_generates_or_is_refused(
        kind in prop::sample::select(vec!["corridor", "open", "mixed", "attic"]),
        level in prop::sample::select(vec!["low", "medium", "high", "extreme"]),
        seed in any::<u64>(),
        keys in prop::collection::btree_map(
            prop::sample::select(vec![
                "corridor_cells", "mixed_corridor_cells", "rooms", "room_side",
                "open_width", "open_height", "obstacle_count", "grid",
            ]),
            size_value(),
            0..4,
        ),
    ) {
        let params = serde_json::to_string(&keys).unwrap();
        let checked = api::check_building(kind, level, level, Some(&params));
        if let Err(e) = &checked {
            prop_assert!(one_line(e), "{}", e);
        }
        let over = |k: &str, limit: u64| keys.get(k).is_some_and(|&v| v > limit);
        if over("corridor_cells", 100_000) || over("mixed_corridor_cells", 100_000)
            || over("grid", 1_000) || keys.get("grid").is_some_and(|&g| g < 3)
        {
            prop_assert!(checked.is_err(), "{} accepted", params);
        }
        // Big sizes within the limits are valid but slow to generate: generate the rest.
        if checked.is_ok() && keys.values().all(|&v| v <= 60) {
            match api::generate_map(kind, seed, level, level, Some(&params)) {
                Ok(text) => prop_assert!(api::parse_map(&text, "g").is_ok()),
                Err(e) => prop_assert!(one_line(&e), "{}", e),
            }
        }
    }

    #[test]
    fn any_trial_config_runs_or_is_refused(
        map in prop_oneof![3 => grid_map(), 1 => map_text()],
        robots in prop_oneof![4 => 0u64..8, 1 => Just(10_001u64), 1 => Just(u64::MAX)],
        ilp in number(),
        cap in prop_oneof![3 => 1.0f64..40.0, 1 => number()],
        hz in prop_oneof![3 => Just(0.0f64), 1 => 0.0f64..12.0],
        seed in any::<u64>(),
        mode in prop::sample::select(vec!["ceiling", "hover", "land", "orbit"]),
    ) {
        let config = json!({
            "map": map, "robots": robots, "ilp_s": ilp, "time_cap_s": cap,
            "replay_hz": hz, "seed": seed, "beacon_mode": mode,
        })
        .to_string();
        // Long trials are checked, not run: a config with a long cap or many robots
        // is valid, only slow.
        let quick = cap <= 40.0 && robots < 8;
        let r = if quick { api::run_trial(&config).map(|_| ()) } else { api::check_trial(&config) };
        if let Err(e) = r {
            prop_assert!(one_line(&e), "{}", e);
        }
    }

    #[test]
    fn any_json_is_refused_or_accepted_without_panic(text in ".{0,80}") {
        let _ = api::check_trial(&text);
        let _ = api::generate_map("corridor", 1, "low", "low", Some(&text));
        let _ = api::parse_map_limited("#B#", "m", Some(&text));
    }
}

#[test]
fn a_bom_is_accepted() {
    assert!(api::parse_map("\u{feff}###\n#B#\n###\n", "m").is_ok());
}

#[test]
fn limits_are_named_and_checked() {
    let huge = json!({"map": "#B#", "robots": 10_000_000_000u64}).to_string();
    let e = api::check_trial(&huge).unwrap_err();
    assert!(e.contains("limits.robots"), "{e}");
    let wide = format!("#{}\n#B#\n", ".".repeat(2_000_000));
    let e = api::parse_map(&wide, "w").unwrap_err();
    assert!(e.contains("limits.map_cells"), "{e}");
    let grid = r#"{"grid": 1}"#;
    assert!(api::generate_map("corridor", 1, "low", "low", Some(grid)).is_err());
    let raised = json!({"map": "#B#", "robots": 20_000, "limits": {"robots": 20_000}});
    assert!(api::check_trial(&raised.to_string()).is_ok());
    let above = json!({"map": "#B#", "limits": {"robots": 1u64 << 40}});
    assert!(api::check_trial(&above.to_string())
        .unwrap_err()
        .contains("ceiling"));
}
