//! The `dependencies` and `dependenciesKind` of `<ModelStructure>` (FMI 2.0.5 section 2.2.8,
//! FMI 3.0.2 section 2.4.8), found by running the model's own equations, not typed.
//!
//! Each known is perturbed at many operating points of many parameter sets, and an unknown
//! depends on it where any of its values moves. The operating points are the start of a run
//! and two points along it, for the start values and for random parameter draws, with every
//! combination of the Boolean, Integer and String parameters (Strings: the start value, and
//! for one that names a file the model's resource files). The equations are pure, so an unknown that does not depend
//! on a known keeps every bit. How a known enters (the kind) follows from the factor
//! d unknown / d known: linear (one central and two one-sided differences agree) with a
//! factor that is the same at every operating point of a parameter set is `constant` when
//! it is the same for every set, `tunable` when changing the tunable parameters moves it,
//! `fixed` otherwise; anything else is `dependent`.
//!
//! An output that is a continuous state is itself a known: it depends on none
//! (`dependencies=""`, as the Reference FMUs write it). The models are autonomous: no unknown
//! depends on time.

use std::collections::BTreeMap;
use std::path::Path;

use model_description::{Causality, Dependencies, Dependency, DependencyKind, ModelDescription};

use fmi_glue::values::{string_position, ValueStore};
use fmi_glue::variables::{self, start_values, Variable, VariableKind};
use fmi_glue::{Model, Phase};

/// Parameter draws besides the start values, per combination of the discrete parameters.
const DRAWS: usize = 2;
/// A Real parameter draw: start * (1 + SPREAD u), u in [-1, 1]; SPREAD u if the start is 0.
const SPREAD: f64 = 0.25;
/// The operating points along a run: the steps taken between them, in seconds.
const STEPS: [f64; 2] = [0.25, 1.0];
/// The perturbations of a Real known, relative to 1 + |value|: small (the central
/// difference) and large (the one-sided ones that tell a linear dependency).
const SMALL: f64 = 1e-4;
const LARGE: f64 = 1e-2;
/// ... and a far one, where a function linear only near the point (an angle wrapped to
/// (-pi, pi]) stops being so.
const GLOBAL: f64 = 10.0;
/// A large perturbation moves an unknown that depends on the known by more than this,
/// relative ([`moves`]) ...
const MOVED: f64 = 1e-9;
/// ... and absolute, in the unknown's unit: a sensitivity below 1e-10 per unit of the known
/// counts as none (far below any physical effect in SI units, far above rounding).
const FLOOR: f64 = 1e-12;
/// Factors agree to this relative tolerance (rounding of the differences stays far below).
const AGREE: f64 = 1e-8;

/// A value of any type, compared exactly.
#[derive(Clone, Debug, PartialEq)]
enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    Text(String),
}

impl Value {
    fn same(&self, other: &Value) -> bool {
        match (self, other) {
            (Value::Real(a), Value::Real(b)) => a.to_bits() == b.to_bits(),
            _ => self == other,
        }
    }
}

fn read<V: ValueStore>(table: &[Variable], values: &V, vr: usize) -> Value {
    match table[vr].kind {
        VariableKind::Real { .. } => Value::Real(values.reals()[vr]),
        VariableKind::Integer { .. } => Value::Integer(values.integers()[vr]),
        VariableKind::Boolean { .. } => Value::Boolean(values.booleans()[vr]),
        VariableKind::String { .. } => {
            Value::Text(values.strings()[string_position(table, vr)].clone())
        }
    }
}

fn write<V: ValueStore>(table: &[Variable], values: &mut V, vr: usize, value: &Value) {
    match value {
        Value::Real(x) => values.reals_mut()[vr] = *x,
        Value::Integer(x) => values.integers_mut()[vr] = *x,
        Value::Boolean(x) => values.booleans_mut()[vr] = *x,
        Value::Text(x) => values.strings_mut()[string_position(table, vr)] = x.clone(),
    }
}

