//! Colour maps for colouring by a field: viridis, cividis (both perceptually uniform, the
//! latter also for colour-vision deficiencies) and coolwarm (diverging), each as 17 samples of
//! the published maps (matplotlib's tables) interpolated linearly.

use ihos_core::constants::COLORMAP_SAMPLES;
use serde::Deserialize;

/// A colour map.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Colormap {
    /// Viridis (the default).
    #[default]
    Viridis,
    /// Cividis.
    Cividis,
    /// Coolwarm (diverging: blue, white, red).
    Coolwarm,
}

impl Colormap {
    /// Its samples, evenly spaced over `[0, 1]` (what the GPU interpolates as [`Colormap::color`]
    /// does).
    pub fn table(self) -> &'static [[f64; 3]; COLORMAP_SAMPLES] {
        match self {
            Self::Viridis => &VIRIDIS,
            Self::Cividis => &CIVIDIS,
            Self::Coolwarm => &COOLWARM,
        }
    }

    /// The colour (RGB in `[0, 1]`) of `x` in `[0, 1]` (clamped; NaN maps to 0).
    pub fn color(self, x: f64) -> [f64; 3] {
        let table = self.table();
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        let f = x * (table.len() - 1) as f64;
        let i = (f.floor() as usize).min(table.len() - 2);
        let w = f - i as f64;
        [0, 1, 2].map(|c| table[i][c] * (1.0 - w) + table[i + 1][c] * w)
    }
}

const VIRIDIS: [[f64; 3]; COLORMAP_SAMPLES] = [
    [0.2670, 0.0049, 0.3294],
    [0.2823, 0.0950, 0.4173],
    [0.2788, 0.1755, 0.4834],
    [0.2590, 0.2515, 0.5247],
    [0.2297, 0.3224, 0.5457],
    [0.1994, 0.3876, 0.5546],
    [0.1727, 0.4488, 0.5579],
    [0.1490, 0.5081, 0.5573],
    [0.1276, 0.5669, 0.5506],
    [0.1206, 0.6258, 0.5335],
    [0.1579, 0.6838, 0.5017],
    [0.2461, 0.7389, 0.4520],
    [0.3692, 0.7889, 0.3829],
    [0.5160, 0.8312, 0.2943],
    [0.6785, 0.8637, 0.1895],
    [0.8456, 0.8873, 0.0997],
    [0.9932, 0.9062, 0.1439],
];

const CIVIDIS: [[f64; 3]; COLORMAP_SAMPLES] = [
    [0.0000, 0.1351, 0.3048],
    [0.0000, 0.1788, 0.4148],
    [0.1034, 0.2204, 0.4358],
    [0.1951, 0.2644, 0.4259],
    [0.2637, 0.3078, 0.4228],
    [0.3242, 0.3513, 0.4263],
    [0.3808, 0.3952, 0.4357],
    [0.4352, 0.4398, 0.4511],
    [0.4887, 0.4853, 0.4710],
    [0.5478, 0.5319, 0.4717],
    [0.6091, 0.5798, 0.4636],
    [0.6720, 0.6293, 0.4480],
    [0.7365, 0.6806, 0.4240],
    [0.8027, 0.7340, 0.3902],
    [0.8707, 0.7896, 0.3433],
    [0.9411, 0.8475, 0.2758],
    [0.9957, 0.9093, 0.2178],
];

const COOLWARM: [[f64; 3]; COLORMAP_SAMPLES] = [
    [0.2298, 0.2987, 0.7537],
    [0.3042, 0.4069, 0.8453],
    [0.3837, 0.5102, 0.9178],
    [0.4677, 0.6056, 0.9685],
    [0.5543, 0.6901, 0.9955],
    [0.6408, 0.7608, 0.9978],
    [0.7240, 0.8149, 0.9757],
    [0.8006, 0.8504, 0.9300],
    [0.8674, 0.8644, 0.8626],
    [0.9256, 0.8255, 0.7711],
    [0.9595, 0.7670, 0.6741],
    [0.9697, 0.6905, 0.5751],
    [0.9567, 0.5980, 0.4773],
    [0.9214, 0.4914, 0.3834],
    [0.8654, 0.3711, 0.2958],
    [0.7906, 0.2314, 0.2162],
    [0.7057, 0.0156, 0.1502],
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_run_from_their_first_to_their_last_colour() {
        assert_eq!(Colormap::Viridis.color(0.0), VIRIDIS[0]);
        assert_eq!(Colormap::Viridis.color(1.0), VIRIDIS[16]);
        assert_eq!(Colormap::Coolwarm.color(2.0), COOLWARM[16]);
        assert_eq!(Colormap::Cividis.color(f64::NAN), CIVIDIS[0]);
        // Viridis brightens monotonically (its green channel rises).
        let g: Vec<f64> = (0..=20)
            .map(|k| Colormap::Viridis.color(f64::from(k) / 20.0)[1])
            .collect();
        assert!(g.windows(2).all(|w| w[1] > w[0]));
    }
}
