//! Where a linkage's drawn parts are: the chains of terms from the stance contact to each
//! link's base and tip, the named points, the shapes' ends and the mass points, placed at a
//! state into the frame the linkage's views draw (every linkage and the kneed walker).

use super::frame::{LinkPose, LinkageFrame};
use super::model::{LinkageModel, Term, chain_position};
use super::scenario::LinkageScenario;

/// A linkage's drawn parts as chains from the stance contact.
#[derive(Clone, Debug, Default)]
pub struct Chains {
    /// Each link's name, base and tip.
    pub links: Vec<(String, Vec<Term>, Vec<Term>)>,
    /// The named points.
    pub points: Vec<(String, Vec<Term>)>,
    /// The shapes: the link each is drawn on, and its two ends.
    pub shapes: Vec<(usize, Vec<Term>, Vec<Term>)>,
    /// The mass points, with their masses (kg).
    pub masses: Vec<(f64, Vec<Term>)>,
}

impl Chains {
    /// The links, points, shapes and mass points of `description` on its `model`.
    pub fn of(model: &LinkageModel, description: &LinkageScenario) -> Self {
        let links = description.linkage.links.iter().enumerate();
        Self {
            links: links
                .map(|(k, l)| {
                    let tip = model.point_chain(k, l.length_m, 0.0);
                    (l.name.clone(), model.base_chain(k), tip)
                })
                .collect(),
            points: description
                .points
                .iter()
                .map(|(name, p)| {
                    let chain = model.point_chain(p.link, p.along_m, p.across_m);
                    (name.clone(), chain)
                })
                .collect(),
            shapes: description
                .shapes
                .iter()
                .map(|sh| {
                    let ([a0, c0], [a1, c1]) = (sh.from_m, sh.to_m);
                    let (from, to) = (
                        model.point_chain(sh.link, a0, c0),
                        model.point_chain(sh.link, a1, c1),
                    );
                    (sh.link, from, to)
                })
                .collect(),
            masses: Self::masses_of(model),
        }
    }

    /// The mass points of `model`.
    pub fn masses_of(model: &LinkageModel) -> Vec<(f64, Vec<Term>)> {
        model.mass_points().map(|(m, c)| (m, c.to_vec())).collect()
    }

    /// The world position (m) of `chain` at the angles `q` with the contact at `contact`.
    pub fn at<const N: usize>(chain: &[Term], q: &[f64; N], contact: [f64; 2]) -> [f64; 2] {
        let p = chain_position(chain, q);
        [contact[0] + p[0], contact[1] + p[1]]
    }

    /// The frame's links, mass points, named points and shapes at the angles `q` with the
    /// contact at `contact`.
    pub fn place<const N: usize>(&self, q: &[f64; N], contact: [f64; 2], frame: &mut LinkageFrame) {
        let at = |c: &[Term]| Self::at(c, q, contact);
        frame.links = (self.links.iter())
            .map(|(name, base, tip)| LinkPose {
                name: name.clone(),
                base: at(base),
                tip: at(tip),
            })
            .collect();
        frame.masses = self.masses.iter().map(|(m, c)| (at(c), *m)).collect();
        frame.points = (self.points.iter())
            .map(|(n, c)| (n.clone(), at(c)))
            .collect();
        frame.shapes = (self.shapes.iter())
            .map(|(k, a, b)| (*k, at(a), at(b)))
            .collect();
    }
}
