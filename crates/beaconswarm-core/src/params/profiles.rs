//! Profiles: named sets of parameter values laid under a trial's own `model`
//! overrides. `paper` sets every switch of a departure from the paper's text to the
//! paper's literal reading (docs/model.md, "Departures from the paper"); nothing
//! else about a trial changes with a profile.

use super::ModelParams;
use serde_json::{json, Map, Value};

/// A named set of parameter values.
pub struct Profile {
    /// The name a config gives (`"profile": "paper"`).
    pub name: &'static str,
    /// What the profile is, in a line.
    pub description: &'static str,
    /// (key path below `model`, value, the paper's words it follows).
    pub values: fn() -> Vec<(&'static str, Value, &'static str)>,
}

/// Every profile; `default` sets nothing.
pub const PROFILES: &[Profile] = &[
    Profile {
        name: "default",
        description: "the documented defaults (docs/model.md)",
        values: Vec::new,
    },
    Profile {
        name: "paper",
        description: "every departure from the paper's text at the paper's literal reading",
        values: paper,
    },
];

/// The paper's literal readings of the rules where the defaults depart from them, and
/// the three smallest departures without which the literal rules livelock (docs/model.md,
/// "Departures from the paper"). Values the defaults already share are listed too, so
/// the profile reads as the paper's system whatever the defaults become.
fn paper() -> Vec<(&'static str, Value, &'static str)> {
    vec![
        (
            "explorer.give_way",
            json!(false),
            "3.4.1: C points away from the closest detected obstacle (every explorer alike)",
        ),
        (
            "explorer.give_way_after_s",
            json!("inf"),
            "3.4.1: no rule breaks a standoff of two explorers that avoid each other",
        ),
        (
            "explorer.attach_rule",
            json!("total_away"),
            "3.4.1: |T| <= epsilon, which occurs when D ~ -N and |C| -> 0; smallest \
             departure: D ~ -N as a condition (the guide beyond I_r / 2), without which a \
             robot pushed under its guide attaches there",
        ),
        (
            "explorer.guide_switch_margin_m",
            json!(0.5),
            "3.4.1: the vector N pointing towards the nearest beacon; smallest departure: \
             a range hysteresis, without which an explorer flips for ever between a frontier \
             and a nearer off-lattice beacon",
        ),
        (
            "explorer.guide_commit",
            json!(false),
            "3.4.1: as explorers fly towards a neighbouring beacon, it becomes the nearest",
        ),
        (
            "explorer.climb_station",
            json!(true),
            "kept departure (declared): the paper says nothing of the climb; 3.2: explorers \
             utilise their relative-positioning sensor with reference to the static beacons to \
             stabilise flight, read as the climb included (T = 0 drifts new beacons 0.14 m)",
        ),
        (
            "explorer.search_over",
            json!("return_to_base"),
            "3.3.1: once fully searched, robots can incrementally return to the base area and land",
        ),
        (
            "beacon.frontier_patience_ilps",
            json!("inf"),
            "3.3.1: no rule makes a frontier give up its empty space",
        ),
        (
            "beacon.detach_wait_from",
            json!("eligible"),
            "3.3.1: all beacons wait the designated inter-launch period before detaching to \
             gain the same benefits as the incremental deployment (one robot per period)",
        ),
        (
            "beacon.strict_dfs",
            json!(false),
            "Fig. 2: the first unblocked empty space clockwise if one exists, otherwise the \
             neighbour with the highest hop-count",
        ),
        (
            "beacon.redeploy_direction",
            json!("home"),
            "Fig. 2: during redeployment, the neighbour with the lowest forwards hop-count",
        ),
        (
            "beacon.searched_rule",
            json!("phase"),
            "3.3.1: a direction is searched when a deeper neighbour signals a desired \
             direction pointing back (Fig. 3); smallest departure: the redeployment phase bit, \
             without which a loop's closing place (two equal hop-counts, neither deeper) and a \
             room's emptied places are refilled for ever",
        ),
        (
            "beacon.open_space_phase",
            json!("reverse"),
            "3.3.1: beacons in open space determine the deployment phase by checking if their \
             reverse hop-count equals 0",
        ),
        (
            "beacon.corridor_test",
            json!("opposing_walls"),
            "3.3: beacons that detect two opposing walls closer than 3.0 m form corridor \
             beacons, otherwise they are open space beacons",
        ),
        (
            "beacon.occupied_label",
            json!(false),
            "3.3.1: each direction is labelled beacon, obstacle or empty space",
        ),
        (
            "beacon.skip_pointing_back",
            json!(false),
            "3.3.1: propagating beacons point to the unblocked neighbour with the highest hop-count",
        ),
        (
            "beacon.detach_needs_frontier",
            json!(false),
            "3.3.1: beacons in the redeployment phase detach only when all neighbours have a \
             lower or equal forwards hop-count",
        ),
        (
            "explorer.avoid_robots",
            json!("rays"),
            "3.4.1: explorers use their distance sensing for local collision avoidance, C \
             pointing away from the closest detected obstacle",
        ),
        (
            "explorer.lost_land_s",
            json!("inf"),
            "3.4.1: no rule lands an explorer that hears no beacon",
        ),
        (
            "explorer.filter_alpha",
            json!(1.0),
            "3.4.1: the relative-positioning sensor gives the vector N to the nearest beacon \
             (no filter)",
        ),
        (
            "body.noise_kind",
            json!("position"),
            "App. B: Gaussian noise was applied to the body state (std 2.5 cm); Eq. 1's force \
             term has no figure of its own",
        ),
    ]
}

