//! `bench SO XML libm`: the system's libm against the `libm` crate (musl's algorithms in
//! pure Rust, the same bits on every platform), for issue 27's question of a portable libm.
//! Per call: sincos and atan2 on the paper run's range of arguments. In the model's closed
//! loop: the paper's 20 s by RK4 at 1 ms through `ClosedLoop::evaluate_in` (80 000
//! evaluations), with `f64` and with a scalar whose sin_cos and atan2 are the crate's,
//! interleaved, fastest of 15 rounds; and how many of the run's values differ.

use std::hint::black_box;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};
use std::time::Instant;

use diffdrive_model::closed_loop::{ClosedLoop, FULL};
use diffdrive_model::Real;

/// f64 with the `libm` crate's sin_cos and atan2.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Lm(f64);

impl From<f64> for Lm {
    fn from(x: f64) -> Self {
        Lm(x)
    }
}
macro_rules! ops {
    ($($tr:ident $f:ident),*) => {$(
        impl $tr for Lm {
            type Output = Lm;
            #[inline(always)]
            fn $f(self, o: Lm) -> Lm { Lm(self.0.$f(o.0)) }
        }
        impl $tr<f64> for Lm {
            type Output = Lm;
            #[inline(always)]
            fn $f(self, o: f64) -> Lm { Lm(self.0.$f(o)) }
        }
    )*};
}
ops!(Add add, Sub sub, Mul mul, Div div);
impl Neg for Lm {
    type Output = Lm;
    #[inline(always)]
    fn neg(self) -> Lm {
        Lm(-self.0)
    }
}
impl AddAssign for Lm {
    #[inline(always)]
    fn add_assign(&mut self, o: Lm) {
        self.0 += o.0;
    }
}
impl Real for Lm {
    #[inline(always)]
    fn re(self) -> f64 {
        self.0
    }
    #[inline(always)]
    fn sin_cos(self) -> (Lm, Lm) {
        let (s, c) = libm::sincos(self.0);
        (Lm(s), Lm(c))
    }
    #[inline(always)]
    fn sqrt(self) -> Lm {
        Lm(self.0.sqrt())
    }
    #[inline(always)]
    fn atan2(self, x: Lm) -> Lm {
        Lm(libm::atan2(self.0, x.0))
    }
    #[inline(always)]
    fn abs(self) -> Lm {
        Lm(self.0.abs())
    }
    #[inline(always)]
    fn floor(self) -> Lm {
        Lm(self.0.floor())
    }
    fn seeded(self) -> Lm {
        self
    }
    fn tangent(self) -> f64 {
        0.0
    }
    fn with_value(self, re: f64) -> Lm {
        Lm(re)
    }
}

/// The paper's run by RK4 at 1 ms, 10 steps per 10 ms point: e_y, e_theta, e_omega,
/// rho_hat at the 2001 points.
fn run<T: Real>(cl: &ClosedLoop<T>, s0: [T; FULL]) -> Vec<[f64; 4]> {
    let (h, v_ref) = (1e-3, T::from(1.0));
    let eval = |s: &[T; FULL]| cl.evaluate_in(s, v_ref, false).expect("the paper's run");
    let read = |o: &diffdrive_model::closed_loop::Outputs<T>| {
        [o.e_y.re(), o.e_theta.re(), o.control.e_omega.re(), o.rho_hat.re()]
    };
    let axpy = |s: &[T; FULL], k: &[T; FULL], a: f64| std::array::from_fn(|i| s[i] + k[i] * a);
    let (mut s, (mut k1, o)) = (s0, eval(&s0));
    let mut out = vec![read(&o)];
    for _ in 0..2000 {
        for j in 0..10 {
            let k2 = eval(&axpy(&s, &k1, h / 2.0)).0;
            let k3 = eval(&axpy(&s, &k2, h / 2.0)).0;
            let k4 = eval(&axpy(&s, &k3, h)).0;
            s = std::array::from_fn(|i| s[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (h / 6.0));
            let (k, o) = eval(&s);
            k1 = k;
            if j == 9 {
                out.push(read(&o));
            }
        }
    }
    out
}

fn per_call(n: usize) -> [f64; 4] {
    // theta over the run's range, and atan2 of a unit vector near the path's tangent
    let mut seed = 0x1234_5678_9abc_def0u64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let theta: Vec<f64> = (0..n).map(|_| uniform() * 12.0).collect();
    let angle: Vec<(f64, f64)> = (0..n).map(|_| ((uniform() - 0.5) * 1.2).sin_cos()).collect();
    let ns = |start: Instant| start.elapsed().as_secs_f64() / n as f64 * 1e9;
    let (mut acc, start) = (0.0, Instant::now());
    let both = |(s, c): (f64, f64)| s + c;
    theta.iter().for_each(|&x| acc += both(black_box(x).sin_cos()));
    let glibc_sincos = ns(start);
    let start = Instant::now();
    theta.iter().for_each(|&x| acc += both(libm::sincos(black_box(x))));
    let crate_sincos = ns(start);
    let start = Instant::now();
    angle.iter().for_each(|&(y, x)| acc += black_box(y).atan2(x));
    let glibc_atan2 = ns(start);
    let start = Instant::now();
    angle.iter().for_each(|&(y, x)| acc += libm::atan2(black_box(y), x));
    black_box(acc);
    [glibc_sincos, crate_sincos, glibc_atan2, ns(start)]
}

pub fn report() {
    let cl = crate::paths::closed_loop(0);
    let init = diffdrive_model::paper::START;
    let s0: [f64; FULL] = cl.initial_state_in(&init).expect("the paper's start");
    let lifted = cl.lift::<Lm>();
    let s0_lm = s0.map(Lm);
    let (mut system, mut portable, mut calls) = (vec![], vec![], vec![]);
    let (mut a, mut b) = (vec![], vec![]);
    for _ in 0..15 {
        let start = Instant::now();
        a = run(&cl, black_box(s0));
        system.push(start.elapsed().as_secs_f64() * 1e6);
        let start = Instant::now();
        b = run(&lifted, black_box(s0_lm));
        portable.push(start.elapsed().as_secs_f64() * 1e6);
        calls.push(per_call(200_000));
    }
    let differ = a.iter().flatten().zip(b.iter().flatten()).filter(|(x, y)| x != y).count();
    let deviation = a.iter().flatten().zip(b.iter().flatten()).map(|(x, y)| (x - y).abs());
    let deviation = deviation.fold(0.0, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let call = |k: usize| min(&calls.iter().map(|c| c[k]).collect::<Vec<_>>());
    let ratio = crate::median(portable.iter().zip(&system).map(|(p, s)| p / s).collect());
    println!(
        "libm: per call sincos {:.1} ns (system) against {:.1} (libm crate), atan2 {:.1} \
         against {:.1}; the paper's run by RK4 at 1 ms in the model's closed loop {:.0} us \
         against {:.0} us (libm crate / system {ratio:.3}, median of 15 rounds); {differ} of \
         the {} values of e_y, e_theta, e_omega, rho_hat differ, by at most {deviation:.1e}",
        call(0),
        call(1),
        call(2),
        call(3),
        min(&system),
        min(&portable),
        4 * a.len()
    );
    println!(
        "result libm system_us={:.1} crate_us={:.1} crate_over_system={ratio:.4} differ={differ} \
         max_deviation={deviation:e}",
        min(&system),
        min(&portable)
    );
}
