//! The `[linkage]` scenario section: a planar robot described in TOML — its links (a tree by
//! name, parents first), named points fixed to links, gravity, the slope and the foot strike —
//! read into a [`Linkage`] and a [`StrikeSpec`]. Every error names the file, the line, the
//! field, the value and what is allowed (entries of `[[linkage.link]]` and
//! `[[linkage.point]]` are placed by the spans of their values).
//!
//! ```toml
//! [linkage]
//! gravity_m_s2 = 9.81
//! slope_rad = 0.05
//!
//! [[linkage.link]]
//! name = "stance leg"          # the first link is the root: its base is the stance contact
//! length_m = 1.0
//! mass_kg = 5.0                # the body's mass, at com_m from the base along the link
//! com_m = 0.5
//! inertia_kg_m2 = 0.0          # about the centre of mass
//! point_masses = [[1.0, 10.0]] # [at_m from the base, mass_kg]: the hip
//!
//! [[linkage.link]]
//! name = "swing leg"
//! parent = "stance leg"        # a link listed earlier
//! attach_m = 1.0               # where on the parent its base is, from the parent's base
//! length_m = 1.0
//! mass_kg = 5.0
//! com_m = 0.5
//!
//! [[linkage.point]]
//! name = "swing foot"
//! link = "swing leg"
//! along_m = 1.0                # in the link's frame from its base: along it, and
//! across_m = 0.0               # a quarter turn counter-clockwise from it
//!
//! [linkage.strike]
//! foot = "swing foot"          # the point whose touchdown is the strike
//! min_ahead_m = 0.05           # it counts only this far ahead of the contact
//! relabel = [["swing leg", 180.0], ["stance leg", 180.0]]  # new link k = old link turned by deg
//! ```

use std::collections::HashMap;
use std::f64::consts::PI;

use serde::Deserialize;
use toml::Spanned;

use super::hybrid::{MotorSpec, PointRef, StrikeSpec};
use super::model::{LinkSpec, Linkage, LinkageError};
use crate::seam::{ScenarioError, ScenarioFile};

/// A linkage scenario: the robot, its slope and its foot strike.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkageScenario {
    /// The links and gravity.
    pub linkage: Linkage,
    /// The slope, rad.
    pub slope_rad: f64,
    /// The gait's foot strike.
    pub strike: StrikeSpec,
    /// Further strikes (a backward spoke): events the walk may meet off the gait.
    pub other_strikes: Vec<StrikeSpec>,
    /// Drawn segments fixed to links (the wheel's other spokes); no mass.
    pub shapes: Vec<Shape>,
    /// The motors (the inputs u, in order; none for a passive walker).
    pub motors: Vec<MotorSpec>,
    /// The named points (the strike's foot among them), by name.
    pub points: Vec<(String, PointRef)>,
    /// A guess of the gait's post-strike state (q_0, q̇_0, q_1, q̇_1, …), if the file gives one.
    pub gait_guess: Option<Vec<f64>>,
    /// How to plan an actuated cycle (`[linkage.plan]`), if the file asks for one.
    pub plan: Option<PlanSpec>,
    /// The transverse LQR's weights (`[linkage.lqr]`), if the file configures one.
    pub lqr: Option<LqrSpec>,
    /// A joint that locks (`[linkage.lock]`: [parent, child], a knee): the child swings free
    /// after the strike until it comes into line with its parent, when a plastic impact locks
    /// it; the strike happens locked (see [`crate::systems::kneed::model`]).
    pub lock: Option<[usize; 2]>,
}

/// `[linkage.plan]`: a cycle planned with a virtual holonomic constraint (see
/// [`super::vhc`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSpec {
    /// Degree of each link's Bézier polynomial φ_k(θ).
    pub degree: usize,
    /// θ+: the root's angle just after the strike, rad.
    pub step_rad: f64,
    /// |θ̇| required at θ = 0, rad/s.
    pub mid_speed_rad_s: f64,
    /// Per constrained link (every link but the root, in order): its angle at θ = θ+, 0, −θ+.
    pub guess: Vec<[f64; 3]>,
}

