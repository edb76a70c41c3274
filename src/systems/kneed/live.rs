//! The kneed walker advanced in real time: its walk publishes a [`LinkageFrame`] — three
//! links drawn by the linkage's views (the swing shank folding at the knee and locking), the
//! combined phase portrait, the 3-D state view, the multipliers by two routes and the
//! distance to the gait after each heel strike.

use std::collections::VecDeque;
use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::Vector3;

use super::model::{HEEL_STRIKE, KneedGait, KneedState, KneedWalker, find_gait};
use crate::dynamics::{SimError, SimOptions};
use crate::live::{
    BasinWork, Driver, Failure, Held, Live, Motion, Parts, Plant, Player, Ran, Segment,
    push_bounded,
};
use crate::seam::SystemConfigs;
use crate::seam::{Command, Descriptor, Handled, LiveSystem, Status, SystemFrame};
use crate::systems::linkage::frame::{LinkageFrame, LinkageGaitView, LinkageSample};
use crate::systems::linkage::model::{Term, chain_position};
use crate::systems::linkage::pose::Chains;

use super::cycle_view::{gait_view, padded};
use super::{KNEED_WALKER, KneedConfig};

/// Integration tolerance of the live walk.
pub const LIVE_TOL: f64 = 1e-10;
const HISTORY_LEN: usize = 3000;
const DISTANCES_LEN: usize = 400;
const FOOTPRINTS_LEN: usize = 40;

/// The kneed walker of `config` simulated in real time.
pub fn start(config: KneedConfig) -> Box<dyn LiveSystem> {
    Box::new(Live::new(KneedLive::new(config)))
}

/// The live kneed walker.
struct KneedLive {
    config: KneedConfig,
    /// The walker's description (from the configuration, with the slope set live).
    description: Option<Arc<crate::systems::linkage::scenario::LinkageScenario>>,
    walker: Option<KneedWalker>,
    gait: Option<(KneedGait, Arc<LinkageGaitView>)>,
    /// What the mechanism view draws.
    chains: Chains,
    foot_chain: Vec<Term>,
    /// The walk: knee strike, heel strike, stride after stride.
    player: Player<7, LinkageSample, Trail>,
}

/// The kneed walker's own part of the motion.
#[derive(Clone, Debug, Default)]
struct Trail {
    /// The stance foot (the contact point), world m.
    contact: [f64; 2],
    /// The last footprints, world m.
    footprints: VecDeque<[f64; 2]>,
    /// The distance to the gait on Γ+ after each heel strike.
    distances: VecDeque<f64>,
    /// Heel strikes since the start.
    heel_strikes: usize,
    /// Knee strikes since the start.
    knee_strikes: usize,
    /// When the stride began (the last heel strike), s.
    step_start_s: f64,
    /// The guard of the last jump.
    last_guard: usize,
}

/// The kneed walker's part of the player.
struct Knee<'a> {
    walker: &'a KneedWalker,
    gait_z: Option<Vector3<f64>>,
    foot_chain: &'a [Term],
}

type KneeMotion = Motion<7, LinkageSample, Trail>;

impl Plant<7> for Knee<'_> {
    type Sample = LinkageSample;
    type Trail = Trail;

    fn event_name(&self) -> &'static str {
        "impact"
    }

    fn event_of(&self, guard: usize) -> &'static str {
        if guard == HEEL_STRIKE {
            "heel strike"
        } else {
            "knee strike"
        }
    }

    fn segment(&self, seg: &mut Segment<'_, 7, LinkageSample, Trail>) -> Ran {
        let t_end = seg.t_end_s();
        seg.run(self.walker, t_end, |t_s, x, after_strike| LinkageSample {
            t_s,
            x: padded(x),
            after_strike,
        })
    }

    /// A heel strike moves the contact and starts a stride; a knee strike locks the knee.
    fn jumped(
        &self,
        now: &mut KneeMotion,
        pre: &KneedState,
        held: &Held<7, LinkageSample>,
    ) -> Option<Status> {
        let tr = &mut now.trail;
        tr.last_guard = held.guard;
        if held.guard == HEEL_STRIKE {
            let foot = chain_position(self.foot_chain, &[pre[0], pre[2], pre[4]]);
            tr.contact = [tr.contact[0] + foot[0], tr.contact[1] + foot[1]];
            push_bounded(&mut tr.footprints, FOOTPRINTS_LEN, tr.contact);
            tr.heel_strikes += 1;
            tr.step_start_s = held.t_s;
            if let Some(z) = self.gait_z {
                let post = held.post;
                let d = (Vector3::new(post[0], post[1], post[3]) - z).norm();
                push_bounded(&mut tr.distances, DISTANCES_LEN, d);
            }
        } else {
            tr.knee_strikes += 1;
        }
        None
    }

    fn failed(&self, now: &mut KneeMotion, why: Failure<'_>) -> Status {
        Status::error(format!(
            "the kneed walker {} after heel strike {} (t = {:.4} s): {why}; press R",
            if matches!(why, Failure::Sim(SimError::Terminal { .. })) {
                "fell"
            } else {
                "stopped"
            },
            now.trail.heel_strikes,
            now.t_s
        ))
    }

    fn jump_note(&self, now: &KneeMotion) -> String {
        if now.trail.last_guard == HEEL_STRIKE {
            "the impact map and the relabelling applied".into()
        } else {
            "the knee locks (3 → 2 degrees of freedom)".into()
        }
    }

    /// The state changed by `dx`; with the knee locked the shank moves with the thigh.
    fn kick(&self, x: &mut KneedState, dx: &[f64]) {
        for (x, d) in x.iter_mut().zip(dx) {
            *x += d;
        }
        if x[6] >= 0.5 {
            x[4] = x[2];
            x[5] = x[3];
        }
    }
}

