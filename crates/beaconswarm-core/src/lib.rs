//! beaconswarm-core: a simulator of flying-robot swarms that search buildings
//! with no GPS, map or localisation (Stirling, Wischmann & Floreano 2010).

pub mod api;
pub mod world;
