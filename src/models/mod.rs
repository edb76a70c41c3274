//! Small analytic hybrid systems (harmonic oscillator, bouncing ball) used by the tests and
//! benchmarks of the numerical core. The mechanical systems orbitscope explores live in
//! [`crate::systems`], one folder each.

pub mod test_models;