/// `[linkage.lqr]`: weights of the hybrid transverse LQR on x⊥ = [I, y, ẏ] with v = ÿ.
#[derive(Clone, Debug, PartialEq)]
pub struct LqrSpec {
    /// Diagonal of Q (2N − 1 entries).
    pub q: Vec<f64>,
    /// Diagonal of R (N − 1 entries).
    pub r: Vec<f64>,
    /// Diagonal of Q_jump (2N − 1 entries).
    pub q_jump: Vec<f64>,
    /// Torque limit of every motor, N·m.
    pub max_torque_nm: f64,
}

/// A segment drawn with a link (no mass, no contact): from and to, [along, across] in the
/// link's frame from its base, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// The link.
    pub link: usize,
    /// One end.
    pub from_m: [f64; 2],
    /// The other.
    pub to_m: [f64; 2],
}

/// The built-in linkage scenarios: (name, TOML text).
pub const BUILTINS: [(&str, &str); 5] = [
    (
        "compass-linkage",
        include_str!("../../../assets/scenarios/compass-linkage.toml"),
    ),
    (
        "rimless-wheel",
        include_str!("../../../assets/scenarios/rimless-wheel.toml"),
    ),
    (
        "simplest-walker",
        include_str!("../../../assets/scenarios/simplest-walker.toml"),
    ),
    (
        "torso-biped",
        include_str!("../../../assets/scenarios/torso-biped.toml"),
    ),
    (
        "kneed-walker",
        include_str!("../../../assets/scenarios/kneed-walker.toml"),
    ),
];

