//! Planar robots described by a linkage (issue 15): links in a tree pinned at a stance contact,
//! from which the equations of motion are derived ([`model`]), the foot strike and its impact
//! map ([`hybrid`]), the `[linkage]` scenario section ([`scenario`]), the gait on the
//! post-strike section ([`gait`]), the slope family ([`continuation`]), the live walker
//! (`live.rs`), its frame, views and panel, and its commands ([`cli`]).
//!
//! The menu lists the built-in linkages (`compass-linkage`, `rimless-wheel`,
//! `simplest-walker`); a user's file says `kind = "linkage"` (or the name of a built-in it
//! starts from) and opens the same way.

pub mod basin;
pub mod cli;
pub mod compass;
mod config;
pub mod continuation;
pub mod cycle;
mod cycle_view;
pub mod frame;
pub mod gait;
pub mod gait_lqr;
pub mod hybrid;
mod live;
pub mod model;
pub mod panel;
pub mod planned;
mod planned_cli;
pub mod pose;

/// Multipliers (re, im) as one line, as the linkage commands print them.
pub(crate) use planned_cli::fmt as fmt_multipliers;
pub mod returns;
pub mod rimless;
pub mod scenario;
pub mod stabilize;
pub mod transverse;
pub mod validity;
pub mod vhc;
pub mod view;

pub use config::{LinkageConfig, descriptor};
pub use frame::{LinkPose, LinkageFrame, LinkageGaitView, LinkageSample, MAX_LINKS, MAX_STATE};
pub use live::{APP_BASIN_STRIKES, GAIT_TOL, LIVE_TOL};

use crate::seam::{Builtin, Cycle, LiveSystem, Model, Scenario, ScenarioError, ScenarioFile};

/// The registry's name of this system.
pub const ID: &str = "linkage";

/// The compass biped written as a linkage.
pub const COMPASS_LINKAGE: Scenario = Scenario::new("compass-linkage");
/// The rimless wheel.
pub const RIMLESS_WHEEL: Scenario = Scenario::new("rimless-wheel");
/// Garcia's simplest walker.
pub const SIMPLEST_WALKER: Scenario = Scenario::new("simplest-walker");
/// The torso biped of Grizzle, Abba & Plestan (a planned cycle under the transverse LQR).
pub const TORSO_BIPED: Scenario = Scenario::new("torso-biped");
/// A user's linkage file (`kind = "linkage"`): not a menu entry of its own.
pub const FILE: Scenario = Scenario::new("linkage");

/// The menu entries, with their files.
static BUILTINS: [Builtin; 4] = [
    Builtin {
        scenario: COMPASS_LINKAGE,
        toml: scenario::BUILTINS[0].1,
    },
    Builtin {
        scenario: RIMLESS_WHEEL,
        toml: scenario::BUILTINS[1].1,
    },
    Builtin {
        scenario: SIMPLEST_WALKER,
        toml: scenario::BUILTINS[2].1,
    },
    Builtin {
        scenario: TORSO_BIPED,
        toml: scenario::BUILTINS[3].1,
    },
];

/// The linkages in the registry.
pub struct Linkages;

/// The registry's entry.
pub static SYSTEM: Linkages = Linkages;

impl Model for Linkages {
    type Config = LinkageConfig;
    const ID: &'static str = ID;
    const BUILTINS: &'static [Builtin] = &BUILTINS;

