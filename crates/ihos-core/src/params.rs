//! [`Params`]: the paper's parameters, with its defaults and named presets.

/// The parameters of the two phases, named as in the paper (Section 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// `n_s`: seeds per cell (inside the cell, whatever its shape).
    pub n_s: u32,
    /// `n_i`: gradient-guided integration steps before Newton.
    pub n_i: u32,
    /// `n_N1`: directional Newton steps of the seed projection (Eq. 2).
    pub n_n1: u32,
    /// `ε1`: seed projection tolerance, relative to the field's range.
    pub eps1: f64,
    /// `n_N2`: Newton steps along the view ray per fragment (Eq. 3).
    pub n_n2: u32,
    /// `ε2`: fragment tolerance, relative to the field's range.
    pub eps2: f64,
    /// `s_q`: quad half-size as a multiple of the seed spacing.
    pub s_q: f64,
    /// Largest angle, in degrees, between a fragment's gradient and its sample's normal
    /// before the fragment is taken to have jumped to another sheet.
    pub max_angle_deg: f64,
    /// Where phase 1 puts its seeds ([`crate::coverage`]).
    pub coverage: crate::Coverage,
    /// FTLE quad sizing ([`crate::ftle`]): each lattice seed's quad scaled by how far its
    /// neighbours land from it on the surface (off by default, as in the paper's previews:
    /// it only ever enlarges quads, so it costs overdraw).
    pub ftle: bool,
    /// Clip planes (phase 2 and the exact renderer): only surface points on the kept side of
    /// every plane are drawn. None by default.
    pub clip: crate::ClipPlanes,
}

impl Default for Params {
    /// The paper's settings for its small dataset with `s_q = 1.5` (Figure 9), with
    /// adaptive coverage.
    fn default() -> Self {
        Self {
            n_s: 1000,
            n_i: 50,
            n_n1: 10,
            eps1: 1e-3,
            n_n2: 3,
            eps2: 1e-4,
            s_q: 1.5,
            max_angle_deg: 60.0,
            coverage: crate::Coverage::Adaptive,
            ftle: false,
            clip: crate::ClipPlanes::NONE,
        }
    }
}

/// The parameters phase 1 uses. Surfaces made for one isovalue set are reused while these
/// stay the same ([`crate::RenderSession`]); a change of any other parameter redraws phase 2
/// only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase1Params {
    /// `n_s`.
    pub n_s: u32,
    /// `n_i`.
    pub n_i: u32,
    /// `n_N1`.
    pub n_n1: u32,
    /// `ε1`.
    pub eps1: f64,
    /// `s_q` (the quads are sized in phase 1).
    pub s_q: f64,
    /// Seed placement.
    pub coverage: crate::Coverage,
    /// FTLE quad sizing (computed in phase 1).
    pub ftle: bool,
}

/// The named presets.
pub const PRESETS: [&str; 3] = ["paper", "paper-large", "fast"];

impl Params {
    /// A named preset: `paper` (the default: `n_s = 10³`), `paper-large` (`n_s = 8³`, the
    /// paper's large dataset), `fast` (`n_s = 6³`, `n_i = 20`, `s_q = 2.0`: fewer, larger
    /// quads).
    pub fn preset(name: &str) -> Option<Self> {
        let paper = Self::default();
        Some(match name {
            "paper" => paper,
            "paper-large" => Self { n_s: 512, ..paper },
            "fast" => Self {
                n_s: 216,
                n_i: 20,
                s_q: 2.0,
                ..paper
            },
            _ => return None,
        })
    }

    /// The parameters phase 1 uses. Every field of [`Params`] is named here, as phase 1's or
    /// as phase 2's, so a new parameter cannot be left out of the choice by accident.
    pub fn phase1(&self) -> Phase1Params {
        let Params {
            n_s,
            n_i,
            n_n1,
            eps1,
            s_q,
            coverage,
            ftle,
            // Phase 2's: the fragment refinement, the sheet-jump angle and the clip planes
            // (applied per hit).
            n_n2: _,
            eps2: _,
            max_angle_deg: _,
            clip: _,
        } = *self;
        Phase1Params {
            n_s,
            n_i,
            n_n1,
            eps1,
            s_q,
            coverage,
            ftle,
        }
    }

    /// Checks that the parameters can run: positive `n_s`, tolerances and `s_q` (finite), an
    /// angle in `(0°, 180°]`, and counts within bounds that keep one render finite
    /// (`n_s ≤ 10⁶`, `n_i`, `n_N1`, `n_N2 ≤ 10⁴`).
    ///
    /// # Errors
    /// The [`ParamsError`] naming the parameter.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if self.n_s == 0 || self.n_s > crate::sample::MAX_SEEDS {
            return Err(ParamsError::Seeds(self.n_s));
        }
        for (name, v) in [("n_i", self.n_i), ("n_N1", self.n_n1), ("n_N2", self.n_n2)] {
            if v > 10_000 {
                return Err(ParamsError::Steps { name, value: v });
            }
        }
        for (name, v) in [("ε1", self.eps1), ("ε2", self.eps2), ("s_q", self.s_q)] {
            if !positive(v) {
                return Err(ParamsError::NotPositive { name, value: v });
            }
        }
        if !(self.max_angle_deg > 0.0 && self.max_angle_deg <= 180.0) {
            return Err(ParamsError::Angle(self.max_angle_deg));
        }
        Ok(())
    }
}

/// Why parameters cannot run ([`Params::validate`]), naming the parameter as the paper does.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ParamsError {
    /// `n_s` outside `1..=10⁶`.
    #[error("n_s = {0}: expected 1..=10⁶ seeds per cell")]
    Seeds(u32),
    /// A step count above 10⁴.
    #[error("{name} = {value}: at most 10⁴ steps")]
    Steps {
        /// `n_i`, `n_N1` or `n_N2`.
        name: &'static str,
        /// Its value.
        value: u32,
    },
    /// A tolerance or quad size that is not a positive number.
    #[error("{name} = {value}: expected a positive number")]
    NotPositive {
        /// `ε1`, `ε2` or `s_q`.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A gradient angle threshold outside `(0°, 180°]`.
    #[error("gradient angle threshold {0}°: expected degrees in (0, 180]")]
    Angle(f64),
}