impl Profile {
    /// The profile of this name, if there is one.
    pub fn named(name: &str) -> Option<&'static Profile> {
        PROFILES.iter().find(|p| p.name == name)
    }

    /// Every profile's name.
    pub fn names() -> Vec<&'static str> {
        PROFILES.iter().map(|p| p.name).collect()
    }

    /// The profile's values as a nested `model` tree (sections of keys).
    pub fn tree(&self) -> Value {
        let mut tree = Map::new();
        for (path, value, _) in (self.values)() {
            let (section, key) = path.split_once('.').unwrap_or((path, ""));
            let entry = tree
                .entry(section)
                .or_insert_with(|| Value::Object(Map::new()));
            if let Value::Object(fields) = entry {
                fields.insert(key.to_string(), value);
            }
        }
        Value::Object(tree)
    }

    /// `overrides` (a trial config's `model`) laid over the profile's values.
    pub fn under(&self, overrides: Value) -> Value {
        let mut tree = self.tree();
        merge(&mut tree, overrides);
        tree
    }

    /// The model with this profile's values and no other changes.
    pub fn model(&self) -> ModelParams {
        serde_json::from_value(self.tree()).expect("a profile's values are valid parameters")
    }

    /// The profile as JSON: name, description and each value with the paper's words.
    pub fn json(&self) -> Value {
        let values: Vec<Value> = (self.values)()
            .into_iter()
            .map(|(key, value, paper)| json!({"key": format!("model.{key}"), "value": value, "paper": paper}))
            .collect();
        json!({"name": self.name, "description": self.description, "values": values})
    }
}

/// Lays `top` over `base`: objects merge key by key, anything else replaces.
fn merge(base: &mut Value, top: Value) {
    match (base, top) {
        (Value::Object(b), Value::Object(t)) => {
            for (k, v) in t {
                merge(b.entry(k).or_insert(Value::Null), v);
            }
        }
        (b, t) => *b = t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_profile_value_names_a_parameter_and_passes_its_check() {
        let keys: Vec<String> = ModelParams::docs()
            .iter()
            .map(|(s, d)| format!("{s}.{}", d.key))
            .collect();
        for p in PROFILES {
            for (key, _, _) in (p.values)() {
                assert!(keys.iter().any(|k| k == key), "{}: {key}", p.name);
            }
            p.model().check().unwrap();
        }
    }

    #[test]
    fn the_paper_profile_changes_its_values_and_nothing_else() {
        let paper = Profile::named("paper").unwrap().model();
        assert!(!paper.explorer.give_way);
        assert!(!paper.beacon.strict_dfs);
        let mut back = paper.clone();
        back.explorer = ModelParams::default().explorer;
        back.beacon = ModelParams::default().beacon;
        assert_eq!(back, ModelParams::default());
    }

    #[test]
    fn a_configs_own_values_win_over_the_profile() {
        let p = Profile::named("paper").unwrap();
        let tree = p.under(json!({"explorer": {"give_way": true}, "radio": {"range_m": 5.0}}));
        let m: ModelParams = serde_json::from_value(tree).unwrap();
        assert!(m.explorer.give_way);
        assert_eq!(m.radio.range_m, 5.0);
        assert!(!m.beacon.strict_dfs);
    }
}
