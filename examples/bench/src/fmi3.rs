//! `bench SO XML fmi3`: the same scenario through the FMI 3.0 functions against FMI 2.0.

use super::*;

impl Bench {
    /// Seconds for the whole scenario through the FMI 3.0 functions of the same library.
    ///
    /// # Safety
    /// The loaded library is an FMU whose functions have the standard's types, and the
    /// instances passed in are live.
    unsafe fn run_fmi3(&self, h: f64) -> (f64, f64) {
        // SAFETY: run_fmi3's contract (its # Safety), which its caller keeps
        unsafe {
            let f = self.lib.fmi3().unwrap_or_else(|e| panic!("{e}"));
            let c = f.co_simulation(c"bench", &self.guid, None);
            assert!(!c.is_null());
            assert_eq!((f.fmi3EnterInitializationMode)(c, false, 0.0, 0.0, true, STOP), OK);
            assert_eq!((f.fmi3ExitInitializationMode)(c), OK);
            let n = (STOP / h).round() as usize;
            let mut out = vec![0.0; self.outputs.len()];
            let (mut event, mut stop, mut early, mut last) = (false, false, false, 0.0);
            let start = Instant::now();
            let mut t = 0.0;
            for _ in 0..n {
                (f.fmi3DoStep)(c, t, h, true, &mut event, &mut stop, &mut early, &mut last);
                let k = self.outputs.len();
                (f.fmi3GetFloat64)(c, self.outputs.as_ptr(), k, out.as_mut_ptr(), k);
                t += h;
            }
            let secs = start.elapsed().as_secs_f64();
            black_box(&out);
            (f.fmi3FreeInstance)(c);
            (secs, out[5])
        }
    }
}

/// `bench SO XML fmi3`: FMI 3.0 against FMI 2.0 stepping, interleaved.
pub(crate) fn fmi3_against_fmi2(bench: &Bench) {
    println!("{:>8} {:>14} {:>14} {:>10}", "step", "FMI 2 ns/step", "FMI 3 ns/step", "3/2");
    for h in [1e-4, 1e-3, 1e-2] {
        let n = (STOP / h).round();
        let reps = if h < 1e-3 { 9 } else { 41 };
        let (mut two, mut three) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            // SAFETY: run_fmu makes, runs and frees its own FMI 2.0 instance
            let (a, e2) = unsafe { bench.run_fmu(h) };
            // SAFETY: run_fmi3 makes, runs and frees its own FMI 3.0 instance
            let (b, e3) = unsafe { bench.run_fmi3(h) };
            assert_eq!(e2, e3, "both standards compute the same numbers");
            two.push(a / n * 1e9);
            three.push(b / n * 1e9);
        }
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let (a, b) = (min(&two), min(&three));
        let ratio_median = median(three) / median(two);
        println!("{h:>8} {a:>14.1} {b:>14.1} {:>10.3}", b / a);
        println!(
            "result fmi3 step={h} fmi2_ns={a:.2} fmi3_ns={b:.2} ratio={:.4} ratio_median={ratio_median:.4}",
            b / a
        );
    }
}
