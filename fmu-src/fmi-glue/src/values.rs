//! The values of a model's variables, stored by type (FMI 2.0 section 2.2.7, FMI 3.0
//! section 2.4.7): Real, Integer and Boolean slots indexed by value reference, so a Get of
//! a run of Reals is one copy; Strings by their position among the String variables. The
//! glue owns a model's [`Values`] and hands them to its equations
//! ([`Model::update`](crate::Model::update), [`Model::step`](crate::Model::step)); a model
//! reads and writes them by typed keys found at compile time ([`lookup!`](crate::lookup)).

use std::fmt::Debug;
use std::ops::{Index, IndexMut};

use crate::variables::{index_of, Variable, VariableKind};

/// Every value of a model with `N` variables, `S` of them Strings.
#[derive(Clone, Debug, PartialEq)]
pub struct Values<const N: usize, const S: usize = 0> {
    real: [f64; N],
    integer: [i32; N],
    boolean: [bool; N],
    string: [String; S],
}

impl<const N: usize, const S: usize> Default for Values<N, S> {
    fn default() -> Self {
        Values {
            real: [0.0; N],
            integer: [0; N],
            boolean: [false; N],
            string: std::array::from_fn(|_| String::new()),
        }
    }
}

/// What the glue needs of a model's values: each type's slots ([`Values`] is the one
/// implementation; the trait lets the glue stay generic over `N` and `S`).
pub trait ValueStore: Clone + Debug + Default + 'static {
    /// Real slots by value reference (other types' slots hold 0.0).
    fn reals(&self) -> &[f64];
    fn reals_mut(&mut self) -> &mut [f64];
    /// Integer slots by value reference.
    fn integers(&self) -> &[i32];
    fn integers_mut(&mut self) -> &mut [i32];
    /// Boolean slots by value reference.
    fn booleans(&self) -> &[bool];
    fn booleans_mut(&mut self) -> &mut [bool];
    /// The Strings, in table order.
    fn strings(&self) -> &[String];
    fn strings_mut(&mut self) -> &mut [String];
}

impl<const N: usize, const S: usize> ValueStore for Values<N, S> {
    #[inline]
    fn reals(&self) -> &[f64] {
        &self.real
    }
    #[inline]
    fn reals_mut(&mut self) -> &mut [f64] {
        &mut self.real
    }
    fn integers(&self) -> &[i32] {
        &self.integer
    }
    fn integers_mut(&mut self) -> &mut [i32] {
        &mut self.integer
    }
    fn booleans(&self) -> &[bool] {
        &self.boolean
    }
    fn booleans_mut(&mut self) -> &mut [bool] {
        &mut self.boolean
    }
    fn strings(&self) -> &[String] {
        &self.string
    }
    fn strings_mut(&mut self) -> &mut [String] {
        &mut self.string
    }
}

/// The key of a Real variable: its value reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Real(usize);
/// The key of an Integer variable: its value reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Integer(usize);
/// The key of a Boolean variable: its value reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Boolean(usize);
/// The key of a String variable: its position among the String variables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Text(usize);

impl Real {
    /// The Real variable `name` of `table`; a missing or non-Real name fails to compile in
    /// a `const { }` block.
    pub const fn of(table: &[Variable], name: &str) -> Real {
        let vr = index_of(table, name);
        assert!(matches!(table[vr].kind, VariableKind::Real { .. }), "not a Real variable");
        Real(vr)
    }
    /// Its value reference.
    pub const fn vr(self) -> usize {
        self.0
    }

    /// The keys of the Real variables called `names` in `table`, `None` where it has none
    /// (a model's struct of parameters read field by field, found at compile time); a
    /// variable of that name that is not Real fails to compile in a `const`.
    pub const fn named<const N: usize>(table: &[Variable], names: &[&str]) -> [Option<Real>; N] {
        assert!(names.len() == N, "one key per name");
        let mut keys = [None; N];
        let mut k = 0;
        while k < N {
            if let Some(vr) = crate::variables::find(table, names[k]) {
                assert!(matches!(table[vr].kind, VariableKind::Real { .. }), "not a Real variable");
                keys[k] = Some(Real(vr));
            }
            k += 1;
        }
        keys
    }
}

impl Integer {
    /// The Integer variable `name` of `table` (see [`Real::of`]).
    pub const fn of(table: &[Variable], name: &str) -> Integer {
        let vr = index_of(table, name);
        assert!(matches!(table[vr].kind, VariableKind::Integer { .. }), "not an Integer");
        Integer(vr)
    }
}

impl Boolean {
    /// The Boolean variable `name` of `table` (see [`Real::of`]).
    pub const fn of(table: &[Variable], name: &str) -> Boolean {
        let vr = index_of(table, name);
        assert!(matches!(table[vr].kind, VariableKind::Boolean { .. }), "not a Boolean");
        Boolean(vr)
    }
}

impl Text {
    /// The String variable `name` of `table` (see [`Real::of`]).
    pub const fn of(table: &[Variable], name: &str) -> Text {
        let vr = index_of(table, name);
        assert!(matches!(table[vr].kind, VariableKind::String { .. }), "not a String");
        Text(string_position(table, vr))
    }
}

/// How many String variables come before value reference `vr` in `table`: the position of
/// a String's value among the Strings.
pub const fn string_position(table: &[Variable], vr: usize) -> usize {
    let (mut i, mut k) = (0, 0);
    while i < vr {
        if matches!(table[i].kind, VariableKind::String { .. }) {
            k += 1;
        }
        i += 1;
    }
    k
}

/// The number of String variables in `table`: the `S` of its [`Values`].
pub const fn strings_in(table: &[Variable]) -> usize {
    string_position(table, table.len())
}

macro_rules! index {
    ($key:ty, $out:ty, $field:ident) => {
        impl<const N: usize, const S: usize> Index<$key> for Values<N, S> {
            type Output = $out;
            #[inline(always)]
            fn index(&self, key: $key) -> &$out {
                &self.$field[key.0]
            }
        }
        impl<const N: usize, const S: usize> IndexMut<$key> for Values<N, S> {
            #[inline(always)]
            fn index_mut(&mut self, key: $key) -> &mut $out {
                &mut self.$field[key.0]
            }
        }
    };
}

index!(Real, f64, real);
index!(Integer, i32, integer);
index!(Boolean, bool, boolean);
index!(Text, String, string);

/// Declares, in a binding's module, the typed keys of its table `$table` as const fns of a
/// row: `real(&X)`, `integer(&SOLVER)`, `boolean(&HELD)`, `string(&PATH_FILE)`, for
/// `values[const { real(&X) }]`, where `X` is the row's const, so that the name is written
/// in the row alone; a row the table lacks, or of another type, fails to compile.
#[macro_export]
macro_rules! lookup {
    ($table:expr) => {
        #[allow(dead_code)]
        const fn real(row: &$crate::Variable) -> $crate::values::Real {
            $crate::values::Real::of(&$table, row.name)
        }
        #[allow(dead_code)]
        const fn integer(row: &$crate::Variable) -> $crate::values::Integer {
            $crate::values::Integer::of(&$table, row.name)
        }
        #[allow(dead_code)]
        const fn boolean(row: &$crate::Variable) -> $crate::values::Boolean {
            $crate::values::Boolean::of(&$table, row.name)
        }
        #[allow(dead_code)]
        const fn string(row: &$crate::Variable) -> $crate::values::Text {
            $crate::values::Text::of(&$table, row.name)
        }
    };
}