/// A built-in linkage scenario by name, or a file by path.
pub fn load(name_or_path: &str) -> Result<LinkageScenario, ScenarioError> {
    if let Some((name, text)) = BUILTINS.iter().find(|b| b.0 == name_or_path) {
        return read(&ScenarioFile { source: name, text });
    }
    let path = std::path::Path::new(name_or_path);
    if !path.exists() {
        return Err(ScenarioError::Unknown {
            name: name_or_path.to_string(),
            builtins: BUILTINS.map(|b| b.0).join(", "),
        });
    }
    let text = crate::input::read_text(path, crate::input::MAX_TEXT_BYTES)?;
    read(&ScenarioFile {
        source: name_or_path,
        text: &text,
    })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[allow(dead_code)]
    scenario: crate::seam::Header,
    linkage: RawLinkage,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLinkage {
    gravity_m_s2: Option<f64>,
    slope_rad: Option<f64>,
    link: Vec<RawLink>,
    #[serde(default)]
    point: Vec<RawPoint>,
    strike: RawStrike,
    #[serde(default)]
    other_strike: Vec<RawStrike>,
    #[serde(default)]
    shape: Vec<RawShape>,
    #[serde(default)]
    motor: Vec<RawMotor>,
    gait: Option<RawGait>,
    plan: Option<RawPlan>,
    lqr: Option<RawLqr>,
    lock: Option<RawLock>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLock {
    links: Spanned<[String; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlan {
    degree: usize,
    step_rad: f64,
    mid_speed_rad_s: f64,
    guess: Vec<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLqr {
    q: Vec<f64>,
    r: Vec<f64>,
    q_jump: Vec<f64>,
    max_torque_nm: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMotor {
    name: Spanned<String>,
    on: Spanned<String>,
    against: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawShape {
    link: Spanned<String>,
    from_m: [f64; 2],
    to_m: [f64; 2],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGait {
    guess: Spanned<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLink {
    name: Spanned<String>,
    parent: Option<Spanned<String>>,
    attach_m: Option<Spanned<f64>>,
    length_m: Spanned<f64>,
    mass_kg: Option<Spanned<f64>>,
    com_m: Option<Spanned<f64>>,
    inertia_kg_m2: Option<Spanned<f64>>,
    point_masses: Option<Vec<[f64; 2]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPoint {
    name: Spanned<String>,
    link: Spanned<String>,
    along_m: f64,
    #[serde(default)]
    across_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStrike {
    foot: Spanned<String>,
    #[serde(default)]
    min_ahead_m: f64,
    #[serde(default)]
    behind: bool,
    relabel: Spanned<Vec<(String, f64)>>,
}

/// The most point masses one link may carry (each costs a term in every evaluation of the
/// dynamics).
pub const MAX_POINT_MASSES: usize = 64;

/// Reads `[linkage]` (the whole robot: nothing has a default but gravity 9.81 m/s², slope 0,
/// masses, centres of mass and inertias 0, `across_m` 0, `min_ahead_m` 0).
pub fn read(file: &ScenarioFile<'_>) -> Result<LinkageScenario, ScenarioError> {
    let raw: RawFile = file.sections()?;
    let l = raw.linkage;
    // What every verb, the app and `screenshot` can walk: refused here, once, for all of them.
    let allowed = "1 to 3 links (more links come with N-link support)";
    if let Some(extra) = l.link.get(super::frame::MAX_LINKS) {
        return Err(file.range_at(
            extra.name.span().start,
            "linkage.link",
            format!("{} links", l.link.len()),
            allowed,
        ));
    }
    if l.link.is_empty() {
        return Err(file.range("linkage", "link", "no links", allowed));
    }
    let mut names: HashMap<String, usize> = HashMap::new();
    let mut links: Vec<LinkSpec> = Vec::with_capacity(l.link.len());
    for (k, r) in l.link.iter().enumerate() {
        let name = r.name.get_ref().clone();
        let at = |s: &Spanned<f64>| s.span().start;
        let masses = r.point_masses.as_ref().map_or(0, Vec::len);
        if masses > MAX_POINT_MASSES {
            return Err(file.range_at(
                r.name.span().start,
                "linkage.link.point_masses",
                format!("{masses} point masses on link {name:?}"),
                "at most 64 on a link (lump the rest into mass_kg, com_m, inertia_kg_m2)",
            ));
        }
        if names.insert(name.clone(), k).is_some() {
            return Err(file.range_at(
                r.name.span().start,
                "linkage.link.name",
                format!("{name:?}"),
                "a name no other link has",
            ));
        }
        let parent = match (&r.parent, &r.attach_m) {
            (None, None) => None,
            (Some(p), attach) => {
                let Some(&pk) = names.get(p.get_ref()) else {
                    return Err(file.range_at(
                        p.span().start,
                        "linkage.link.parent",
                        format!("{:?}", p.get_ref()),
                        "the name of a link listed before this one",
                    ));
                };
                // Default: the parent's tip.
                let a = attach.as_ref().map_or(links[pk].length_m, |a| *a.get_ref());
                Some((pk, a))
            }
            (None, Some(a)) => {
                return Err(file.range_at(
                    at(a),
                    "linkage.link.attach_m",
                    a.get_ref(),
                    "given with a parent (the root's base is the contact)",
                ));
            }
        };
        links.push(LinkSpec {
            name,
            parent,
            length_m: *r.length_m.get_ref(),
            mass_kg: r.mass_kg.as_ref().map_or(0.0, |m| *m.get_ref()),
            com_m: r.com_m.as_ref().map_or(0.0, |m| *m.get_ref()),
            inertia_kg_m2: r.inertia_kg_m2.as_ref().map_or(0.0, |m| *m.get_ref()),
            point_masses: r
                .point_masses
                .iter()
                .flatten()
                .map(|[at, m]| (*at, *m))
                .collect(),
        });
    }
    let gravity_m_s2 = l.gravity_m_s2.unwrap_or(9.81);
    // Gravity is the linkage's, not a link's: said at its own line.
    if !(gravity_m_s2.is_finite() && (0.0..=1000.0).contains(&gravity_m_s2)) {
        return Err(file.range("linkage", "gravity_m_s2", gravity_m_s2, "in [0, 1000] m/s²"));
    }
    let linkage = Linkage {
        links,
        gravity_m_s2,
    };
    if let Err(e) = linkage.model() {
        return Err(place(file, &l.link, &e));
    }
    let slope_rad = l.slope_rad.unwrap_or(0.0);
    if !(slope_rad.is_finite() && slope_rad.abs() < PI / 4.0) {
        return Err(file.range("linkage", "slope_rad", slope_rad, "in (−π/4, π/4)"));
    }
    let mut points = Vec::with_capacity(l.point.len());
    for p in &l.point {
        let Some(&link) = names.get(p.link.get_ref()) else {
            return Err(file.range_at(
                p.link.span().start,
                "linkage.point.link",
                format!("{:?}", p.link.get_ref()),
                "the name of a link",
            ));
        };
        if points.iter().any(|(n, _)| n == p.name.get_ref()) {
            return Err(file.range_at(
                p.name.span().start,
                "linkage.point.name",
                format!("{:?}", p.name.get_ref()),
                "a name no other point has",
            ));
        }
        if !(p.along_m.is_finite() && p.across_m.is_finite()) {
            return Err(file.range_at(
                p.name.span().start,
                "linkage.point.along_m/across_m",
                format!("{}, {}", p.along_m, p.across_m),
                "finite numbers (m)",
            ));
        }
        points.push((
            p.name.get_ref().clone(),
            PointRef {
                link,
                along_m: p.along_m,
                across_m: p.across_m,
            },
        ));
    }
    let n = linkage.links.len();
    let lock = match &l.lock {
        None => None,
        Some(raw) => Some(read_lock(file, raw, &linkage, &names)?),
    };
    let strike = read_strike(file, "linkage.strike", &l.strike, &points, &names, n, lock)?;
    if let Some([_, child]) = lock
        && strike.foot.link != child
    {
        return Err(file.range(
            "linkage.strike",
            "foot",
            format!("{:?}", l.strike.foot.get_ref()),
            "a point on the locking joint's child (the swing shank's foot)",
        ));
    }
    if l.strike.behind {
        return Err(file.range(
            "linkage.strike",
            "behind",
            true,
            "false: the gait's strike is the foot landing ahead (a strike behind goes in [[linkage.other_strike]])",
        ));
    }
    if l.other_strike.len() > MAX_OTHER_STRIKES {
        return Err(file.range_at(
            l.other_strike[MAX_OTHER_STRIKES].foot.span().start,
            "linkage.other_strike",
            format!("{} strikes", l.other_strike.len()),
            format!("at most {MAX_OTHER_STRIKES}"),
        ));
    }
    let other_strikes = l
        .other_strike
        .iter()
        .map(|r| read_strike(file, "linkage.other_strike", r, &points, &names, n, None))
        .collect::<Result<Vec<_>, _>>()?;
    let mut shapes = Vec::with_capacity(l.shape.len());
    for sh in &l.shape {
        let Some(&link) = names.get(sh.link.get_ref()) else {
            return Err(file.range_at(
                sh.link.span().start,
                "linkage.shape.link",
                format!("{:?}", sh.link.get_ref()),
                "the name of a link",
            ));
        };
        if !sh.from_m.iter().chain(&sh.to_m).all(|v| v.is_finite()) {
            return Err(file.range_at(
                sh.link.span().start,
                "linkage.shape.from_m/to_m",
                format!("{:?}, {:?}", sh.from_m, sh.to_m),
                "finite [along, across] pairs (m)",
            ));
        }
        shapes.push(Shape {
            link,
            from_m: sh.from_m,
            to_m: sh.to_m,
        });
    }
    let mut motors: Vec<MotorSpec> = Vec::with_capacity(l.motor.len());
    for m in &l.motor {
        let link = |r: &Spanned<String>, field: &str| {
            names.get(r.get_ref()).copied().ok_or_else(|| {
                file.range_at(
                    r.span().start,
                    &format!("linkage.motor.{field}"),
                    format!("{:?}", r.get_ref()),
                    "the name of a link",
                )
            })
        };
        let on = link(&m.on, "on")?;
        let against = m.against.as_ref().map(|a| link(a, "against")).transpose()?;
        if against == Some(on) {
            return Err(file.range_at(
                m.on.span().start,
                "linkage.motor.against",
                format!("{:?}", m.on.get_ref()),
                "another link than `on` (or no `against`: the ground)",
            ));
        }
        if motors.iter().any(|x| &x.name == m.name.get_ref()) {
            return Err(file.range_at(
                m.name.span().start,
                "linkage.motor.name",
                format!("{:?}", m.name.get_ref()),
                "a name no other motor has",
            ));
        }
        motors.push(MotorSpec {
            name: m.name.get_ref().clone(),
            on,
            against,
        });
    }
    let gait_guess = match &l.gait {
        None => None,
        Some(g) => {
            let v = g.guess.get_ref();
            if v.len() != 2 * n || v.iter().any(|x| !x.is_finite()) {
                return Err(file.range_at(
                    g.guess.span().start,
                    "linkage.gait.guess",
                    format!("{v:?}"),
                    format!(
                        "{} finite numbers: (q, q̇) of each link in turn, rad and rad/s",
                        2 * n
                    ),
                ));
            }
            Some(v.clone())
        }
    };
    let plan = l
        .plan
        .as_ref()
        .map(|p| read_plan(file, p, n, motors.len()))
        .transpose()?;
    let lqr = l
        .lqr
        .as_ref()
        .map(|r| read_lqr(file, r, n, motors.len(), plan.is_some()))
        .transpose()?;
    if lock.is_some() && (!l.other_strike.is_empty() || !motors.is_empty() || plan.is_some()) {
        return Err(file.range(
            "linkage.lock",
            "links",
            "a lock with other strikes, motors or a plan",
            "a passive kneed walker: [linkage.lock] with one strike and no motors",
        ));
    }
    Ok(LinkageScenario {
        lock,
        plan,
        lqr,
        gait_guess,
        linkage,
        slope_rad,
        strike,
        other_strikes,
        shapes,
        motors,
        points,
    })
}

/// Checks `[linkage.plan]`: one degree of underactuation (N − 1 motors), a degree the planner
/// takes, a step and a speed in range, one finite guess per constrained link.
fn read_plan(
    file: &ScenarioFile<'_>,
    p: &RawPlan,
    links: usize,
    motors: usize,
) -> Result<PlanSpec, ScenarioError> {
    let s = "linkage.plan";
    if links != super::vhc::LINKS || motors != links - 1 {
        return Err(file.range(
            s,
            "degree",
            format!("{links} links and {motors} motors"),
            format!(
                "a plan for {} links with {} motors (one degree of underactuation; other sizes are not planned yet)",
                super::vhc::LINKS,
                super::vhc::LINKS - 1
            ),
        ));
    }
    if !(super::vhc::MIN_DEGREE..=super::vhc::MAX_DEGREE).contains(&p.degree) {
        return Err(file.range(
            s,
            "degree",
            p.degree,
            format!("{}..={}", super::vhc::MIN_DEGREE, super::vhc::MAX_DEGREE),
        ));
    }
    if !(p.step_rad.is_finite() && p.step_rad > 0.02 && p.step_rad < 0.8) {
        return Err(file.range(s, "step_rad", p.step_rad, "in (0.02, 0.8) rad"));
    }
    if !(p.mid_speed_rad_s.is_finite() && p.mid_speed_rad_s > 0.05 && p.mid_speed_rad_s < 10.0) {
        return Err(file.range(
            s,
            "mid_speed_rad_s",
            p.mid_speed_rad_s,
            "in (0.05, 10) rad/s",
        ));
    }
    if p.guess.len() != links - 1 || p.guess.iter().flatten().any(|v| !v.is_finite()) {
        return Err(file.range(
            s,
            "guess",
            format!("{:?}", p.guess),
            format!(
                "{} triples of finite angles (rad): each constrained link at θ = θ+, 0, −θ+",
                links - 1
            ),
        ));
    }
    Ok(PlanSpec {
        degree: p.degree,
        step_rad: p.step_rad,
        mid_speed_rad_s: p.mid_speed_rad_s,
        guess: p.guess.clone(),
    })
}

/// Checks `[linkage.lqr]` (it needs a plan: the LQR stabilizes the planned cycle).
fn read_lqr(
    file: &ScenarioFile<'_>,
    r: &RawLqr,
    links: usize,
    motors: usize,
    planned: bool,
) -> Result<LqrSpec, ScenarioError> {
    let s = "linkage.lqr";
    if !planned && motors == 0 {
        return Err(file.range(
            s,
            "q",
            "an LQR without [linkage.plan] or motors",
            "a [linkage.plan] section (the LQR stabilizes the planned cycle) or [[linkage.motor]] entries (it stabilizes the passive gait through them)",
        ));
    }
    let k = 2 * links - 1;
    let check = |key: &str, v: &[f64], len: usize, positive: bool| {
        let ok = v.len() == len
            && v.iter()
                .all(|x| x.is_finite() && (*x > 0.0 || (!positive && *x == 0.0)));
        if ok {
            Ok(v.to_vec())
        } else {
            Err(file.range(
                s,
                key,
                format!("{v:?}"),
                format!(
                    "{len} finite numbers, each {}",
                    if positive { "> 0" } else { "≥ 0" }
                ),
            ))
        }
    };
    let q = check("q", &r.q, k, false)?;
    let rr = check("r", &r.r, motors, true)?;
    let q_jump = check("q_jump", &r.q_jump, k, false)?;
    if !(r.max_torque_nm.is_finite() && r.max_torque_nm > 0.0) {
        return Err(file.range(s, "max_torque_nm", r.max_torque_nm, "> 0 N·m"));
    }
    Ok(LqrSpec {
        q,
        r: rr,
        q_jump,
        max_torque_nm: r.max_torque_nm,
    })
}

/// Most strikes besides the gait's (the guards are a fixed table).
pub const MAX_OTHER_STRIKES: usize = super::hybrid::MAX_OTHER_STRIKES;

/// One strike table (`section` names it in errors).
#[allow(clippy::too_many_arguments)]
fn read_strike(
    file: &ScenarioFile<'_>,
    section: &str,
    s: &RawStrike,
    points: &[(String, PointRef)],
    names: &HashMap<String, usize>,
    n: usize,
    lock: Option<[usize; 2]>,
) -> Result<StrikeSpec, ScenarioError> {
    let Some(foot) = points
        .iter()
        .find(|(n, _)| n == s.foot.get_ref())
        .map(|(_, p)| *p)
    else {
        return Err(file.range_at(
            s.foot.span().start,
            &format!("{section}.foot"),
            format!("{:?}", s.foot.get_ref()),
            "the name of a [[linkage.point]]",
        ));
    };
    if !(s.min_ahead_m.is_finite() && s.min_ahead_m >= 0.0) {
        return Err(file.range(section, "min_ahead_m", s.min_ahead_m, "≥ 0 m"));
    }
    let mut relabel = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    for (name, deg) in s.relabel.get_ref() {
        let bad = |allowed: &str| {
            file.range_at(
                s.relabel.span().start,
                &format!("{section}.relabel"),
                format!("[{name:?}, {deg}]"),
                allowed,
            )
        };
        let Some(&k) = names.get(name) else {
            return Err(bad(
                "pairs [old link's name, turn in degrees] naming existing links",
            ));
        };
        // With a lock the strike happens locked: the new child is its new parent's old link
        // again (the new swing leg straight), the one link named twice.
        let repeat_ok = lock.is_some_and(|[p, c]| {
            relabel.len() == c && relabel.get(p) == Some(&(k, deg.to_radians()))
        });
        if seen[k] && !repeat_ok {
            return Err(bad(if lock.is_some() {
                "each link named once, but the lock's child: the same pair as its parent's (the new swing leg straight)"
            } else {
                "each link named once"
            }));
        }
        if !deg.is_finite() {
            return Err(bad("a finite turn in degrees"));
        }
        seen[k] = true;
        relabel.push((k, deg.to_radians()));
    }
    if relabel.len() != n {
        return Err(file.range_at(
            s.relabel.span().start,
            &format!("{section}.relabel"),
            format!("{} pairs", relabel.len()),
            format!("one pair per link ({n}): which old link each new one is"),
        ));
    }
    Ok(StrikeSpec {
        foot,
        min_ahead_m: s.min_ahead_m,
        behind: s.behind,
        relabel,
    })
}

/// Checks `[linkage.lock]`: three links, the lock joining link 1 (the swing thigh, on the
/// root's tip) and link 2 (the shank, on the thigh's tip, nothing attached to it).
fn read_lock(
    file: &ScenarioFile<'_>,
    raw: &RawLock,
    linkage: &Linkage,
    names: &HashMap<String, usize>,
) -> Result<[usize; 2], ScenarioError> {
    let [a, b] = raw.links.get_ref();
    let at = raw.links.span().start;
    let idx = |name: &String| {
        names.get(name).copied().ok_or_else(|| {
            file.range_at(
                at,
                "linkage.lock.links",
                format!("{name:?}"),
                "the names of two links",
            )
        })
    };
    let (p, c) = (idx(a)?, idx(b)?);
    let links = &linkage.links;
    let ok = links.len() == 3
        && (p, c) == (1, 2)
        && links[1]
            .parent
            .is_some_and(|(k, at_m)| k == 0 && (at_m - links[0].length_m).abs() < 1e-12)
        && links[2]
            .parent
            .is_some_and(|(k, at_m)| k == 1 && (at_m - links[1].length_m).abs() < 1e-12);
    if !ok {
        return Err(file.range_at(
            at,
            "linkage.lock.links",
            format!("[{a:?}, {b:?}]"),
            "a knee of a three-link walker: [the swing thigh (link 2, on the stance leg's tip), the swing shank (link 3, on the thigh's tip)]",
        ));
    }
    Ok([p, c])
}

/// A validation error placed at the line of the link it names.
fn place(file: &ScenarioFile<'_>, raw: &[RawLink], e: &LinkageError) -> ScenarioError {
    let (link, field, value, allowed) = match e {
        LinkageError::Range {
            link,
            field,
            value,
            allowed,
        } => (link.as_str(), *field, value.to_string(), allowed.clone()),
        LinkageError::Tree { link, reason } => {
            (link.as_str(), "parent", String::new(), reason.clone())
        }
    };
    let at = raw
        .iter()
        .find(|r| r.name.get_ref() == link)
        .map_or(0, |r| r.name.span().start);
    file.range_at(
        at,
        &format!("linkage.link[{link:?}].{field}"),
        value,
        allowed,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::compass::model::CompassParams;

    const COMPASS: &str = include_str!("../../../assets/scenarios/compass-linkage.toml");
    const WHEEL: &str = include_str!("../../../assets/scenarios/rimless-wheel.toml");

    fn read_text(text: &str) -> Result<LinkageScenario, ScenarioError> {
        read(&ScenarioFile {
            source: "t.toml",
            text,
        })
    }

    #[test]
    fn the_compass_file_is_the_compass_linkage() {
        let s = read_text(COMPASS).unwrap();
        let p = CompassParams::default();
        let (linkage, strike) = super::super::compass::compass_linkage(&p);
        assert_eq!(s.linkage, linkage);
        assert_eq!(s.slope_rad, p.slope_rad);
        assert_eq!(s.strike.foot, strike.foot);
        assert_eq!(s.strike.min_ahead_m, strike.min_ahead_m);
        for (a, b) in s.strike.relabel.iter().zip(&strike.relabel) {
            assert_eq!(a.0, b.0);
            assert!((a.1 - b.1).abs() < 1e-15);
        }
    }

    #[test]
    fn the_wheel_file_is_the_rimless_wheel() {
        let s = read_text(WHEEL).unwrap();
        let w = super::super::rimless::RimlessWheel::default();
        let (linkage, strike) = w.linkage();
        assert_eq!(s.linkage, linkage);
        assert_eq!(s.slope_rad, w.slope_rad);
        assert!((s.strike.foot.along_m - strike.foot.along_m).abs() < 1e-12);
        assert!((s.strike.foot.across_m - strike.foot.across_m).abs() < 1e-12);
        assert!((s.strike.relabel[0].1 - strike.relabel[0].1).abs() < 1e-15);
    }

    #[test]
    fn errors_name_the_line_the_field_and_what_is_allowed() {
        let err = |from: &str, to: &str| {
            let text = COMPASS.replacen(from, to, 1);
            assert_ne!(text, COMPASS, "{from:?} not in the file");
            read_text(&text).unwrap_err().to_string()
        };
        let line_of = |needle: &str| {
            COMPASS
                .lines()
                .position(|l| l.contains(needle))
                .map(|k| k + 1)
                .unwrap()
        };
        let e = err("parent = \"stance leg\"", "parent = \"stance leggy\"");
        assert!(
            e.starts_with(&format!("t.toml:{}:", line_of("parent = \"stance leg\"")))
                && e.contains("linkage.link.parent")
                && e.contains("a link listed before"),
            "{e}"
        );
        let e = err("length_m = 1.0", "length_m = -1.0");
        assert!(
            e.contains("length_m = -1") && e.contains("stance leg") && e.starts_with("t.toml:"),
            "{e}"
        );
        let e = err("foot = \"swing foot\"", "foot = \"toe\"");
        assert!(
            e.contains("linkage.strike.foot") && e.contains("[[linkage.point]]"),
            "{e}"
        );
        let e = err("[\"stance leg\", 180.0]]", "[\"swing leg\", 180.0]]");
        assert!(e.contains("each link named once"), "{e}");
        let e = err("name = \"swing leg\"", "name = \"stance leg\"");
        assert!(e.contains("a name no other link has"), "{e}");
        // A massless swing leg carrying nothing: M(q) would be singular.
        let i = COMPASS.rfind("mass_kg = 5.0").unwrap();
        let text = format!("{}mass_kg = 0.0{}", &COMPASS[..i], &COMPASS[i + 13..]);
        let e = read_text(&text).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("t.toml:{}:", line_of("name = \"swing leg\"")))
                && e.contains("M(q) is singular"),
            "{e}"
        );
        let e = err("com_m = 0.5", "com_m = 0.5\nmass = 3");
        assert!(
            e.contains("unknown field `mass`") && e.contains("did you mean"),
            "{e}"
        );
    }
}
