//! The choices of a render, each defined once: the [`Method`], where it runs
//! ([`BackendChoice`]), phase 2's [`DepthMode`] and phase 1's [`Coverage`]. With the `serde`
//! feature they are read from scene files by their kebab-case names (`certified`, `auto`, …);
//! with the `clap` feature they are command-line values under the same names.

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
