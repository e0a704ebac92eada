//! `bench SO XML jacobian`: a directional derivative against an evaluation, the Jacobian
//! against forward differences.

use super::*;

/// The cost of exact derivatives through the C ABI, Model Exchange at the paper's start, in
/// rounds interleaved: one evaluation (fmi2SetContinuousStates, fmi2GetDerivatives and
/// fmi2GetReal of every output) against one directional derivative (fmi2GetDirectionalDerivative
/// of every derivative and output along one known), and the whole Jacobian on the states and
/// v_ref: one directional derivative per known against the known count + 1 evaluations of
/// forward differences.
///
/// # Safety
/// The loaded library is an FMU whose functions have the standard's types, and the
/// instances passed in are live.
pub(crate) unsafe fn jacobian_cost(bench: &Bench, vars: &[(String, u32)]) {
    // SAFETY: jacobian_cost's contract (its # Safety), which its caller keeps
    unsafe {
        let f = &bench.lib.f;
        let c = (f.fmi2Instantiate)(
            c"jacobian".as_ptr(),
            0,
            bench.guid.as_ptr(),
            null(),
            &bench.callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0);
        (f.fmi2EnterInitializationMode)(c);
        (f.fmi2ExitInitializationMode)(c);
        let mut info = fmu_importer::EventInfo::default();
        (f.fmi2NewDiscreteStates)(c, &mut info);
        (f.fmi2EnterContinuousTimeMode)(c);
        let pairs = states_and_derivatives(Robot::VARIABLES);
        let nx = pairs.len();
        let v_ref = vars.iter().find(|(n, _)| n == "v_ref").expect("v_ref").1;
        let knowns: Vec<u32> = pairs.iter().map(|(x, _)| *x).chain([v_ref]).collect();
        let unknowns: Vec<u32> =
            pairs.iter().map(|(_, d)| *d).chain(bench.outputs.iter().copied()).collect();
        let mut x = vec![0.0; nx];
        (f.fmi2GetContinuousStates)(c, x.as_mut_ptr(), nx);
        let (mut dx, mut out) = (vec![0.0; nx], vec![0.0; bench.outputs.len()]);
        let mut sens = vec![0.0; unknowns.len()];
        let evaluate = |x: &[f64], dx: &mut [f64], out: &mut [f64]| {
            (f.fmi2SetContinuousStates)(c, x.as_ptr(), nx);
            assert_eq!((f.fmi2GetDerivatives)(c, dx.as_mut_ptr(), nx), OK);
            (f.fmi2GetReal)(c, bench.outputs.as_ptr(), bench.outputs.len(), out.as_mut_ptr());
        };
        let n = 4000;
        let (mut eval, mut dir, mut ad, mut fd) = (vec![], vec![], vec![], vec![]);
        for _ in 0..31 {
            let t = Instant::now();
            for _ in 0..n {
                evaluate(black_box(&x), &mut dx, &mut out);
            }
            eval.push(t.elapsed().as_secs_f64() / n as f64 * 1e9);
            let t = Instant::now();
            for k in 0..n {
                let known = &knowns[k % knowns.len()..][..1];
                let status = (f.fmi2GetDirectionalDerivative)(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    known.as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    sens.as_mut_ptr(),
                );
                assert_eq!(status, OK);
            }
            dir.push(t.elapsed().as_secs_f64() / n as f64 * 1e9);
            let jacobians = n / knowns.len();
            let t = Instant::now();
            for _ in 0..jacobians {
                for known in &knowns {
                    (f.fmi2GetDirectionalDerivative)(
                        c,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        known,
                        1,
                        [1.0].as_ptr(),
                        sens.as_mut_ptr(),
                    );
                    black_box(&sens);
                }
            }
            ad.push(t.elapsed().as_secs_f64() / jacobians as f64 * 1e9);
            let t = Instant::now();
            for _ in 0..jacobians {
                evaluate(&x, &mut dx, &mut out);
                for k in 0..nx {
                    let mut moved = x.clone();
                    moved[k] += 1e-7 * (1.0 + x[k].abs());
                    evaluate(&moved, &mut dx, &mut out);
                    black_box(&dx);
                }
                (f.fmi2SetReal)(c, &v_ref, 1, [1.0 + 1e-7].as_ptr());
                evaluate(&x, &mut dx, &mut out);
                (f.fmi2SetReal)(c, &v_ref, 1, [1.0].as_ptr());
            }
            fd.push(t.elapsed().as_secs_f64() / jacobians as f64 * 1e9);
        }
        (f.fmi2FreeInstance)(c);
        // FMI 3.0: one adjoint product J^T w (all unknowns, all knowns) against one direction
        let f3 = bench.lib.fmi3().expect("the FMI 3.0 functions");
        let c = f3.model_exchange(c"adjoint", &bench.guid, None);
        assert!(!c.is_null());
        (f3.fmi3EnterInitializationMode)(c, false, 0.0, 0.0, false, 0.0);
        (f3.fmi3ExitInitializationMode)(c);
        (f3.fmi3EnterContinuousTimeMode)(c);
        let w = vec![1.0; unknowns.len()];
        let mut jtw = vec![0.0; knowns.len()];
        let (mut dir3, mut adj) = (vec![], vec![]);
        for _ in 0..31 {
            let t = Instant::now();
            for k in 0..n {
                let known = &knowns[k % knowns.len()..][..1];
                let status = (f3.fmi3GetDirectionalDerivative)(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    known.as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    1,
                    sens.as_mut_ptr(),
                    sens.len(),
                );
                assert_eq!(status, OK);
            }
            dir3.push(t.elapsed().as_secs_f64() / n as f64 * 1e9);
            let products = n / knowns.len();
            let t = Instant::now();
            for _ in 0..products {
                let status = (f3.fmi3GetAdjointDerivative)(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    knowns.as_ptr(),
                    knowns.len(),
                    w.as_ptr(),
                    w.len(),
                    jtw.as_mut_ptr(),
                    jtw.len(),
                );
                assert_eq!(status, OK);
                black_box(&jtw);
            }
            adj.push(t.elapsed().as_secs_f64() / products as f64 * 1e9);
        }
        (f3.fmi3FreeInstance)(c);
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let ratio = |a: &[f64], b: &[f64]| median(a.iter().zip(b).map(|(a, b)| a / b).collect());
        let (d3, aj) = (min(&dir3), min(&adj));
        let (e, d, a, fdm) = (min(&eval), min(&dir), min(&ad), min(&fd));
        println!(
        "derivatives (Model Exchange at the start, {} unknowns, {} knowns; fastest of 31 rounds, \
         ratios the median of the rounds'):",
        unknowns.len(),
        knowns.len()
    );
        println!(
            "  one evaluation {e:.0} ns, one directional derivative {d:.0} ns: {:.2}x",
            ratio(&dir, &eval)
        );
        println!(
            "  the Jacobian: {} directional derivatives {a:.0} ns, {} evaluations (forward \
         differences) {fdm:.0} ns: {:.2}x",
            knowns.len(),
            knowns.len() + 1,
            ratio(&ad, &fd)
        );
        println!(
        "  FMI 3.0: one directional derivative {d3:.0} ns, one adjoint product J^T w over the {} \
         knowns {aj:.0} ns: {:.2}x (a forward pass per known)",
        knowns.len(),
        ratio(&adj, &dir3)
    );
        println!(
        "result derivatives eval_ns={e:.1} directional_ns={d:.1} ratio={:.3} jacobian_ad_ns={a:.1} \
         jacobian_fd_ns={fdm:.1} jacobian_ratio={:.3} fmi3_directional_ns={d3:.1} \
         adjoint_ns={aj:.1} adjoint_ratio={:.3}",
        ratio(&dir, &eval),
        ratio(&ad, &fd),
        ratio(&adj, &dir3)
    );
    }
}
