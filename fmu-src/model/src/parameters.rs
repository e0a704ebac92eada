//! [`parameters!`](crate::parameters): a struct of a model's parameters, each field written
//! once with its paper value and its rule, so that a binding reads and checks every field
//! by name without naming it again.

/// Declares `pub struct $name<T = f64>` with one `pub` field of type `T` per line
/// `field = paper value, rule;` (a [`Rule`](crate::Rule) variant without data), and:
/// `$name::PAPER` (the paper's values), `$name::NAMES` and `$name::N` (the fields' names in
/// order: a binding's variables of the same names), `from_fn` (each field from its index
/// and paper value), `map` (the same values in other scalars) and `validate` (each field
/// against its rule, refused as [`Quantity::Parameter`](crate::Quantity::Parameter) by its
/// name).
#[macro_export]
macro_rules! parameters {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $($(#[$field_meta:meta])* $field:ident = $paper:expr, $rule:ident;)*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct $name<T = f64> {
            $($(#[$field_meta])* pub $field: T,)*
        }

        impl $name {
            /// The paper's values.
            pub const PAPER: $name = $name { $($field: $paper,)* };
            /// The fields' names, in order.
            pub const NAMES: &'static [&'static str] = &[$(stringify!($field)),*];
            /// The number of fields.
            pub const N: usize = Self::NAMES.len();

            /// Each field against its rule, in order.
            pub fn validate(&self) -> Result<(), $crate::Invalid> {
                $($crate::Invalid::check(
                    $crate::Quantity::Parameter(stringify!($field)),
                    self.$field,
                    $crate::Rule::$rule,
                )?;)*
                Ok(())
            }
        }

        impl<T> $name<T> {
            /// Each field from `value(index, paper value)`, in order.
            pub fn from_fn(mut value: impl FnMut(usize, f64) -> T) -> Self {
                let mut k = 0..;
                let mut next = |paper: f64| value(k.next().unwrap_or_default(), paper);
                $name { $($field: next($paper),)* }
            }

            /// The same values through `f` (to other scalars).
            pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> $name<U> {
                $name { $($field: f(self.$field),)* }
            }
        }
    };
}
