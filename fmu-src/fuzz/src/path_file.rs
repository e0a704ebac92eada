//! The path-file parsers' program: each input is, by its first byte, an OpenDRIVE plan view
//! (even) or a segment table (odd), the rest its text. A parser must answer every input,
//! with a chain or a refusal that names the file, and never crash or panic; a chain it
//! gives must be evaluable and projectable anywhere near it, with finite results.

use std::path::Path;

use diffdrive_model::path::file::{csv, opendrive};
use diffdrive_model::path::Heading;

/// Parses one input, then probes the chain it gives.
pub fn run(data: &[u8]) {
    let Some((kind, rest)) = data.split_first() else { return };
    let text = String::from_utf8_lossy(rest);
    let file = Path::new("fuzzed");
    let parsed = if kind % 2 == 0 {
        opendrive(&text, file).map(|read| read.chain)
    } else {
        csv(&text, file)
    };
    let chain = match parsed {
        Ok(chain) => chain,
        Err(e) => {
            assert!(e.to_string().starts_with("fuzzed"), "a refusal names the file: {e}");
            return;
        }
    };
    let length = chain.length();
    assert!(length.is_finite() && length > 0.0);
    for k in -2..=12 {
        let s = length * k as f64 / 10.0;
        let p = chain.point(s);
        assert!(p.x.is_finite() && p.y.is_finite() && p.curvature.is_finite(), "{s}: {p:?}");
        // a pose beside the path, projected from a guess a little off
        let (x, y) = (p.x - 0.1 * p.tangent.1, p.y + 0.1 * p.tangent.0);
        let projection = chain.project(x, y, &Heading::new(p.heading), s + 0.01);
        assert!(projection.e_y.is_finite() || projection.clearance() <= 0.0, "{projection:?}");
        let _ = chain.joint_between(s, s + length / 7.0);
        assert!(chain.joint_indicator(s).is_finite());
    }
}
