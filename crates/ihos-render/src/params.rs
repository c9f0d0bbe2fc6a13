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
}

impl Default for Params {
    /// The paper's settings for its small dataset with `s_q = 1.5` (Figure 9).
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
        }
    }
}

/// The named presets.
pub const PRESETS: [&str; 3] = ["paper", "paper-large", "fast"];

impl Params {
    /// A named preset: `paper` (the default: `n_s = 10³`), `paper-large` (`n_s = 8³`, the
    /// paper's large dataset), `fast` (`n_s = 6³`, `n_i = 20`, `s_q = 1.2`).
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
}
