//! Motors of a linkage (issue 15, the groundwork of the torso biped's two hip motors): the
//! inputs enter as generalized forces B u from `[[linkage.motor]]` (a torque between two links,
//! or a link and the ground), checked by the power balance — the energy the derived model
//! gains along a driven arc equals ∫ u (q̇_on − q̇_against) dt — and the exact input Jacobian
//! M⁻¹B against central differences; bad motor entries are refused with file:line.

use nalgebra::{SMatrix, SVector, Vector1, Vector4};
use orbitscope::dynamics::control::{ClosedLoop, ControlledField, Feedback};
use orbitscope::dynamics::{HybridSim, SimOptions, StepOutcome};
use orbitscope::systems::compass::model::CompassParams;
use orbitscope::systems::linkage::compass::compass_system;
use orbitscope::systems::linkage::hybrid::{LinkageSystem, MotorSpec};

/// A constant hip torque.
struct Constant(f64);

impl Feedback<4, 1> for Constant {
    fn input(&self, _t_s: f64, _x: &SVector<f64, 4>) -> SVector<f64, 1> {
        Vector1::new(self.0)
    }
    fn input_jacobian(&self, _t_s: f64, _x: &SVector<f64, 4>) -> SMatrix<f64, 1, 4> {
        SMatrix::zeros()
    }
}

/// The compass linkage with a hip motor turning the swing leg against the stance leg.
fn driven() -> LinkageSystem<2> {
    compass_system(&CompassParams::default())
        .unwrap()
        .with_motors(&[MotorSpec {
            name: "hip".into(),
            on: 1,
            against: Some(0),
        }])
        .unwrap()
}

#[test]
fn a_hip_motor_adds_exactly_its_work_to_the_energy() {
    let sys = driven();
    assert_eq!(sys.input_count(), 1);
    let u = 2.5;
    let fb = Constant(u);
    let cl = ClosedLoop {
        plant: &sys,
        feedback: &fb,
    };
    // From mid-stance-ish, a short arc with no strike.
    let x0 = Vector4::new(0.1, -1.0, std::f64::consts::PI - 0.1, 0.5);
    let energy = |x: &SVector<f64, 4>| sys.model().energy_j(&[x[0], x[2]], &[x[1], x[3]]);
    let mut sim = HybridSim::new(&cl, 0.0, x0, SimOptions::with_tol(1e-12)).unwrap();
    let dt = 1e-4;
    let (mut work, mut prev) = (0.0, x0);
    for k in 1..=1500 {
        loop {
            match sim.step(k as f64 * dt).unwrap() {
                StepOutcome::EndTime => break,
                StepOutcome::InternalStep => {}
                StepOutcome::Event(e) => panic!("an event at {} s", e.t_s),
            }
        }
        let x = *sim.state();
        // Trapezoid of the motor's power u (q̇_swing − q̇_stance).
        work += 0.5 * dt * u * ((prev[3] - prev[1]) + (x[3] - x[1]));
        prev = x;
    }
    let gained = energy(&prev) - energy(&x0);
    assert!(work.abs() > 0.1, "the motor did work: {work}");
    assert!(
        (gained - work).abs() < 1e-6 * work.abs().max(1.0),
        "energy gained {gained} J vs motor work {work} J"
    );
    // And without the motor the energy is conserved along the same arc.
    let free = Constant(0.0);
    let cl0 = ClosedLoop {
        plant: &sys,
        feedback: &free,
    };
    let mut sim = HybridSim::new(&cl0, 0.0, x0, SimOptions::with_tol(1e-12)).unwrap();
    while let Ok(StepOutcome::InternalStep) = sim.step(0.15) {}
    assert!((energy(sim.state()) - energy(&x0)).abs() < 1e-9);
}

#[test]
fn the_input_jacobian_is_m_inverse_b() {
    let sys = driven();
    let x = Vector4::new(0.15, -1.1, 2.9, -0.3);
    let u = Vector1::new(0.7);
    let (fx, fu) = ControlledField::<4, 1>::field_u_jacobians(&sys, 0.0, &x, &u);
    let h = 1e-6;
    let fd_u = (sys.field_u(0.0, &x, &Vector1::new(u[0] + h))
        - sys.field_u(0.0, &x, &Vector1::new(u[0] - h)))
        / (2.0 * h);
    assert!((fu.column(0) - fd_u).amax() < 1e-7, "{fu} vs {fd_u}");
    // The rates do not depend on u; the field is affine in u.
    assert_eq!(fu[(0, 0)], 0.0);
    assert_eq!(fu[(2, 0)], 0.0);
    for j in 0..4 {
        let mut e = Vector4::zeros();
        e[j] = h;
        let col = (sys.field_u(0.0, &(x + e), &u) - sys.field_u(0.0, &(x - e), &u)) / (2.0 * h);
        assert!((fx.column(j) - col).amax() < 1e-6, "∂f/∂x_{j}");
    }
}

#[test]
fn motor_entries_are_validated() {
    let base = orbitscope::scenario::builtin_text("compass-linkage")
        .unwrap()
        .replace("kind = \"compass-linkage\"", "kind = \"linkage\"");
    let with = |motor: &str| format!("{base}\n{motor}");
    let ok =
        with("[[linkage.motor]]\nname = \"hip\"\non = \"swing leg\"\nagainst = \"stance leg\"\n");
    let sc = orbitscope::scenario::parse("m.toml", &ok).unwrap();
    let c: orbitscope::systems::linkage::LinkageConfig = sc.config();
    let d = &c.files[0].1;
    assert_eq!(
        d.motors,
        vec![MotorSpec {
            name: "hip".into(),
            on: 1,
            against: Some(0)
        }]
    );
    for (motor, says) in [
        (
            "[[linkage.motor]]\nname = \"hip\"\non = \"knee\"\n",
            "linkage.motor.on = \"knee\" is out of range: it must be the name of a link",
        ),
        (
            "[[linkage.motor]]\nname = \"hip\"\non = \"swing leg\"\nagainst = \"swing leg\"\n",
            "another link than `on`",
        ),
        (
            "[[linkage.motor]]\nname = \"a\"\non = \"swing leg\"\n[[linkage.motor]]\nname = \"a\"\non = \"stance leg\"\n",
            "a name no other motor has",
        ),
    ] {
        let e = orbitscope::scenario::parse("m.toml", &with(motor))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("m.toml:") && e.contains(says), "{e}");
    }
}
