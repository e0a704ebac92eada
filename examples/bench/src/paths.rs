//! The cost of one right-hand-side evaluation of the closed loop (projection, control law,
//! plant: `ClosedLoop::evaluate`) on each built-in path against the paper's circle, over
//! the states of each path's own 20 s run, timed interleaved, medians of the repeats.

use std::hint::black_box;
use std::time::Instant;

use diffdrive_model::closed_loop::at;
use diffdrive_model::closed_loop::{ClosedLoop, LoopState};
use diffdrive_model::integrator::Solver;
use diffdrive_model::paper;
use diffdrive_model::path::{Heading, Path, Track};

/// The built-in paths by `path_type`, and (-1) a road of one OpenDRIVE paramPoly3.
const PATHS: [(&str, i32); 5] = [
    ("circle", 0),
    ("lane change", 2),
    ("figure-eight", 3),
    ("rounded rectangle", 4),
    ("paramPoly3", -1),
];

/// 30 m of u = p, v = 0.02 p^2 - 0.0008 p^3 (pRange arcLength): curvature 0.04 to -0.08 1/m.
const PARAM_POLY3: &str = r#"<OpenDRIVE><road id="1" length="30"><planView>
<geometry s="0" x="0" y="0" hdg="0" length="30"><paramPoly3 aU="0" bU="1" cU="0" dU="0"
aV="0" bV="0" cV="0.02" dV="-0.0008" pRange="arcLength"/></geometry>
</planView></road></OpenDRIVE>"#;

pub fn closed_loop(path_type: i32) -> ClosedLoop {
    if path_type >= 0 {
        return paper::closed_loop(path_type);
    }
    let file = std::path::Path::new("paramPoly3.xodr");
    let read = diffdrive_model::path::file::opendrive(PARAM_POLY3, file).expect("the road");
    ClosedLoop { path: Path::Chain(std::sync::Arc::new(read.chain)), ..paper::closed_loop(1) }
}

/// The states of the paper's run on the path, every 10 ms.
pub fn states(cl: &ClosedLoop) -> Vec<LoopState> {
    let init = paper::START;
    let mut s = cl.initial_state(&init).expect("the paper's start");
    let mut out = vec![s];
    for _ in 0..2000 {
        s = cl.advance(s, None, 1.0, 0.01, Solver::Rk4 { max_step: 1e-3 }).expect("a run").state;
        out.push(s);
    }
    out
}

pub fn report() {
    let loops: Vec<(ClosedLoop, Vec<LoopState>)> =
        PATHS.iter().map(|&(_, k)| closed_loop(k)).map(|cl| (cl.clone(), states(&cl))).collect();
    let mut ns = vec![Vec::new(); PATHS.len()];
    for _ in 0..31 {
        for (k, (cl, states)) in loops.iter().enumerate() {
            let start = Instant::now();
            for _ in 0..20 {
                for s in states {
                    black_box(cl.evaluate(black_box(s), 1.0).ok());
                }
            }
            ns[k].push(start.elapsed().as_nanos() as f64 / (20 * states.len()) as f64);
        }
    }
    // the projection alone, on the same states
    let mut projection = vec![Vec::new(); PATHS.len()];
    for _ in 0..31 {
        for (k, (cl, states)) in loops.iter().enumerate() {
            let poses: Vec<(f64, f64, Heading, Track)> = states
                .iter()
                .map(|s| {
                    let track = Track { branch: (s[at::B_X], s[at::B_Y]), s: s[at::S] };
                    (s[at::X], s[at::Y], Heading::new(s[at::THETA]), track)
                })
                .collect();
            let start = Instant::now();
            for _ in 0..20 {
                for (x, y, h, t) in &poses {
                    black_box(cl.path.project(black_box(*x), *y, h, *t).ok());
                }
            }
            projection[k].push(start.elapsed().as_nanos() as f64 / (20 * states.len()) as f64);
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let circle = median(ns[0].clone());
    println!("right-hand side (ClosedLoop::evaluate) per path, interleaved, median of 31:");
    let circle_projection = median(projection[0].clone());
    println!(
        "{:>18} {:>10} {:>10} {:>14} {:>10}",
        "path", "ns/eval", "/circle", "ns/projection", "/circle"
    );
    for (k, &(name, _)) in PATHS.iter().enumerate() {
        let m = median(ns[k].clone());
        let p = median(projection[k].clone());
        println!(
            "{name:>18} {m:>10.1} {:>10.3} {p:>14.1} {:>10.3}",
            m / circle,
            p / circle_projection
        );
        println!("paths name={} ns={m:.2} ratio={:.4}", name.replace(' ', "-"), m / circle);
    }
}

/// `bench SO XML roads FILE`: the time to read and build a road of the OpenDRIVE file FILE
/// (`path_file` with `path_road`): its first, middle and last roads, interleaved, median of 11.
pub fn load_report(file: &str) {
    let text = std::fs::read_to_string(file).expect("the road file");
    let ids: Vec<&str> = text
        .match_indices("<road ")
        .filter_map(|(at, _)| {
            let tag = &text[at..at + text[at..].find('>')?];
            let id = tag.split(" id=\"").nth(1)?;
            id.split('"').next()
        })
        .collect();
    let chosen = [ids[0], ids[ids.len() / 2], ids[ids.len() - 1]];
    let mut ms = vec![Vec::new(); chosen.len()];
    for _ in 0..11 {
        for (k, id) in chosen.iter().enumerate() {
            let start = Instant::now();
            let read = diffdrive_model::path::file::load(file, id, None).expect("the road");
            black_box(read);
            ms[k].push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    let name = std::path::Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or(file);
    println!(
        "reading one road of {name} ({} bytes, {} roads), path_file + path_road, median of 11:",
        text.len(),
        ids.len()
    );
    for (k, id) in chosen.iter().enumerate() {
        let mut v = ms[k].clone();
        v.sort_by(f64::total_cmp);
        println!("  road {id:>6}: {:.1} ms", v[v.len() / 2]);
        println!("load file={name} road={id} ms={:.2}", v[v.len() / 2]);
    }
}
