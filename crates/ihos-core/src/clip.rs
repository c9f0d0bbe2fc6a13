//! [`ClipPlanes`]: half-spaces that cut the data open. Every method keeps only the surface
//! points on the kept side of every plane: phase 2 drops quads wholly beyond a plane and
//! fragments whose refined hit lies beyond one (on both backends), the exact renderer
//! searches each ray only inside the kept interval. The cut is per hit, so it is as exact as
//! the hit itself: no cracks, no faceting along the cut.

use crate::Ray;
use crate::constants::MAX_CLIP_PLANES;
use crate::vec3::{dot, normalize};

/// One clip plane: the side the normal points to is kept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point of the plane.
    pub point: [f64; 3],
    /// The normal, towards the kept side (need not be of unit length).
    pub normal: [f64; 3],
}

/// Up to [`MAX_CLIP_PLANES`] planes, stored as `[n, d]` with `n` of unit length: a point `p`
/// is kept when `n·p + d ≥ 0` for every plane. `Copy`, so that [`crate::Params`] stays `Copy`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClipPlanes {
    planes: [[f64; 4]; MAX_CLIP_PLANES],
    len: usize,
}

/// Why clip planes cannot be used ([`ClipPlanes::new`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ClipError {
    /// More planes than [`MAX_CLIP_PLANES`].
    #[error("{0} clip planes: at most {MAX_CLIP_PLANES}")]
    TooMany(usize),
    /// A plane (1-based) whose point or normal is not finite.
    #[error("clip plane {0}: point and normal must be finite")]
    NotFinite(usize),
    /// A plane (1-based) with a zero normal.
    #[error("clip plane {0}: the normal must not be zero")]
    ZeroNormal(usize),
}

impl ClipPlanes {
    /// No planes: nothing is clipped.
    pub const NONE: Self = Self {
        planes: [[0.0; 4]; MAX_CLIP_PLANES],
        len: 0,
    };

    /// The planes `planes`.
    ///
    /// # Errors
    /// The [`ClipError`]: more than [`MAX_CLIP_PLANES`] planes, a non-finite point or normal,
    /// or a zero normal (naming the plane, 1-based).
    pub fn new(planes: &[Plane]) -> Result<Self, ClipError> {
        if planes.len() > MAX_CLIP_PLANES {
            return Err(ClipError::TooMany(planes.len()));
        }
        let mut out = Self::NONE;
        for (k, p) in planes.iter().enumerate() {
            let all = p.point.iter().chain(&p.normal);
            if all.clone().any(|x| !x.is_finite()) {
                return Err(ClipError::NotFinite(k + 1));
            }
            let n = normalize(p.normal);
            if p.normal == [0.0; 3] || n.iter().any(|x| !x.is_finite()) {
                return Err(ClipError::ZeroNormal(k + 1));
            }
            out.planes[k] = [n[0], n[1], n[2], -dot(n, p.point)];
        }
        out.len = planes.len();
        Ok(out)
    }

    /// The planes as `[n, d]` (unit `n`; kept where `n·p + d ≥ 0`).
    pub fn planes(&self) -> &[[f64; 4]] {
        &self.planes[..self.len]
    }

    /// Whether there are no planes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The signed distance of `p` to the nearest plane's discarded side: non-negative where
    /// `p` is kept (infinite without planes).
    #[inline]
    pub fn margin(&self, p: [f64; 3]) -> f64 {
        self.planes()
            .iter()
            .map(|q| q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3])
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether `p` is on the kept side of every plane.
    #[inline]
    pub fn keeps(&self, p: [f64; 3]) -> bool {
        self.margin(p) >= 0.0
    }

    /// The interval `[t0, t1]` (within `[0, ∞]`) of the ray's parameter that every plane
    /// keeps, or `None` where nothing of the ray is kept. The intersection of half-lines.
    pub fn window(&self, ray: &Ray) -> Option<(f64, f64)> {
        let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
        for q in self.planes() {
            let n = [q[0], q[1], q[2]];
            let s = dot(n, ray.origin) + q[3];
            let dn = dot(n, ray.dir);
            if dn == 0.0 {
                if s < 0.0 {
                    return None;
                }
            } else if dn > 0.0 {
                t0 = t0.max(-s / dn);
            } else {
                t1 = t1.min(-s / dn);
            }
        }
        (t0 <= t1).then_some((t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_keeps_the_interval_on_the_kept_side_of_every_plane() {
        let clip = ClipPlanes::new(&[
            Plane {
                point: [1.0, 0.0, 0.0],
                normal: [2.0, 0.0, 0.0],
            },
            Plane {
                point: [3.0, 0.0, 0.0],
                normal: [-1.0, 0.0, 0.0],
            },
        ])
        .unwrap();
        let ray = Ray {
            origin: [0.0, 0.5, 0.0],
            dir: [1.0, 0.0, 0.0],
        };
        assert_eq!(clip.window(&ray), Some((1.0, 3.0)));
        assert!(clip.keeps([2.0, 9.0, 9.0]) && !clip.keeps([0.5, 0.0, 0.0]));
        assert!((clip.margin([1.5, 0.0, 0.0]) - 0.5).abs() < 1e-15);
        // Parallel to a plane, on its discarded side: nothing kept.
        let side = Ray {
            origin: [0.0, 0.0, 0.0],
            dir: [0.0, 1.0, 0.0],
        };
        assert_eq!(clip.window(&side), None);
        assert_eq!(ClipPlanes::NONE.window(&side), Some((0.0, f64::INFINITY)));
    }

    #[test]
    fn bad_planes_are_refused_with_their_number() {
        let zero = Plane {
            point: [0.0; 3],
            normal: [0.0; 3],
        };
        let e = ClipPlanes::new(&[zero]).unwrap_err();
        assert_eq!(e, ClipError::ZeroNormal(1));
        assert!(
            e.to_string().contains("clip plane 1") && e.to_string().contains("zero"),
            "{e}"
        );
        let many = vec![
            Plane {
                point: [0.0; 3],
                normal: [1.0, 0.0, 0.0]
            };
            MAX_CLIP_PLANES + 1
        ];
        let e = ClipPlanes::new(&many).unwrap_err();
        assert_eq!(e, ClipError::TooMany(MAX_CLIP_PLANES + 1));
        assert!(e.to_string().contains("at most"), "{e}");
    }
}
