//! Small 2-D and 3-D vectors (metres; x east, y south, z up).

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A horizontal vector.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec2 {
    pub x: f64,
    pub y: f64,
}

/// A 3-D vector.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec2 {
    /// A vector from its components.
    pub const fn new(x: f64, y: f64) -> Self {
        Vec2 { x, y }
    }

    /// Euclidean length (plain sqrt: `hypot`'s overflow guard is slow and never needed here).
    #[inline]
    pub fn norm(self) -> f64 {
        (self.x * self.x + self.y * self.y).sqrt()
    }

    /// Dot product.
    #[inline]
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// This vector turned clockwise (screen axes: y south) by the angle whose sine and cosine are given.
    #[inline]
    pub fn turned(self, sin: f64, cos: f64) -> Self {
        Vec2::new(self.x * cos - self.y * sin, self.y * cos + self.x * sin)
    }

    /// The unit vector at `angle` radians clockwise from North (screen axes: y south).
    pub fn from_bearing(angle: f64) -> Self {
        Vec2::new(angle.sin(), -angle.cos())
    }

    /// Bearing in radians clockwise from North, in [0, 2 pi).
    pub fn bearing(self) -> f64 {
        self.x.atan2(-self.y).rem_euclid(std::f64::consts::TAU)
    }

    /// This vector scaled to at most `max` long.
    pub fn clamp_norm(self, max: f64) -> Self {
        let n = self.norm();
        if n > max {
            self * (max / n)
        } else {
            self
        }
    }
}

impl Vec3 {
    /// A vector from its components.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Vec3 { x, y, z }
    }

    /// The horizontal part.
    pub fn xy(self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// Euclidean length.
    pub fn norm(self) -> f64 {
        self.norm2().sqrt()
    }

    /// Squared length (the sum `norm` takes the root of).
    #[inline]
    pub fn norm2(self) -> f64 {
        self.x * self.x + self.y * self.y + self.z * self.z
    }
}

macro_rules! vec_ops {
    ($t:ident, $($f:ident),+) => {
        impl Add for $t { type Output = $t; fn add(self, o: $t) -> $t { $t { $($f: self.$f + o.$f),+ } } }
        impl Sub for $t { type Output = $t; fn sub(self, o: $t) -> $t { $t { $($f: self.$f - o.$f),+ } } }
        impl Mul<f64> for $t { type Output = $t; fn mul(self, k: f64) -> $t { $t { $($f: self.$f * k),+ } } }
        impl Neg for $t { type Output = $t; fn neg(self) -> $t { $t { $($f: -self.$f),+ } } }
        impl AddAssign for $t { fn add_assign(&mut self, o: $t) { $(self.$f += o.$f;)+ } }
    };
}
vec_ops!(Vec2, x, y);
vec_ops!(Vec3, x, y, z);