impl KneedLive {
    /// The walker of `config` on its gait plus the perturbation.
    pub fn new(config: KneedConfig) -> Self {
        let mut s = Self {
            config,
            description: None,
            walker: None,
            gait: None,
            chains: Chains::default(),
            foot_chain: Vec::new(),
            // A stride lasts about a second: 10 s without an impact is a stalled walker.
            player: Player::new(
                SimOptions::with_tol(LIVE_TOL),
                HISTORY_LEN,
                10.0,
                Trail::default(),
            ),
        };
        s.build(None);
        s.restart_on_gait();
        s
    }

    /// The walker and its gait (from `warm`, else the configured guess).
    fn build(&mut self, warm: Option<Vector3<f64>>) {
        self.gait = None;
        let d = match self.config.description() {
            Ok(d) => d,
            Err(e) => {
                self.walker = None;
                self.player.now.status = Status::error(format!("kneed walker: {e}"));
                return;
            }
        };
        self.description = Some(d.clone());
        let w = match KneedWalker::from_scenario(&d) {
            Ok(w) => w,
            Err(e) => {
                self.walker = None;
                self.player.now.status = Status::error(format!("kneed walker: {e}"));
                return;
            }
        };
        let m = w.free_model();
        let links = &d.linkage.links;
        let lengths = [links[0].length_m, links[1].length_m, links[2].length_m];
        let tip = |k: usize| m.point_chain(k, lengths[k], 0.0);
        let names = ["stance leg", "swing thigh", "swing shank"];
        self.chains = Chains {
            links: (0..3)
                .map(|k| (names[k].to_string(), m.base_chain(k), tip(k)))
                .collect(),
            points: vec![
                ("hip".into(), tip(0)),
                ("knee".into(), tip(1)),
                ("swing foot".into(), tip(2)),
            ],
            shapes: Vec::new(),
            masses: Chains::masses_of(m),
        };
        self.foot_chain = tip(2);
        let guess = warm.unwrap_or_else(|| Vector3::from(self.config.guess));
        match find_gait(&w, &guess, 1e-12) {
            Ok(g) => {
                let view = gait_view(&w, &g);
                self.gait = Some((g, Arc::new(view)));
            }
            Err(e) => {
                self.player.now.status = Status::error(format!(
                    "kneed walker: no gait at slope {:.5} rad: {e}",
                    d.slope_rad
                ));
            }
        }
        self.walker = Some(w);
    }

    fn start_status(&self) -> Status {
        match &self.gait {
            Some((g, _)) => Status::info(format!(
                "kneed-walker: knee strike at {:.4} s, heel strike at {:.4} s (3 → 2 → 3 degrees of freedom), spectral radius {:.6} ({})",
                g.stride.knee_time_s,
                g.stride.step_time_s,
                g.multipliers[0][0].hypot(g.multipliers[0][1]),
                if g.multipliers[0][0].hypot(g.multipliers[0][1]) < 1.0 {
                    "stable"
                } else {
                    "unstable"
                }
            )),
            None => self.player.now.status.clone(),
        }
    }

