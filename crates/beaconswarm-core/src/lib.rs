//! beaconswarm-core: a simulator of flying-robot swarms that search buildings
//! with no GPS, map or localisation (Stirling, Wischmann & Floreano 2010).
//!
//! Layout: `world` (buildings), `physics` (engines behind a trait), `sensing`
//! (noisy sensors), `control` (the robots' controllers: local observations only),
//! `params` (the model's parameter tree), `energy`, `metrics` (coverage, an observer), `trial` (the loop), `replay`, `audit` (why a trial fell
//! short: the rules' ideal and failure classes), `api` (JSON entry points), `envs` (many stepped trials at once, for learning).

pub mod api;
pub mod audit;
pub mod control;
pub mod energy;
pub mod envs;
pub mod geom;
pub mod metrics;
pub mod params;
pub mod physics;
pub mod replay;
pub mod sensing;
pub mod spatial;
pub mod trial;
pub mod world;