/// xorshift64*: the draws are the same on every build.
struct Draws(u64);

impl Draws {
    /// uniform in [-1, 1]
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        2.0 * (bits as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// The values a discrete settable variable takes in the samples, its start first.
fn choices(v: &Variable, resources: &[&str], have_resources: bool) -> Vec<Value> {
    match v.kind {
        VariableKind::Boolean { start } => {
            let s = start.unwrap_or(false);
            vec![Value::Boolean(s), Value::Boolean(!s)]
        }
        VariableKind::Integer { start, min, max } => {
            let s = start.unwrap_or(min);
            let mut all = vec![Value::Integer(s)];
            let others: Vec<i32> = if (max as i64 - min as i64) <= 8 {
                (min..=max).collect()
            } else {
                vec![s.saturating_add(1).min(max), s.saturating_sub(1).max(min)]
            };
            all.extend(others.into_iter().filter(|x| *x != s).map(Value::Integer));
            all
        }
        VariableKind::String { start, file } => {
            let s = start.unwrap_or("");
            let mut all = vec![Value::Text(s.to_string())];
            if have_resources && file {
                all.extend(
                    resources.iter().filter(|r| **r != s).map(|r| Value::Text(r.to_string())),
                );
            }
            all
        }
        VariableKind::Real { .. } => vec![],
    }
}

/// The other values tried for a known (Real ones are perturbed instead).
fn alternatives(v: &Variable, now: &Value, resources: &[&str], have: bool) -> Vec<Value> {
    choices(v, resources, have).into_iter().filter(|c| !c.same(now)).collect()
}

/// Every combination of `lists`, one value from each.
fn product(lists: &[(usize, Vec<Value>)]) -> Vec<Vec<(usize, Value)>> {
    let mut all = vec![vec![]];
    for (vr, values) in lists {
        let mut next = Vec::with_capacity(all.len() * values.len());
        for partial in &all {
            for value in values {
                let mut p: Vec<(usize, Value)> = partial.clone();
                p.push((*vr, value.clone()));
                next.push(p);
            }
        }
        all = next;
    }
    all
}

/// The model and its values at one point.
struct Point<M: Model> {
    model: M,
    values: M::Values,
}

impl<M: Model> Clone for Point<M> {
    fn clone(&self) -> Self {
        Point { model: self.model.clone(), values: self.values.clone() }
    }
}

/// What a known is to the equations.
#[derive(Clone, Copy, PartialEq)]
enum Known {
    /// the i-th value of the state vector
    State(usize),
    /// an input or parameter
    Settable(usize),
}

/// What perturbing a known did to one unknown.
#[derive(Default)]
struct Seen {
    /// did a large perturbation move the unknown ([`moves`])?
    moved: bool,
    /// (parameter set, at the point with the tunable parameters moved, factor) at each
    /// point; factor `None`: not linear there
    factors: Vec<(usize, bool, Option<f64>)>,
}

struct Finder<'a, M: Model> {
    table: &'static [Variable],
    resources: Option<&'a Path>,
    names: &'static [&'static str],
    running_phase: Phase,
    nx: usize,
    states: Vec<usize>,
    _model: std::marker::PhantomData<M>,
}

/// Did a large perturbation move the unknown from `f0` to `f` by more than rounding? The
/// equations' rounding moves a value that does not depend on the known by a few ulps of the
/// values it is computed from (an output that equals a parameter up to rounding, a
/// difference that is 0 in exact arithmetic); a dependency moves it by more than [`MOVED`]
/// relative and [`FLOOR`] absolute under a 1 % change of the known.
fn moves(f0: &Value, f: &Value) -> bool {
    match (f0, f) {
        (Value::Real(a), Value::Real(b)) => {
            let d = (a - b).abs();
            d > MOVED * (a.abs() + b.abs()) && d > FLOOR
        }
        _ => !f0.same(f),
    }
}

