//! The choices of a render, each defined once: the [`Method`], where it runs
//! ([`BackendChoice`]), phase 2's [`DepthMode`] and phase 1's [`Coverage`]. With the `serde`
//! feature they are read from scene files by their kebab-case names (`certified`, `auto`, …);
//! with the `clap` feature they are command-line values under the same names; [`FromStr`]
//! parses those names (the Python package's keyword arguments).

use std::str::FromStr;

/// How the isosurfaces are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Method {
    /// The two-phase iHOS method (seed projection, then quad refinement along view rays).
    #[default]
    Ihos,
    /// The exact f64 ray caster (robust root isolation per cell): slow, final quality.
    Exact,
    /// iHOS on the CPU with every hit verified and every other pixel traced exactly: the
    /// exact renderer's picture (to 1e-10 of the diameter).
    Certified,
    /// What today's tools show: each cell cut into K³ sub-cells, marching tetrahedra, the
    /// triangles ray cast (CPU), for comparison.
    Linear,
}

impl Method {
    /// Every method.
    pub const ALL: [Self; 4] = [
        Method::Ihos,
        Method::Exact,
        Method::Certified,
        Method::Linear,
    ];

    /// Its name in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Ihos => "ihos",
            Method::Exact => "exact",
            Method::Certified => "certified",
            Method::Linear => "linear",
        }
    }

    /// Whether it can run on the GPU backend (only iHOS does).
    pub fn runs_on_gpu(self) -> bool {
        self == Method::Ihos
    }
}

/// Where a render runs, chosen at run time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum BackendChoice {
    /// The GPU backend on a hardware adapter; the CPU backend when there is none or only a
    /// software one (lavapipe), which is slower than the CPU backend.
    #[default]
    Auto,
    /// The CPU (rayon), always available.
    Cpu,
    /// The GPU (wgpu: Vulkan, Metal, DX12; Mesa's lavapipe counts), or an error without one.
    Gpu,
}

/// Which depth phase 2's depth test uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum DepthMode {
    /// The quad's own depth (the paper's; keeps early depth rejection).
    #[default]
    Quad,
    /// The refined hit's depth.
    Exact,
}

/// Where phase 1 seeds a cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Coverage {
    /// The lattice where the cell's polynomial is monotone along an axis; elsewhere, per
    /// isovalue, seeds in the sub-boxes of a Bernstein subdivision that can hold the surface
    /// ([`crate::coverage`]): thin sheets, small closed surfaces.
    #[default]
    Adaptive,
    /// The paper's: the same lattice of `n_s` seeds in every active cell.
    Fixed,
}

impl BackendChoice {
    /// Every choice.
    pub const ALL: [Self; 3] = [BackendChoice::Auto, BackendChoice::Cpu, BackendChoice::Gpu];

    /// Its name in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BackendChoice::Auto => "auto",
            BackendChoice::Cpu => "cpu",
            BackendChoice::Gpu => "gpu",
        }
    }
}

impl DepthMode {
    /// Every depth mode.
    pub const ALL: [Self; 2] = [DepthMode::Quad, DepthMode::Exact];

    /// Its name in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DepthMode::Quad => "quad",
            DepthMode::Exact => "exact",
        }
    }
}

impl Coverage {
    /// Every coverage.
    pub const ALL: [Self; 2] = [Coverage::Adaptive, Coverage::Fixed];

    /// Its name in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Coverage::Adaptive => "adaptive",
            Coverage::Fixed => "fixed",
        }
    }
}

/// A name that is none of a choice's: `what "name": one of a, b, c`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what} {name:?}: one of {choices}")]
pub struct UnknownName {
    /// What was being chosen (`method`, `backend`, …).
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// The names there are, comma-separated.
    pub choices: String,
}

/// The one of `all` named `name` (by `name_of`), else [`UnknownName`].
fn named<T: Copy>(
    what: &'static str,
    name: &str,
    all: &[T],
    name_of: fn(T) -> &'static str,
) -> Result<T, UnknownName> {
    all.iter()
        .copied()
        .find(|&v| name_of(v) == name)
        .ok_or_else(|| UnknownName {
            what,
            name: name.to_owned(),
            choices: all
                .iter()
                .map(|&v| name_of(v))
                .collect::<Vec<_>>()
                .join(", "),
        })
}

impl FromStr for Method {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        named("method", s, &Self::ALL, Self::name)
    }
}

impl FromStr for BackendChoice {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        named("backend", s, &Self::ALL, Self::name)
    }
}

impl FromStr for DepthMode {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        named("depth", s, &Self::ALL, Self::name)
    }
}

impl FromStr for Coverage {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        named("coverage", s, &Self::ALL, Self::name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each name parses back to its value; another name is an error listing them all.
    #[test]
    fn names_parse_back_and_others_list_the_choices() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
        }
        for b in BackendChoice::ALL {
            assert_eq!(b.name().parse::<BackendChoice>(), Ok(b));
        }
        for d in DepthMode::ALL {
            assert_eq!(d.name().parse::<DepthMode>(), Ok(d));
        }
        for c in Coverage::ALL {
            assert_eq!(c.name().parse::<Coverage>(), Ok(c));
        }
        let e = "marching-cubes".parse::<Method>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "method \"marching-cubes\": one of ihos, exact, certified, linear"
        );
    }
}
