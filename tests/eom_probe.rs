use orbitscope::analysis::compass_gait::{GaitOptions, SectionPoint, find_gait, walk_step};
use orbitscope::models::compass::{CompassBiped, CompassParams, CompassState};
#[test]
fn probe() {
    let p = CompassParams::default();
    let m = CompassBiped::new(p).unwrap();
    let x = CompassState::new(
        0.2031272712840404,
        -1.195905598621918,
        -0.3031272712840445,
        -0.7206661756089291,
    );
    let s = walk_step(&m, &x, &GaitOptions::default(), 0);
    eprintln!("step {:?}", s.map(|s| (s.post, s.duration_s)));
    let g = find_gait(
        &p,
        &SectionPoint::new(x[0], x[1], x[3]),
        &GaitOptions::default(),
    );
    eprintln!(
        "newton from it: {:?}",
        g.map(|g| (g.fixed_point, g.period_s, g.multipliers))
    );
    panic!();
}
