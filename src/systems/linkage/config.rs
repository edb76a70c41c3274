//! What the linkage systems start from ([`LinkageConfig`]: the descriptions read from files
//! and the perturbation) and what they take ([`descriptor`]: the state's axes of a
//! perturbation or a kick; [`PLANNED`]: a planned linkage's LQR weights).

use std::sync::Arc;

use super::frame::MAX_LINKS;
use super::scenario::LinkageScenario;
use crate::seam::{Axis, Descriptor, Scenario};

/// What the linkage systems start from: the descriptions read from scenario files, by menu
/// entry (a built-in entry not listed starts from its built-in file), and the perturbation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkageConfig {
    /// Descriptions read from files, by the entry their `kind` names.
    pub files: Vec<(Scenario, Arc<LinkageScenario>)>,
    /// The offset of x*(0+) at every reset, in the state's axes (q_0, q̇_0, q_1, …); ignored
    /// when its length is not the scenario's state size.
    pub perturbation: Vec<f64>,
}

impl LinkageConfig {
    /// The description of `scenario`: the file read for it, else its built-in.
    pub fn description(&self, scenario: Scenario) -> Result<Arc<LinkageScenario>, String> {
        if let Some((_, d)) = self.files.iter().find(|(s, _)| *s == scenario) {
            return Ok(d.clone());
        }
        super::scenario::load(scenario.name())
            .map(Arc::new)
            .map_err(|e| e.to_string())
    }

    /// Sets the description of `scenario`.
    pub fn set_file(&mut self, scenario: Scenario, description: LinkageScenario) {
        self.set_file_arc(scenario, Arc::new(description));
    }

    /// Sets the (shared) description of `scenario`.
    pub(super) fn set_file_arc(&mut self, scenario: Scenario, description: Arc<LinkageScenario>) {
        self.files.retain(|(s, _)| *s != scenario);
        self.files.push((scenario, description));
    }
}

/// The state's axes of a perturbation or a kick: (δq, δq̇) per link.
const AXES: [Axis; 2 * MAX_LINKS] = [
    Axis::symmetric("δq0", "rad", 0.5, 0.001),
    Axis::symmetric("δq̇0", "rad/s", 2.0, 0.001),
    Axis::symmetric("δq1", "rad", 0.5, 0.001),
    Axis::symmetric("δq̇1", "rad/s", 2.0, 0.001),
    Axis::symmetric("δq2", "rad", 0.5, 0.001),
    Axis::symmetric("δq̇2", "rad/s", 2.0, 0.001),
];

/// The descriptor of `axes` (a linkage's first 2N axes).
const fn linkage_descriptor(axes: &'static [Axis]) -> Descriptor {
    Descriptor {
        id: super::ID,
        perturbation: axes,
        q: &[],
        r: &[],
        parameters: &[],
    }
}

/// The descriptors of 1, 2 and 3 links.
static DESCRIPTORS: [Descriptor; MAX_LINKS] = [
    linkage_descriptor(AXES.split_at(2).0),
    linkage_descriptor(AXES.split_at(4).0),
    linkage_descriptor(&AXES),
];

/// The descriptor of a planned linkage (three links, two motors): the LQR's weights on
/// x⊥ = [I, y1, y2, ẏ1, ẏ2] and on v = ÿ.
pub static PLANNED: Descriptor = Descriptor {
    id: super::ID,
    perturbation: &AXES,
    q: &[
        Axis::weight("Q on I", 0.01, 1000.0),
        Axis::weight("Q on y1 (q1)", 0.01, 1000.0),
        Axis::weight("Q on y2 (q2)", 0.01, 1000.0),
        Axis::weight("Q on ẏ1", 0.01, 1000.0),
        Axis::weight("Q on ẏ2", 0.01, 1000.0),
    ],
    r: &[
        Axis::weight("R on v1 (ÿ1)", 0.001, 100.0),
        Axis::weight("R on v2 (ÿ2)", 0.001, 100.0),
    ],
    parameters: &[],
};

/// The descriptor of a linkage with `links` links (1..=[`MAX_LINKS`]).
pub fn descriptor(links: usize) -> &'static Descriptor {
    &DESCRIPTORS[links.clamp(1, MAX_LINKS) - 1]
}
