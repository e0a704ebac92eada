//! `bench SO XML dual`: the model's own dual numbers (`diffdrive_model::Dual`) against the
//! num-dual crate's `Dual64`, the two candidates for the derivatives, on the same code: the
//! closed loop's right-hand side and outputs along one direction of the state (the paper's
//! circle, its start and a state along the run), interleaved, fastest of 31 rounds.

use std::hint::black_box;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};
use std::time::Instant;

use diffdrive_model::closed_loop::{ClosedLoop, FULL};
use diffdrive_model::{Dual, Real};
use num_dual::{Dual64, DualNum};

/// num-dual's first-order dual number behind the model's scalar trait.
#[derive(Clone, Copy, Debug)]
struct Nd(Dual64);

impl Default for Nd {
    fn default() -> Self {
        Nd(Dual64::from_re(0.0))
    }
}
impl PartialEq for Nd {
    fn eq(&self, o: &Self) -> bool {
        self.0.re == o.0.re && self.0.eps == o.0.eps
    }
}
impl From<f64> for Nd {
    fn from(x: f64) -> Self {
        Nd(Dual64::from_re(x))
    }
}
macro_rules! ops {
    ($($tr:ident $f:ident),*) => {$(
        impl $tr for Nd {
            type Output = Nd;
            #[inline(always)]
            fn $f(self, o: Nd) -> Nd { Nd(self.0.$f(o.0)) }
        }
        impl $tr<f64> for Nd {
            type Output = Nd;
            #[inline(always)]
            fn $f(self, o: f64) -> Nd { Nd(self.0.$f(o)) }
        }
    )*};
}
ops!(Add add, Sub sub, Mul mul, Div div);
impl Neg for Nd {
    type Output = Nd;
    #[inline(always)]
    fn neg(self) -> Nd {
        Nd(-self.0)
    }
}
impl AddAssign for Nd {
    #[inline(always)]
    fn add_assign(&mut self, o: Nd) {
        self.0 += o.0;
    }
}
impl Real for Nd {
    #[inline(always)]
    fn re(self) -> f64 {
        self.0.re
    }
    #[inline(always)]
    fn sin_cos(self) -> (Nd, Nd) {
        let (s, c) = self.0.sin_cos();
        (Nd(s), Nd(c))
    }
    #[inline(always)]
    fn sqrt(self) -> Nd {
        Nd(self.0.sqrt())
    }
    #[inline(always)]
    fn atan2(self, x: Nd) -> Nd {
        Nd(self.0.atan2(x.0))
    }
    #[inline(always)]
    fn abs(self) -> Nd {
        if self.0.re < 0.0 {
            -self
        } else {
            self
        }
    }
    #[inline(always)]
    fn floor(self) -> Nd {
        Nd(Dual64::from_re(self.0.re.floor()))
    }
    fn seeded(self) -> Nd {
        Nd(self.0.derivative())
    }
    fn tangent(self) -> f64 {
        self.0.eps
    }
    fn with_value(self, re: f64) -> Nd {
        Nd(Dual64::new(re, self.0.eps))
    }
}

fn time<T: Real>(cl: &ClosedLoop<T>, states: &[[T; FULL]], v_ref: T, n: usize) -> (f64, f64) {
    let start = Instant::now();
    let mut sum = 0.0;
    for k in 0..n {
        let s = black_box(&states[k % states.len()]);
        let (rate, out) = cl.evaluate_in(s, v_ref, true).expect("evaluates");
        sum += rate[3].tangent() + out.control.tau1.tangent();
    }
    (start.elapsed().as_secs_f64() / n as f64 * 1e9, sum)
}

pub fn report() {
    let cl = crate::paths::closed_loop(0);
    // every second of the paper's run, each along every state direction
    let points: Vec<_> = crate::paths::states(&cl).into_iter().step_by(100).collect();
    let ours: Vec<[Dual; FULL]> = (0..FULL)
        .flat_map(|k| {
            points.iter().map(move |s| {
                std::array::from_fn(|i| Dual::new(s[i], if i == k { 1.0 } else { 0.0 }))
            })
        })
        .collect();
    let theirs: Vec<[Nd; FULL]> =
        ours.iter().map(|s| s.map(|d| Nd(Dual64::new(d.re, d.du)))).collect();
    let (a, b) = (cl.lift::<Dual>(), cl.lift::<Nd>());
    let n = 20_000;
    let (mut own, mut crate_, mut plain) = (vec![], vec![], vec![]);
    let f64_states: Vec<[f64; FULL]> =
        points.iter().map(|s| std::array::from_fn(|i| s[i])).collect();
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..31 {
        let (t, x) = time(&a, &ours, Dual::from(1.0), n);
        own.push(t);
        s1 = x;
        let (t, x) = time(&b, &theirs, Nd::from(1.0), n);
        crate_.push(t);
        s2 = x;
        plain.push(time(&cl, &f64_states, 1.0, n).0);
    }
    assert!((s1 - s2).abs() <= 1e-9 * s1.abs().max(1.0), "the same derivatives: {s1} {s2}");
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let ratio = |a: &[f64], b: &[f64]| crate::median(a.iter().zip(b).map(|(a, b)| a / b).collect());
    println!(
        "dual numbers (ClosedLoop::evaluate_in along one state direction, fastest of 31 rounds): \
         f64 {:.1} ns, the model's Dual {:.1} ns, num-dual's Dual64 {:.1} ns; Dual64/Dual {:.3}, \
         Dual/f64 {:.3} (medians of the rounds' ratios)",
        min(&plain),
        min(&own),
        min(&crate_),
        ratio(&crate_, &own),
        ratio(&own, &plain)
    );
    println!(
        "result dual f64_ns={:.2} own_ns={:.2} num_dual_ns={:.2} num_dual_over_own={:.4} own_over_f64={:.4}",
        min(&plain),
        min(&own),
        min(&crate_),
        ratio(&crate_, &own),
        ratio(&own, &plain)
    );
}
