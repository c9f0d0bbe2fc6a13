//! Which quantity of a PyFR solution to draw: a stored variable (the conservative ones of the
//! Euler and Navier–Stokes systems, `rho, rhou, rhov, rhow, E`; the artificial-compressibility
//! systems' `p, u, v, w`), or one derived from them at each solution point — velocity
//! components, velocity magnitude and pressure, as `pyfr export` derives them.

use crate::vtu::Component;

/// A quantity of the solution, evaluated from the stored variables at one point.
#[derive(Clone, Debug, PartialEq)]
pub enum Quantity {
    /// Stored variable `i`.
    Stored(usize),
    /// Velocity component `a` (0..3) of a conservative system: `ρu_a / ρ`.
    Velocity(usize),
    /// Velocity magnitude: `|ρu| / ρ` (conservative) or `|(u, v, w)|` (stored velocity).
    Speed {
        /// The stored indices of the momentum (conservative) or velocity components.
        of: [usize; 3],
        /// Whether they are momenta, to be divided by ρ (stored variable 0).
        momentum: bool,
    },
    /// Pressure of a conservative system with ratio of specific heats `gamma`:
    /// `(γ − 1)(E − |ρu|² / 2ρ)`.
    Pressure {
        /// γ from the config's `[constants] gamma`.
        gamma: f64,
    },
}

impl Quantity {
    /// The quantity at a point with stored variables `q`.
    pub fn at(&self, q: &[f64]) -> f64 {
        match *self {
            Quantity::Stored(i) => q[i],
            Quantity::Velocity(a) => q[1 + a] / q[0],
            Quantity::Speed { of, momentum } => {
                let m = of.map(|i| q[i]);
                let norm = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
                if momentum { norm / q[0] } else { norm }
            }
            Quantity::Pressure { gamma } => {
                let m2 = q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
                (gamma - 1.0) * (q[4] - 0.5 * m2 / q[0])
            }
        }
    }
}

/// The stored variables of a conservative system in three dimensions.
const CONSERVATIVE: [&str; 5] = ["rho", "rhou", "rhov", "rhow", "E"];

/// The names a user may ask for, given the stored `fields`: the stored ones, then the derived
/// ones (`u`, `v`, `w`, `p` and the vector `velocity` for conservative systems; `velocity` for
/// systems that store `u`, `v`, `w`).
pub fn names(fields: &[String]) -> Vec<String> {
    let mut out: Vec<String> = fields.to_vec();
    if fields == CONSERVATIVE {
        out.extend(["u", "v", "w", "p", "velocity"].map(String::from));
    } else if velocity_of(fields).is_some() {
        out.push("velocity".into());
    }
    out
}

fn velocity_of(fields: &[String]) -> Option<[usize; 3]> {
    let at = |n: &str| fields.iter().position(|f| f == n);
    Some([at("u")?, at("v")?, at("w")?])
}

/// The quantity named `name` (default: the first stored variable) with `component` for the
/// vector `velocity`; `gamma` is the config's `[constants] gamma` (as written), needed for
/// pressure. Returns the quantity and the name the dataset's field takes.
///
/// # Errors
/// An unknown name (listing the known ones), a component of a scalar, the vector without a
/// component, pressure without a numeric γ.
pub fn choose(
    fields: &[String],
    name: Option<&str>,
    component: Component,
    gamma: Option<&str>,
) -> Result<(Quantity, String), String> {
    let known = names(fields);
    let name = name.unwrap_or(fields.first().map_or("", String::as_str));
    if !known.iter().any(|k| k == name) {
        return Err(format!(
            "no field \"{name}\" (choose from {})",
            known.join(", ")
        ));
    }
    let conservative = fields == CONSERVATIVE;
    if name == "velocity" {
        let of = if conservative {
            [1, 2, 3]
        } else {
            velocity_of(fields).expect("listed")
        };
        return match component {
            Component::Scalar => {
                Err("velocity is a vector: choose a component (0, 1, 2) or magnitude".into())
            }
            Component::Magnitude => Ok((
                Quantity::Speed {
                    of,
                    momentum: conservative,
                },
                "velocity magnitude".into(),
            )),
            Component::Index(a) if a < 3 => Ok((
                if conservative {
                    Quantity::Velocity(a)
                } else {
                    Quantity::Stored(of[a])
                },
                ["u", "v", "w"][a].into(),
            )),
            Component::Index(a) => Err(format!("component {a} requested of a 3-component vector")),
        };
    }
    if component != Component::Scalar {
        return Err(format!(
            "\"{name}\" is a scalar: a component applies to velocity only"
        ));
    }
    let quantity = match (conservative, name) {
        (true, "u" | "v" | "w") => Quantity::Velocity(usize::from(name.as_bytes()[0] - b'u')),
        (true, "p") => {
            let g = gamma.unwrap_or("");
            let gamma = g
                .parse::<f64>()
                .ok()
                .filter(|g| g.is_finite())
                .ok_or_else(|| {
                    format!(
                        "pressure needs [constants] gamma as a number in the config (found \"{g}\")"
                    )
                })?;
            Quantity::Pressure { gamma }
        }
        _ => Quantity::Stored(fields.iter().position(|f| f == name).expect("listed")),
    };
    Ok((quantity, name.to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn primitives_from_conservative_variables() {
        let f = fields(&CONSERVATIVE);
        // rho = 2, velocity (1, -2, 3), p = 5, gamma = 1.4: E = p/(γ-1) + ρ|u|²/2.
        let (rho, u, p, g) = (2.0, [1.0, -2.0, 3.0], 5.0, 1.4);
        let e = p / (g - 1.0) + 0.5 * rho * (1.0 + 4.0 + 9.0);
        let q = [rho, rho * u[0], rho * u[1], rho * u[2], e];
        let at = |name: &str, c: Component| {
            let (quantity, _) = choose(&f, Some(name), c, Some("1.4")).unwrap();
            quantity.at(&q)
        };
        assert_eq!(at("rho", Component::Scalar), rho);
        assert_eq!(at("v", Component::Scalar), -2.0);
        assert_eq!(at("velocity", Component::Index(2)), 3.0);
        assert!((at("p", Component::Scalar) - p).abs() < 1e-12);
        assert!((at("velocity", Component::Magnitude) - 14f64.sqrt()).abs() < 1e-12);
        assert_eq!(choose(&f, None, Component::Scalar, None).unwrap().1, "rho");
    }

    #[test]
    fn refusals_name_what_to_do() {
        let f = fields(&CONSERVATIVE);
        let err = |name, c, g| choose(&f, Some(name), c, g).unwrap_err();
        assert!(err("T", Component::Scalar, None).contains("choose from rho, rhou"));
        assert!(err("velocity", Component::Scalar, None).contains("or magnitude"));
        assert!(err("rho", Component::Index(0), None).contains("velocity only"));
        assert!(err("p", Component::Scalar, Some("gam")).contains("\"gam\""));
        let ac = fields(&["p", "u", "v", "w"]);
        let (q, name) = choose(&ac, Some("velocity"), Component::Index(1), None).unwrap();
        assert_eq!((q, name.as_str()), (Quantity::Stored(2), "v"));
    }
}
