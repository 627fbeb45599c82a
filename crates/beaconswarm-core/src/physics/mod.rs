//! Flight dynamics behind one trait (Appendix B): F = F_g + F_c + F_d, with
//! collisions detected, answered physically and counted. The point-mass engine
//! is the first; a rigid-body engine can stand behind the same trait.

pub mod point_mass;

use crate::geom::Vec3;
use crate::world::World;

/// The body and air figures the engine reads (derived from the parameter tree's
/// `body` and `building` sections by `from_model`).
#[derive(Clone, Debug)]
pub struct BodyParams {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Body radius (m).
    pub radius_m: f64,
    /// Body height (m).
    pub height_m: f64,
    /// Air density (kg/m^3).
    pub air_density: f64,
    /// Drag reference area (m^2).
    pub drag_area_m2: f64,
    /// Drag coefficient.
    pub drag_coefficient: f64,
    /// Gravity (m/s^2).
    pub gravity: f64,
    /// Ceiling height (m).
    pub ceiling_m: f64,
    /// Coefficient of restitution of contacts.
    pub restitution: f64,
}

impl BodyParams {
    /// The engine's view of the parameter tree.
    pub fn from_model(m: &crate::params::ModelParams) -> Self {
        let b = &m.body;
        BodyParams {
            mass_kg: b.mass_kg,
            radius_m: b.radius_m,
            height_m: b.height_m,
            air_density: b.air_density,
            drag_area_m2: b.drag_area_m2,
            drag_coefficient: b.drag_coefficient,
            gravity: b.gravity,
            ceiling_m: m.building.ceiling_m,
            restitution: b.restitution,
        }
    }

    /// The drag constant k of F_d = -k |v| v (k = rho A C_d / 2).
    pub fn drag_k(&self) -> f64 {
        0.5 * self.air_density * self.drag_area_m2 * self.drag_coefficient
    }
}

/// The top speed of a robot in level flight (m/s): where the largest horizontal
/// control force meets the drag (a derived figure, not a parameter).
pub fn top_speed(m: &crate::params::ModelParams) -> f64 {
    (m.flight.max_xy_n / BodyParams::from_model(m).drag_k()).sqrt()
}

impl Default for BodyParams {
    fn default() -> Self {
        BodyParams::from_model(&crate::params::ModelParams::default())
    }
}

/// How a body takes part in the physics this step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Not simulated (on the ground waiting, or landed and inert).
    Off,
    /// Fixed in place (an attached or landed beacon) but solid.
    Fixed,
    /// Free: forces, drag, contacts.
    Free,
}

/// One robot body.
#[derive(Clone, Copy, Debug)]
pub struct Body {
    pub pos: Vec3,
    pub vel: Vec3,
    pub motion: Motion,
}

/// What one step did: collisions that began and bodies found inside walls.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepReport {
    /// New contacts, counted as the paper does: robot-robot 2, robot-wall 1.
    pub collisions: u64,
    /// Bodies whose centre was inside a wall or outside the building after the step.
    pub wall_violations: u64,
}

/// A physics engine: advances the bodies by `dt` under control forces `forces`.
pub trait Engine: Send {
    /// One step of `dt` seconds; `forces[i]` is body i's control force F_c (N).
    fn step(&mut self, map: &World, bodies: &mut [Body], forces: &[Vec3], dt: f64) -> StepReport;
}
