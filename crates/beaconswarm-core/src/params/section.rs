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

impl Check for bool {
    fn allowed(&self, _: Domain) -> bool {
        true
    }
}

impl Check for super::Cameras {
    fn allowed(&self, _: Domain) -> bool {
        true
    }
}

impl Check for super::LaunchPolicy {
    fn allowed(&self, _: Domain) -> bool {
        true
    }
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
            $( #[doc = $doc] pub $field: $ty, )*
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
