//! The basin of any system's return map ([`Returns`]): the slice through its cycle's point
//! that a basin classifies ([`slice_of`]), the fate of one start ([`classify_returns`],
//! [`classify_offset`]) and the whole slice as the picture a view draws ([`picture`], its axes
//! in the views' notation: [`symbol`]) — one walk of returns for the command line, the Python
//! bindings and the app alike.

use nalgebra::SVector;

use super::cycle::Returns;
use crate::methods::basin::{BasinPicture, Fate, Slice, SliceFates, classify_by, classify_rows};

/// Converged within this distance of z* (section coordinates), as every basin.
pub const CONVERGED: f64 = 1e-6;

/// [`classify_by`] over a return map of plain numbers (section coordinates of 1 to 8
/// dimensions): the fate of the start `z0`, walked up to `max_returns` returns.
pub fn classify_returns(r: &dyn Returns, z_star: &[f64], z0: &[f64], max_returns: usize) -> Fate {
    if let Some(fate) = r.classify(z0, max_returns) {
        return fate;
    }
    fn go<const M: usize>(r: &dyn Returns, z_star: &[f64], z0: &[f64], max: usize) -> Fate {
        classify_by(
            |z: &SVector<f64, M>| {
                r.step(z.as_slice())
                    .filter(|v| v.len() == M)
                    .map(|v| SVector::from_column_slice(&v))
            },
            &SVector::from_column_slice(z_star),
            &SVector::from_column_slice(z0),
            max,
            CONVERGED,
            None,
        )
    }
    match z_star.len() {
        1 => go::<1>(r, z_star, z0, max_returns),
        2 => go::<2>(r, z_star, z0, max_returns),
        3 => go::<3>(r, z_star, z0, max_returns),
        4 => go::<4>(r, z_star, z0, max_returns),
        5 => go::<5>(r, z_star, z0, max_returns),
        6 => go::<6>(r, z_star, z0, max_returns),
        7 => go::<7>(r, z_star, z0, max_returns),
        8 => go::<8>(r, z_star, z0, max_returns),
        _ => Fate::Undecided,
    }
}

/// The fate of the start z* + `offsets` along the section's coordinates `axes`.
pub fn classify_offset(
    r: &dyn Returns,
    z_star: &[f64],
    axes: [usize; 2],
    offsets: [f64; 2],
    max_returns: usize,
) -> Fate {
    let mut z0 = z_star.to_vec();
    z0[axes[0]] += offsets[0];
    z0[axes[1]] += offsets[1];
    classify_returns(r, z_star, &z0, max_returns)
}

/// The slice through the cycle's point of `returns` that a basin classifies: along the
/// coordinates named `axes` (by their names, with or without the unit; the return map's
/// default slice without), over `half_range` (the default's without), `grid` starts a side.
/// The error says why the section has no such slice, or which name it lacks.
pub fn slice_of(
    returns: &dyn Returns,
    axes: Option<&[String]>,
    half_range: Option<[f64; 2]>,
    grid: usize,
) -> Result<Slice, String> {
    let coords = returns.coords();
    let z_star = returns.fixed_point();
    if !(1..=8).contains(&z_star.len()) || coords.len() != z_star.len() {
        return Err(format!(
            "a section of {} coordinates ({} named) is not one a basin walks",
            z_star.len(),
            coords.len()
        ));
    }
    if z_star.len() < 2 {
        return Err(format!(
            "its section has one coordinate ({}): a basin's slice needs two to vary",
            coords.join(", ")
        ));
    }
    let (default_axes, mut half) = returns.default_slice();
    let axes = match axes {
        None => default_axes,
        Some(names) => {
            let find = |n: &str| {
                coords
                    .iter()
                    .position(|c| c == n || c.split(' ').next() == Some(n))
                    .ok_or_else(|| {
                        format!(
                            "--axes: {n} is not a coordinate of the section (it has {})",
                            coords.join(", ")
                        )
                    })
            };
            if names.len() != 2 {
                return Err(format!(
                    "--axes takes two coordinates, e.g. --axes {}",
                    coords.join(",")
                ));
            }
            let axes = [find(&names[0])?, find(&names[1])?];
            if axes[0] == axes[1] {
                return Err("--axes must name two different coordinates".into());
            }
            axes
        }
    };
    if let Some(h) = half_range {
        half = h;
    }
    Ok(Slice {
        axes,
        half_range: half,
        grid,
    })
}