fn agree(a: f64, b: f64) -> bool {
    (a - b).abs() <= AGREE * a.abs().max(b.abs()) + f64::MIN_POSITIVE
}

impl<'a, M: Model> Finder<'a, M> {
    fn fresh(&self) -> M {
        let mut m = M::default();
        m.set_resources(self.resources);
        m
    }

    /// The model started from `values`, or `None` where the model refuses them.
    fn start(&self, mut values: M::Values) -> Option<Point<M>> {
        let mut model = self.fresh();
        model.update(&mut values, Phase::Start).ok()?;
        Some(Point { model, values })
    }

    /// `point` with `known` set to `value`, or `None` where the model refuses it.
    fn perturbed(&self, point: &Point<M>, known: Known, value: &Value) -> Option<Point<M>> {
        let mut p = point.clone();
        match (known, value) {
            (Known::State(i), Value::Real(x)) => {
                let mut state = p.model.continuous_state()[..self.nx].to_vec();
                state[i] = *x;
                p.model.set_continuous_state(&state).ok()?;
            }
            (Known::Settable(vr), value) => write(self.table, &mut p.values, vr, value),
            _ => return None,
        }
        p.model.update(&mut p.values, self.running_phase).ok()?;
        Some(p)
    }

    /// Initialization mode: `start` with known `vr` set to `value`, set again on `first`,
    /// the model started from `start` (a Set in initialization mode starts it again).
    fn started_with(
        &self,
        first: &Point<M>,
        start: &M::Values,
        vr: usize,
        value: &Value,
    ) -> Option<Point<M>> {
        let mut p = Point { model: first.model.clone(), values: start.clone() };
        write(self.table, &mut p.values, vr, value);
        p.model.update(&mut p.values, Phase::Start).ok()?;
        Some(p)
    }

    fn value_of(&self, point: &Point<M>, known: Known) -> Value {
        match known {
            Known::State(i) => Value::Real(point.model.continuous_state()[i]),
            Known::Settable(vr) => read(self.table, &point.values, vr),
        }
    }

    /// Records what perturbing `known` (of variable `kvr`) at `base` does to `unknowns`,
    /// `eval` giving the perturbed point for a value of the known.
    #[allow(clippy::too_many_arguments)]
    fn probe(
        &self,
        base: &Point<M>,
        kvr: usize,
        now: Value,
        unknowns: &[usize],
        tag: (usize, bool),
        seen: &mut BTreeMap<(usize, usize), Seen>,
        eval: impl Fn(&Value) -> Option<Point<M>>,
    ) {
        let kv = &self.table[kvr];
        let real_unknown = |u: usize| self.table[u].is_real();
        match now {
            Value::Real(x) => {
                let scale = 1.0 + x.abs();
                let (small, large, global) = (SMALL * scale, LARGE * scale, GLOBAL * scale);
                let at = [x + small, x - small, x + large, x - large, x + global]
                    .map(|y| eval(&Value::Real(y)));
                for &u in unknowns {
                    let f0 = read(self.table, &base.values, u);
                    let f: Vec<Option<Value>> = at
                        .iter()
                        .map(|p| p.as_ref().map(|p| read(self.table, &p.values, u)))
                        .collect();
                    let moved = f[2..4].iter().flatten().any(|v| moves(&f0, v));
                    let factor = match (&f0, &f[..]) {
                        (Value::Real(f0), [a, b, c, d, e]) if real_unknown(u) => {
                            let [a, b, c, d, e] = [a, b, c, d, e].map(|v| match v {
                                Some(Value::Real(v)) => Some(*v),
                                _ => None,
                            });
                            match (a, b, c, d, e) {
                                (Some(a), Some(b), Some(c), Some(d), Some(e)) => {
                                    let central = (a - b) / (2.0 * small);
                                    let sides =
                                        [(c - f0) / large, (f0 - d) / large, (e - f0) / global];
                                    sides.iter().all(|s| agree(central, *s)).then_some(central)
                                }
                                _ => None,
                            }
                        }
                        _ => None,
                    };
                    let entry = seen.entry((u, kvr)).or_default();
                    entry.moved |= moved;
                    entry.factors.push((tag.0, tag.1, factor));
                }
            }
            other => {
                let tries: Vec<Point<M>> =
                    alternatives(kv, &other, self.names, self.resources.is_some())
                        .iter()
                        .filter_map(&eval)
                        .collect();
                for &u in unknowns {
                    let f0 = read(self.table, &base.values, u);
                    let moved = tries.iter().any(|p| moves(&f0, &read(self.table, &p.values, u)));
                    let entry = seen.entry((u, kvr)).or_default();
                    entry.moved |= moved;
                    if moved {
                        entry.factors.push((tag.0, tag.1, None));
                    }
                }
            }
        }
    }
}

