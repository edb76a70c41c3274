//! Methods generic over any hybrid system (any [`crate::dynamics::HybridSystem`]`<N>`): a
//! system supplies its section, these supply the rest.
//!
//! - [`poincare`]: the return map from a section to itself (the next event), its Jacobian by
//!   the variational equations with the saltation matrix and by central differences, and the
//!   multipliers;
//! - [`basin`]: fates of the starts on a 2-D slice of a section through a fixed point, in
//!   parallel;
//! - [`taylor_tail`]: the basins' exact early exit — a stable fixed point's second-order model
//!   with an error bound that decides when a start first comes within the convergence radius;
//! - [`lqr`]: the hybrid periodic Riccati equation and the transverse LQR of any n and number
//!   of inputs;
//! - [`continuation`]: period-n orbits of a one-parameter family of return maps by Newton
//!   shooting, their natural-parameter continuation in the named parameter with bifurcation
//!   location (period doubling, fold, complex pair turning real) and branch switching;
//! - [`newton`]: Newton shooting for a fixed point of a map with its Jacobian, a halving line
//!   search, used by every gait and cycle finder;
//! - [`transverse`]: the hybrid transverse linearization (A(τ), B(τ), the jump L) from a
//!   system's transverse coordinates, any n and number of inputs;
//! - [`chebyshev`]: Chebyshev series (and piecewise ones) for smooth periodic data;
//! - [`lm`]: Levenberg–Marquardt (and minimum-norm Gauss–Newton) for planning equations.
//!
//! Nothing here knows a particular system, the renderer or the UI.

pub mod basin;
pub mod chebyshev;
pub mod contact;
pub mod continuation;
pub mod lm;
pub mod lqr;
pub mod newton;
pub mod poincare;
pub mod taylor_tail;
pub mod transverse;