/// The labels of a slice's two axes: "δ" and the coordinate's name with its unit.
pub fn slice_labels(returns: &dyn Returns, slice: &Slice) -> [String; 2] {
    let coords = returns.coords();
    slice.axes.map(|a| format!("δ{}", coords[a]))
}

/// A coordinate's command-line name as the views write it: `dq1 (rad/s)` as `q̇1 (rad/s)`,
/// `dphi` as `φ̇`, `theta` as `θ` (a rate is its variable with a dot); other names as they are.
pub fn symbol(coord: &str) -> String {
    let (name, unit) = coord.split_once(' ').unwrap_or((coord, ""));
    let greek = |v: &str| match v {
        "theta" => Some("θ".to_string()),
        "phi" => Some("φ".to_string()),
        "psi" => Some("ψ".to_string()),
        _ => None,
    };
    let plain = |v: &str| {
        let mut c = v.chars();
        matches!(c.next(), Some('q' | 'r' | 'x' | 'y'))
            && c.all(|d| d.is_ascii_digit())
            && v.is_ascii()
    };
    let variable = |v: &str| greek(v).or_else(|| plain(v).then(|| v.to_string()));
    let shown = match name.strip_prefix('d').and_then(variable) {
        // The dot over the variable's letter, before its index.
        Some(v) => {
            let split = v.char_indices().nth(1).map_or(v.len(), |(i, _)| i);
            format!("{}\u{307}{}", &v[..split], &v[split..])
        }
        None => greek(name).unwrap_or_else(|| name.to_string()),
    };
    if unit.is_empty() {
        shown
    } else {
        format!("{shown} {unit}")
    }
}

/// The basin of `returns` on its default slice, `grid` starts a side, each walked up to
/// `max_returns` returns (rows in parallel): the picture a view draws, with the seconds it
/// took.
pub fn picture(
    returns: &dyn Returns,
    grid: usize,
    max_returns: usize,
) -> Result<BasinPicture, String> {
    let started = std::time::Instant::now();
    let slice = slice_of(returns, None, None, grid)?;
    let z_star = returns.fixed_point();
    let (xs, ys) = (slice.offsets(0), slice.offsets(1));
    let rows: Vec<usize> = (0..grid).collect();
    let fates = classify_rows(&rows, &xs, &ys, &|| {}, |dx, dy| {
        classify_offset(returns, &z_star, slice.axes, [dx, dy], max_returns)
    });
    let coords = returns.coords();
    let [x_label, y_label] = slice.axes.map(|a| format!("δ{}", symbol(&coords[a])));
    Ok(BasinPicture::new(
        &SliceFates::of_rows(&slice, fates),
        x_label,
        y_label,
        returns.words(),
        started.elapsed().as_secs_f64(),
    ))
}

#[cfg(test)]
mod tests {
    use super::symbol;

    #[test]
    fn rates_get_their_dot_and_greek_names_their_letter() {
        assert_eq!(symbol("dq1 (rad/s)"), "q\u{307}1 (rad/s)");
        assert_eq!(symbol("q1 (rad)"), "q1 (rad)");
        assert_eq!(symbol("dphi (rad/s)"), "φ\u{307} (rad/s)");
        assert_eq!(symbol("theta (rad)"), "θ (rad)");
        assert_eq!(symbol("dtheta"), "θ\u{307}");
        assert_eq!(symbol("dr (m/s)"), "r\u{307} (m/s)");
        // Names that are not a variable stay as they are.
        assert_eq!(symbol("phase (rad)"), "phase (rad)");
        assert_eq!(symbol("dummy (m)"), "dummy (m)");
        assert_eq!(
            symbol("q̇0 after the heel strike (rad/s)"),
            "q̇0 after the heel strike (rad/s)"
        );
    }
}
