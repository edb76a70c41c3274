//! Mechanical systems as hybrid systems: the passive compass biped, and small analytic test
//! models (harmonic oscillator, bouncing ball) used by tests and benchmarks.

pub mod compass;
pub mod devil_stick;
pub mod test_models;
pub mod toy;