    fn restart_on_gait(&mut self) {
        let mut trail = Trail::default();
        let (Some((g, _)), Some(w)) = (&self.gait, &self.walker) else {
            self.player.clear(trail);
            return;
        };
        let p = &self.config.perturbation;
        let d = |k: usize| p.get(k).copied().unwrap_or(0.0);
        // The offset of x*(0+) projected on the section: (δq0, δq̇0, δq̇1).
        let z = g.z + Vector3::new(d(0), d(1), d(3));
        let x0 = w.lift(&z);
        trail.distances.push_back((z - g.z).norm());
        trail.footprints.push_back(trail.contact);
        let first = LinkageSample {
            t_s: 0.0,
            x: padded(&x0),
            after_strike: false,
        };
        self.player.start(x0, first, trail);
        let s = self.start_status();
        self.player.say(s);
    }

    /// The player and its view of the walker (none without a walker).
    fn knee(&mut self) -> (&mut Player<7, LinkageSample, Trail>, Option<Knee<'_>>) {
        let knee = self.walker.as_ref().map(|walker| Knee {
            walker,
            gait_z: self.gait.as_ref().map(|(g, _)| g.z),
            foot_chain: &self.foot_chain,
        });
        (&mut self.player, knee)
    }
}

impl Driver<7> for KneedLive {
    type Sample = LinkageSample;
    type Trail = Trail;
    type Plant<'a> = Knee<'a>;

    fn descriptor(&self) -> &'static Descriptor {
        crate::systems::linkage::descriptor(3)
    }

    fn player(&self) -> &Player<7, LinkageSample, Trail> {
        &self.player
    }

    fn split(&mut self) -> Parts<'_, Self, 7> {
        let (player, knee) = self.knee();
        (player, knee.ok_or("there is no walker"))
    }

    fn apply(&mut self, cmd: &Command) -> Handled {
        match cmd {
            Command::SetPerturbation { dx } => self.config.perturbation.clone_from(dx),
            &Command::SetSlope { slope_rad } => {
                let warm = self.gait.as_ref().map(|(g, _)| g.z);
                if let Some(d) = &self.description {
                    let mut d = (**d).clone();
                    d.slope_rad = slope_rad;
                    self.config.file = Some(Arc::new(d));
                }
                self.build(warm);
                self.restart();
            }
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    fn restart(&mut self) {
        self.restart_on_gait();
    }

    /// The basin on the slice of the post-heel-strike section `orbitscope basin kneed`
    /// classifies (the rates q̇0, q̇1), up to the linkage app's strides per start.
    fn basin(&self, grid: usize) -> Result<BasinWork, String> {
        let (Some(w), Some((g, _))) = (&self.walker, &self.gait) else {
            return Err("there is no gait to start from".into());
        };
        let what = format!(
            "the kneed walker's gait at ψ = {:.3}°",
            w.slope_rad().to_degrees()
        );
        let returns = super::KneedReturns::of(w.clone(), g);
        let strides = crate::systems::linkage::APP_BASIN_STRIKES;
        Ok(BasinWork::of_returns(
            what,
            Box::new(returns),
            grid,
            strides,
        ))
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        let now = &self.player.now;
        let mut frame = LinkageFrame {
            source: format!(
                "{} (knee {})",
                KNEED_WALKER.name(),
                if now.x[6] >= 0.5 { "locked" } else { "free" }
            ),
            slope_rad: self.description.as_ref().map_or(0.0, |d| d.slope_rad),
            dof: 3,
            state: padded(&now.x),
            // Every strike, as a linkage's; the knee's are the "other" strikes.
            strikes: now.events,
            step_phase_s: now.t_s - now.trail.step_start_s,
            other_strikes: now.trail.knee_strikes,
            contact: now.trail.contact,
            footprints: now.trail.footprints.iter().copied().collect(),
            scale_m: self
                .description
                .as_ref()
                .and_then(|d| d.linkage.links.first())
                .map_or(1.0, |l| l.length_m),
            history: now.history.iter().copied().collect(),
            gait: self.gait.as_ref().map(|(_, v)| v.clone()),
            distances: now.trail.distances.iter().copied().collect(),
            perturbation: self.config.perturbation.clone(),
            angle_offsets_rad: vec![0.0, PI, PI],
            stopped: now.stopped,
            ..Default::default()
        };
        let q = [now.x[0], now.x[2], now.x[4]];
        self.chains.place(&q, now.trail.contact, &mut frame);
        Arc::new(frame)
    }

    fn save(&self, config: &mut SystemConfigs) {
        config.set(self.config.clone());
    }
}