    fn file_kinds(&self) -> &'static [Scenario] {
        &[FILE]
    }

    fn read(
        &self,
        scenario: Scenario,
        file: &ScenarioFile<'_>,
        c: &mut LinkageConfig,
    ) -> Result<(), ScenarioError> {
        let d = scenario::read(file)?;
        if d.lock.is_some() {
            return Err(file.range(
                "scenario",
                "kind",
                format!("{:?}", scenario.name()),
                "\"kneed-walker\": a file with [linkage.lock] is a kneed walker",
            ));
        }
        c.set_file(scenario, d);
        Ok(())
    }

    fn describe(&self, scenario: Scenario, c: &LinkageConfig) -> Vec<String> {
        let d = match c.description(scenario) {
            Ok(d) => d,
            Err(e) => return vec![format!("linkage: {e}")],
        };
        let mut out = vec![format!(
            "linkage: {} links on slope {} rad ({:.4}°), g = {} m/s²",
            d.linkage.links.len(),
            d.slope_rad,
            d.slope_rad.to_degrees(),
            d.linkage.gravity_m_s2
        )];
        for (k, l) in d.linkage.links.iter().enumerate() {
            let parent = l.parent.map_or_else(
                || "root, its base the stance contact".to_string(),
                |(p, at)| format!("on {:?} at {at} m", d.linkage.links[p].name),
            );
            let extra: f64 = l.point_masses.iter().map(|p| p.1).sum();
            out.push(format!(
                "  link {k} {:?}: {} m, {} kg at {} m, I = {} kg·m², point masses {} kg; {parent}",
                l.name, l.length_m, l.mass_kg, l.com_m, l.inertia_kg_m2, extra
            ));
        }
        let foot = d
            .points
            .iter()
            .find(|(_, p)| *p == d.strike.foot)
            .map_or("?", |(n, _)| n.as_str());
        let relabel = |spec: &hybrid::StrikeSpec| -> String {
            spec.relabel
                .iter()
                .enumerate()
                .map(|(k, &(old, turn))| {
                    format!(
                        "new {:?} = old {:?} turned {}°",
                        d.linkage.links[k].name,
                        d.linkage.links[old].name,
                        turn.to_degrees()
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        out.push(format!(
            "  strike: {foot:?} reaches the slope at least {} m ahead; then {}",
            d.strike.min_ahead_m,
            relabel(&d.strike)
        ));
        for o in &d.other_strikes {
            let name = d
                .points
                .iter()
                .find(|(_, p)| *p == o.foot)
                .map_or("?", |(n, _)| n.as_str());
            out.push(format!(
                "  other strike: {name:?} reaches the slope at least {} m {}; then {}",
                o.min_ahead_m,
                if o.behind { "behind" } else { "ahead" },
                relabel(o)
            ));
        }
        for m in &d.motors {
            out.push(format!(
                "  motor {:?}: turns {:?} against {}",
                m.name,
                d.linkage.links[m.on].name,
                m.against.map_or_else(
                    || "the ground".to_string(),
                    |a| format!("{:?}", d.linkage.links[a].name)
                )
            ));
        }
        out.push(match &d.gait_guess {
            Some(g) => format!("  gait guess (q, q̇ per link): {g:?}"),
            None => "  no gait guess".to_string(),
        });
        out
    }

    fn set_perturbation(&self, text: &str, c: &mut LinkageConfig) -> Result<(), String> {
        let v: Vec<f64> = text
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                format!("--perturb for a linkage is comma-separated numbers (δq, δq̇ per link), got {text:?}")
            })?;
        if let Some((_, d)) = c.files.first() {
            let n = 2 * d.linkage.links.len();
            crate::seam::Descriptor::check(descriptor(d.linkage.links.len()).perturbation, &v)
                .map_err(|e| format!("--perturb for this linkage is {n} numbers: {e}"))?;
        }
        c.perturbation = v;
        Ok(())
    }

    fn params(&self, scenario: Scenario, c: &LinkageConfig) -> Vec<(String, f64)> {
        c.description(scenario)
            .map(|d| crate::seam::cycle::params_of(&*d))
            .unwrap_or_default()
    }

    fn set_params(
        &self,
        scenario: Scenario,
        values: &[(&str, f64)],
        c: &mut LinkageConfig,
    ) -> Result<(), String> {
        let mut d = (*c.description(scenario)?).clone();
        crate::seam::cycle::set_params_of(ID, &mut d, values)?;
        c.set_file(scenario, d);
        Ok(())
    }

    fn cycle(&self, scenario: Scenario, c: &LinkageConfig) -> Option<Result<Cycle, String>> {
        let d = c.description(scenario);
        Some(d.and_then(|d| cycle::cycle(scenario.name(), &d)))
    }

    fn transverse(
        &self,
        scenario: Scenario,
        c: &LinkageConfig,
    ) -> Option<Result<crate::seam::Transverse, String>> {
        let d = c.description(scenario);
        Some(d.and_then(|d| cycle::transverse(scenario.name(), &d)))
    }

    fn lqr(
        &self,
        scenario: Scenario,
        c: &LinkageConfig,
        ask: &crate::seam::LqrAsk,
    ) -> Option<Result<crate::seam::Lqr, String>> {
        let d = c.description(scenario);
        Some(d.and_then(|d| cycle::lqr(scenario.name(), &d, ask)))
    }

    fn returns(
        &self,
        scenario: Scenario,
        c: &LinkageConfig,
    ) -> Option<Result<Box<dyn crate::seam::Returns>, String>> {
        let d = c.description(scenario);
        Some(d.and_then(|d| returns::returns(scenario.name(), &d)))
    }

    fn start(&self, scenario: Scenario, c: LinkageConfig) -> Box<dyn LiveSystem> {
        live::start(scenario, &c)
    }
}
