//! The `section!` table: one line per parameter gives its field, default, unit,
//! source, allowed values and meaning; the macro makes the struct, its
//! defaults, its documentation and its range checks from it.

/// What values a parameter allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Domain {
    /// Any value of its type.
    Any,
    /// A finite number above 0.
    Positive,
    /// A finite number at least 0.
    NonNegative,
    /// A number at least 0, or infinity (`"inf"`: never).
    NonNegativeOrInf,
    /// A number from 0 to 1.
    Unit,
    /// An angle from 0 to 180 degrees.
    Angle,
    /// A count of at least 1.
    AtLeastOne,
    /// One of these names (serde checks the name; this says which there are).
    Choice(&'static str),
}

impl Domain {
    /// The allowed values in words (for messages and the reference).
    pub fn describe(self) -> &'static str {
        match self {
            Domain::Any => "any",
            Domain::Positive => "> 0",
            Domain::NonNegative => ">= 0",
            Domain::NonNegativeOrInf => ">= 0, or \"inf\"",
            Domain::Unit => "0 to 1",
            Domain::Angle => "0 to 180",
            Domain::AtLeastOne => ">= 1",
            Domain::Choice(names) => names,
        }
    }

    fn allows(self, v: f64) -> bool {
        match self {
            Domain::Any | Domain::Choice(_) => !v.is_nan(),
            Domain::Positive => v.is_finite() && v > 0.0,
            Domain::NonNegative => v.is_finite() && v >= 0.0,
            Domain::NonNegativeOrInf => v >= 0.0,
            Domain::Unit => (0.0..=1.0).contains(&v),
            Domain::Angle => (0.0..=180.0).contains(&v),
            Domain::AtLeastOne => v >= 1.0,
        }
    }
}

/// One parameter's documentation.
#[derive(Clone, Copy, Debug)]
pub struct ParamDoc {
    /// Field name inside its section.
    pub key: &'static str,
    /// Unit ("" for a pure number or a choice).
    pub unit: &'static str,
    /// Where the value comes from (docs/model.md lists the sources).
    pub source: &'static str,
    /// The values it allows.
    pub domain: Domain,
    /// What it means, and why it has its value where that is short.
    pub doc: &'static str,
}

/// A parameter value that can be checked against its domain.
pub(super) trait Check {
    fn allowed(&self, d: Domain) -> bool;
}

impl Check for f64 {
    fn allowed(&self, d: Domain) -> bool {
        d.allows(*self)
    }
}

impl Check for usize {
    fn allowed(&self, d: Domain) -> bool {
        d.allows(*self as f64)
    }
}

impl Check for u16 {
    fn allowed(&self, d: Domain) -> bool {
        d.allows(f64::from(*self))
    }
}

/// How a parameter value is read from and written to a config: as serde does, except
/// that a number may also be `"inf"`, `"-inf"` or `"nan"` (JSON has no such numbers;
/// `--set x=inf` and Python's `float("inf")` arrive as these words). Whether the value
/// is allowed is its domain's business, so a refused infinity names its key.
pub(super) trait ParamValue: Sized {
    fn read<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error>;
    fn write<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error>;
}

/// Serde's own reading and writing, for types without non-finite values.
macro_rules! plain_value {
    ($($ty:ty),*) => {$(
        impl ParamValue for $ty {
            fn read<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                serde::Deserialize::deserialize(d)
            }
            fn write<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                serde::Serialize::serialize(self, s)
            }
        }
    )*};
}

/// Choices: serde reads them as they are, and their type is their whole domain (serde
/// checks the names).
macro_rules! choices {
    ($($ty:ty),*) => {$(
        plain_value!($ty);
        impl Check for $ty {
            fn allowed(&self, _: Domain) -> bool {
                true
            }
        }
    )*};
}

plain_value!(usize, u16);
choices!(
    bool,
    super::Cameras,
    super::LaunchPolicy,
    super::AttachRule,
    super::SearchOver,
    super::WaitStart,
    super::DetachCue,
    super::RedeployDirection,
    super::OpenSpacePhase,
    super::SearchedRule,
    super::CorridorTest,
    super::RobotAvoidance,
    super::BodyNoise
);

/// A number as JSON carries it, or one of the words for the numbers it cannot carry.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum NumberOrWord {
    Number(f64),
    Word(String),
}

impl ParamValue for f64 {
    fn read<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        match <NumberOrWord as serde::Deserialize>::deserialize(d)? {
            NumberOrWord::Number(v) => Ok(v),
            NumberOrWord::Word(w) => match w.trim().to_ascii_lowercase().as_str() {
                "inf" | "+inf" | "infinity" | "+infinity" => Ok(f64::INFINITY),
                "-inf" | "-infinity" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                _ => Err(D::Error::custom(format!(
                    "expected a number (or \"inf\"), got {w:?}"
                ))),
            },
        }
    }

    fn write<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match *self {
            v if v.is_finite() => s.serialize_f64(v),
            v if v.is_nan() => s.serialize_str("nan"),
            v if v > 0.0 => s.serialize_str("inf"),
            _ => s.serialize_str("-inf"),
        }
    }
}

/// `deserialize_with` of every parameter field.
pub(super) fn read_param<'de, D: serde::Deserializer<'de>, T: ParamValue>(
    d: D,
) -> Result<T, D::Error> {
    T::read(d)
}

/// `serialize_with` of every parameter field.
pub(super) fn write_param<S: serde::Serializer, T: ParamValue>(
    v: &T,
    s: S,
) -> Result<S::Ok, S::Error> {
    v.write(s)
}

/// Defines one section of the tree: `Name "key" { field: type = default, unit, source, domain, doc; ... }`.
macro_rules! section {
    ($(#[$meta:meta])* $name:ident $key:literal {
        $( $field:ident : $ty:ty = $default:expr, $unit:literal, $source:literal, $domain:ident $(($choices:literal))?, $doc:literal; )*
    }) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $(
                #[doc = $doc]
                #[serde(
                    deserialize_with = "crate::params::section::read_param",
                    serialize_with = "crate::params::section::write_param"
                )]
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $( $field: $default, )* }
            }
        }

        impl $name {
            /// The section's key in the tree.
            pub const KEY: &'static str = $key;
            /// Its parameters' documentation, in order.
            pub const DOCS: &'static [ParamDoc] = &[$(
                ParamDoc {
                    key: stringify!($field),
                    unit: $unit,
                    source: $source,
                    domain: $crate::params::Domain::$domain $(($choices))?,
                    doc: $doc,
                },
            )*];

            /// Refuses a value outside its domain, naming its key path.
            fn check(&self) -> Result<(), String> {
                $(
                    if !Check::allowed(&self.$field, $crate::params::Domain::$domain $(($choices))?) {
                        return Err(format!(
                            "model.{}.{} = {:?}: must be {}",
                            $key,
                            stringify!($field),
                            self.$field,
                            $crate::params::Domain::$domain $(($choices))?.describe()
                        ));
                    }
                )*
                Ok(())
            }
        }
    };
}

pub(super) use section;