/// The kind of a dependency from what was seen (`initial`: only dependent or constant,
/// section 2.2.8).
fn kind(seen: &Seen, initial: bool) -> DependencyKind {
    let mut by_set: BTreeMap<usize, f64> = BTreeMap::new();
    let mut tunable = false;
    for &(set, varied, factor) in &seen.factors {
        let Some(f) = factor else { return DependencyKind::Dependent };
        if varied {
            continue;
        }
        match by_set.get(&set) {
            Some(g) if !agree(*g, f) => return DependencyKind::Dependent,
            Some(_) => {}
            None => {
                by_set.insert(set, f);
            }
        }
    }
    for &(set, varied, factor) in &seen.factors {
        if let (true, Some(f), Some(g)) = (varied, factor, by_set.get(&set)) {
            tunable |= !agree(f, *g);
        }
    }
    let Some(first) = by_set.values().next().copied() else { return DependencyKind::Dependent };
    let constant = !tunable && by_set.values().all(|f| agree(*f, first));
    match (constant, tunable, initial) {
        (true, _, _) => DependencyKind::Constant,
        (false, _, true) => DependencyKind::Dependent,
        (false, true, false) => DependencyKind::Tunable,
        (false, false, false) => DependencyKind::Fixed,
    }
}

/// The dependencies of the unknowns of `md`, `M`'s description, its files looked up in
/// `resources` (the folder its [`fmi_glue::ModelInfo::resources`] are in; without it, String
/// parameters keep their start).
pub fn dependencies<M: Model>(md: &ModelDescription, resources: Option<&Path>) -> Dependencies {
    let table = M::VARIABLES;
    let pairs = variables::states_and_derivatives(table);
    let states: Vec<usize> = pairs.iter().map(|(s, _)| *s as usize).collect();
    let derivatives: Vec<usize> = pairs.iter().map(|(_, d)| *d as usize).collect();
    let finder = Finder::<M> {
        table,
        resources,
        names: M::INFO.resources,
        running_phase: if states.is_empty() { Phase::BetweenSteps } else { Phase::SolverTrial },
        nx: states.len(),
        states: states.clone(),
        _model: std::marker::PhantomData,
    };
    let outputs: Vec<usize> =
        (0..table.len()).filter(|&i| table[i].causality == Causality::Output).collect();
    let running: Vec<usize> = outputs.iter().chain(&derivatives).copied().collect();
    let initial: Vec<usize> = md.initial_unknown_indices().into_iter().map(|i| i - 1).collect();
    let settable: Vec<usize> = (0..table.len()).filter(|&i| table[i].is_settable()).collect();
    let tunable: Vec<usize> = settable
        .iter()
        .copied()
        .filter(|&i| {
            table[i].causality == Causality::Parameter
                && table[i].variability == model_description::Variability::Tunable
                && table[i].is_real()
        })
        .collect();
    let discrete: Vec<(usize, Vec<Value>)> = settable
        .iter()
        .filter(|&&i| !table[i].is_real())
        .map(|&i| (i, choices(&table[i], M::INFO.resources, resources.is_some())))
        .collect();
    let mut draws = Draws(0x9e37_79b9_7f4a_7c15);
    let mut running_seen = BTreeMap::new();
    let mut initial_seen = BTreeMap::new();
    let mut set = 0;
    for combination in product(&discrete) {
        for draw in 0..=DRAWS {
            let mut start = start_values::<M>();
            for (vr, value) in &combination {
                write(table, &mut start, *vr, value);
            }
            if draw > 0 {
                for &i in settable.iter().filter(|&&i| table[i].is_real()) {
                    let x = start.reals()[i];
                    let u = draws.next();
                    start.reals_mut()[i] =
                        if x == 0.0 { SPREAD * u } else { x * (1.0 + SPREAD * u) };
                }
            }
            let Some(first) = finder.start(start.clone()) else { continue };
            set += 1;
            // initialization mode: inputs and exact variables, each set before the start
            for &k in &settable {
                let now = read(table, &start, k);
                let eval = |v: &Value| finder.started_with(&first, &start, k, v);
                finder.probe(&first, k, now, &initial, (set, false), &mut initial_seen, eval);
            }
            // the operating points: the start, then along the run with new inputs each time
            let mut points = vec![first.clone()];
            let mut p = first;
            for h in STEPS {
                let inputs: Vec<usize> = settable
                    .iter()
                    .copied()
                    .filter(|&i| table[i].causality == Causality::Input)
                    .collect();
                let tol = M::INFO.default_experiment.tolerance;
                if p.model.step(&mut p.values, h, tol).is_err() {
                    break;
                }
                for &i in inputs.iter().filter(|&&i| table[i].is_real()) {
                    let x = start.reals()[i];
                    p.values.reals_mut()[i] = x + 0.05 * (1.0 + x.abs()) * draws.next();
                }
                if p.model.update(&mut p.values, Phase::BetweenSteps).is_err() {
                    break;
                }
                points.push(p.clone());
            }
            // the tunable parameters changed at the first point: does a factor move?
            let mut varied = points[0].clone();
            for &i in &tunable {
                let x = varied.values.reals()[i];
                varied.values.reals_mut()[i] = x * (1.0 + 0.1 * draws.next()) + 0.01;
            }
            let varied =
                varied.model.update(&mut varied.values, finder.running_phase).ok().map(|_| varied);
            let tagged = points.iter().map(|p| (p, false)).chain(varied.iter().map(|p| (p, true)));
            for (point, is_varied) in tagged {
                let knowns = finder
                    .states
                    .iter()
                    .enumerate()
                    .map(|(i, &vr)| (Known::State(i), vr))
                    .chain(settable.iter().map(|&vr| (Known::Settable(vr), vr)));
                for (known, vr) in knowns {
                    let now = finder.value_of(point, known);
                    let eval = |v: &Value| finder.perturbed(point, known, v);
                    let tag = (set, is_varied);
                    finder.probe(point, vr, now, &running, tag, &mut running_seen, eval);
                }
            }
        }
    }
    let collect = |unknowns: &[usize], seen: &BTreeMap<(usize, usize), Seen>, initial: bool| {
        unknowns
            .iter()
            .map(|&u| {
                let deps = if states.contains(&u) && !initial {
                    vec![]
                } else {
                    seen.range((u, 0)..(u + 1, 0))
                        .filter(|((_, k), s)| s.moved && *k != u)
                        .map(|((_, k), s)| Dependency { known: *k as u32, kind: kind(s, initial) })
                        .collect()
                };
                (u as u32, deps)
            })
            .collect()
    };
    if set == 0 {
        // no parameter set could start: the structure stays unknown (every known)
        return Dependencies::default();
    }
    Dependencies {
        running: collect(&running, &running_seen, false),
        initial: collect(&initial, &initial_seen, true),
    }
}
