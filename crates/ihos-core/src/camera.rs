//! Cameras and primary rays.

use ihos_mesh::vec3::{cross, dot, normalize, sub};

/// How the camera projects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Perspective with this vertical field of view, in degrees.
    Perspective {
        /// Vertical field of view in degrees.
        fov_y: f64,
    },
    /// Orthographic with this visible height in world units.
    Orthographic {
        /// Visible height.
        height: f64,
    },
}

/// A look-at camera.
///
/// Rays are generated per pixel centre (`ray`); `project` is its inverse. The GPU backend
/// builds the same rays in its fragment stage from the same basis (`basis`) and pixel
/// convention.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The eye position.
    pub eye: [f64; 3],
    /// The point looked at.
    pub target: [f64; 3],
    /// The up direction (need not be orthogonal to the view direction).
    pub up: [f64; 3],
    /// The projection.
    pub projection: Projection,
}

/// A ray `origin + t·dir`, `dir` of unit length, so `t` is a distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// The origin.
    pub origin: [f64; 3],
    /// The unit direction.
    pub dir: [f64; 3],
}

impl Camera {
    /// A perspective camera (30° field of view) that frames the box `[lo, hi]`, looking at its
    /// centre from a raised three-quarter view.
    pub fn framing([lo, hi]: [[f64; 3]; 2]) -> Self {
        let center = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
        let radius = 0.5 * (0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>().sqrt();
        let fov_y: f64 = 30.0;
        let distance = 1.05 * radius / (0.5 * fov_y.to_radians()).sin();
        let dir = normalize([1.0, -1.3, 0.9]);
        Self {
            eye: [0, 1, 2].map(|a| center[a] + distance * dir[a]),
            target: center,
            up: [0.0, 0.0, 1.0],
            projection: Projection::Perspective { fov_y },
        }
    }

    /// The camera's orthonormal frame: forward, right, up. Call [`Camera::validate`] first for
    /// a camera from user input: a degenerate one gives NaN here.
    #[inline]
    pub fn basis(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let forward = normalize(sub(self.target, self.eye));
        let right = normalize(cross(forward, self.up));
        (forward, right, cross(right, forward))
    }

    /// The continuous pixel coordinates `(x, y)` (pixel centres at `i + 0.5`) where the world
    /// point `p` appears in a `width × height` image, or `None` when it is behind the eye.
    #[inline]
    pub fn project(&self, p: [f64; 3], width: u32, height: u32) -> Option<[f64; 2]> {
        self.pixel_rays(width, height).project(p)
    }

    /// The ray through the centre of pixel `(x, y)` of a `width × height` image (`y` down).
    #[inline]
    pub fn ray(&self, x: u32, y: u32, width: u32, height: u32) -> Ray {
        self.pixel_rays(width, height).ray(x, y)
    }

    /// The ray through the continuous pixel position `at` (pixel centres at `i + 0.5`) of an
    /// image of `size` pixels (`y` down). The GPU's fragment stage computes the same from its
    /// position builtin, relative to its viewport.
    #[inline]
    pub fn ray_through(&self, at: [f64; 2], size: [f64; 2]) -> Ray {
        PixelRays::new(self, size).through(at)
    }

    /// The rays of a `width × height` image, the camera's frame computed once for all of them
    /// (what [`Camera::ray`] computes for one).
    pub fn pixel_rays(&self, width: u32, height: u32) -> PixelRays {
        PixelRays::new(self, [f64::from(width), f64::from(height)])
    }

    /// Checks that the camera defines a view: finite vectors, the eye apart from the target,
    /// `up` not parallel to the view direction, and a field of view in `(0°, 180°)` or a
    /// positive orthographic height.
    ///
    /// # Errors
    /// The [`CameraError`] naming what is wrong.
    pub fn validate(&self) -> Result<(), CameraError> {
        let all = [self.eye, self.target, self.up];
        if all.iter().flatten().any(|x| !x.is_finite()) {
            return Err(CameraError::NotFinite);
        }
        let f = sub(self.target, self.eye);
        let c = cross(normalize(f), self.up);
        let sin = dot(c, c).sqrt();
        if dot(f, f) == 0.0 || sin.is_nan() || sin < 1e-12 {
            return Err(CameraError::Degenerate);
        }
        match self.projection {
            Projection::Perspective { fov_y } if !(fov_y > 0.0 && fov_y < 180.0) => {
                Err(CameraError::FieldOfView(fov_y))
            }
            Projection::Orthographic { height } if !(height > 0.0 && height.is_finite()) => {
                Err(CameraError::Height(height))
            }
            _ => Ok(()),
        }
    }
}

/// Why a camera cannot render ([`Camera::validate`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A coordinate of the eye, target or up is not finite.
    #[error("camera: eye, target and up must be finite")]
    NotFinite,
    /// The eye is the target, or up lies along the view.
    #[error("camera: the eye must differ from the target, and up must not be parallel to the view")]
    Degenerate,
    /// A field of view outside `(0°, 180°)`.
    #[error("camera: field of view {0}°: expected degrees in (0, 180)")]
    FieldOfView(f64),
    /// An orthographic height that is not positive.
    #[error("camera: orthographic height {0}: expected a positive height")]
    Height(f64),
}

/// The primary rays of one image size: [`Camera::ray`], [`Camera::ray_through`] and
/// [`Camera::project`] with the camera's frame and the projection's scale computed once, bit
/// for bit the same rays and pixel positions.
#[derive(Clone, Copy, Debug)]
pub struct PixelRays {
    eye: [f64; 3],
    basis: ([f64; 3], [f64; 3], [f64; 3]),
    size: [f64; 2],
    aspect: f64,
    projection: Projection,
    /// `tan(fov_y / 2)` of a perspective camera, half the height of an orthographic one.
    scale: f64,
}

impl PixelRays {
    /// The rays of `camera` in an image of `size` pixels.
    fn new(camera: &Camera, size: [f64; 2]) -> Self {
        let scale = match camera.projection {
            Projection::Perspective { fov_y } => (0.5 * fov_y.to_radians()).tan(),
            Projection::Orthographic { height } => 0.5 * height,
        };
        Self {
            eye: camera.eye,
            basis: camera.basis(),
            size,
            aspect: size[0] / size[1],
            projection: camera.projection,
            scale,
        }
    }

    /// The continuous pixel coordinates `(x, y)` where the world point `p` appears (the
    /// inverse of [`PixelRays::through`]), or `None` when it is behind the eye.
    #[inline]
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 2]> {
        let (forward, right, up) = self.basis;
        let v = sub(p, self.eye);
        let (u, w) = match self.projection {
            Projection::Perspective { .. } => {
                let z = dot(v, forward);
                if z <= 1e-9 {
                    return None;
                }
                let s = self.scale * z;
                (dot(v, right) / s, dot(v, up) / s)
            }
            Projection::Orthographic { .. } => {
                (dot(v, right) / self.scale, dot(v, up) / self.scale)
            }
        };
        Some([
            (u / self.aspect + 1.0) * 0.5 * self.size[0],
            (1.0 - w) * 0.5 * self.size[1],
        ])
    }

    /// The origin every ray starts from, where they share one (a perspective camera's eye);
    /// `None` for an orthographic camera, whose rays start across the image plane.
    pub fn shared_origin(&self) -> Option<[f64; 3]> {
        match self.projection {
            Projection::Perspective { .. } => Some(self.eye),
            Projection::Orthographic { .. } => None,
        }
    }

    /// The ray through the centre of pixel `(x, y)`.
    #[inline]
    pub fn ray(&self, x: u32, y: u32) -> Ray {
        self.through([f64::from(x) + 0.5, f64::from(y) + 0.5])
    }

    /// The ray through the continuous pixel position `at` (pixel centres at `i + 0.5`).
    #[inline]
    pub fn through(&self, at: [f64; 2]) -> Ray {
        let (forward, right, up) = self.basis;
        // The point in [-1, 1] (u right, v up).
        let u = (2.0 * at[0] / self.size[0] - 1.0) * self.aspect;
        let v = 1.0 - 2.0 * at[1] / self.size[1];
        let s = self.scale;
        match self.projection {
            Projection::Perspective { .. } => {
                let d = [0, 1, 2].map(|a| forward[a] + s * (u * right[a] + v * up[a]));
                Ray {
                    origin: self.eye,
                    dir: normalize(d),
                }
            }
            Projection::Orthographic { .. } => Ray {
                origin: [0, 1, 2].map(|a| self.eye[a] + s * (u * right[a] + v * up[a])),
                dir: forward,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_mesh::vec3::add_scaled;

    fn cameras() -> Vec<Camera> {
        let framing = Camera::framing([[-1.0, 0.0, 2.0], [3.0, 1.0, 2.5]]);
        vec![
            framing,
            Camera {
                projection: Projection::Orthographic { height: 1.7 },
                ..framing
            },
            // Up not orthogonal to the view, a narrow and a wide field of view.
            Camera {
                eye: [0.3, -4.0, 1.0],
                target: [0.0, 0.5, -0.2],
                up: [0.2, 0.3, 1.0],
                projection: Projection::Perspective { fov_y: 0.5 },
            },
            Camera {
                eye: [0.3, -4.0, 1.0],
                target: [0.0, 0.5, -0.2],
                up: [0.2, 0.3, 1.0],
                projection: Projection::Perspective { fov_y: 150.0 },
            },
        ]
    }

    #[test]
    fn project_inverts_the_rays_at_every_pixel_and_distance() {
        let (w, h) = (37, 23);
        for camera in cameras() {
            camera.validate().unwrap();
            let (forward, right, up) = camera.basis();
            assert!(
                (dot(forward, right).abs() + dot(right, up).abs() + dot(up, forward).abs()) < 1e-15
            );
            for y in 0..h {
                for x in 0..w {
                    let ray = camera.ray(x, y, w, h);
                    assert!((dot(ray.dir, ray.dir) - 1.0).abs() < 1e-15);
                    for t in [0.1, 1.0, 7.5] {
                        let [px, py] = camera
                            .project(add_scaled(ray.origin, t, ray.dir), w, h)
                            .unwrap();
                        let want = [f64::from(x) + 0.5, f64::from(y) + 0.5];
                        assert!(
                            (px - want[0]).abs() < 1e-9 && (py - want[1]).abs() < 1e-9,
                            "{camera:?}: pixel ({x}, {y}) at t = {t} projects to ({px}, {py})"
                        );
                    }
                }
            }
            // y grows downwards, x rightwards.
            let p = camera
                .project(add_scaled(camera.target, 0.01, up), w, h)
                .unwrap();
            let q = camera
                .project(add_scaled(camera.target, 0.01, right), w, h)
                .unwrap();
            let c = camera.project(camera.target, w, h).unwrap();
            assert!(p[1] < c[1] && q[0] > c[0]);
            assert!(
                (c[0] - f64::from(w) / 2.0).abs() < 1e-9
                    && (c[1] - f64::from(h) / 2.0).abs() < 1e-9
            );
        }
    }

    #[test]
    fn a_point_behind_the_eye_does_not_project_and_framing_sees_the_whole_box() {
        let [lo, hi] = [[-1.0, 0.0, 2.0], [3.0, 1.0, 2.5]];
        let camera = Camera::framing([lo, hi]);
        let behind = add_scaled(camera.eye, -1.0, camera.basis().0);
        assert_eq!(camera.project(behind, 64, 64), None);
        for (w, h) in [(64, 64), (100, 40), (40, 100)] {
            for k in 0..8 {
                let corner = [0, 1, 2].map(|a| if k >> a & 1 == 1 { hi[a] } else { lo[a] });
                let [x, y] = camera.project(corner, w, h).unwrap();
                // The vertical field of view holds the bounding sphere; a narrow image crops
                // the sides.
                assert!((0.0..=f64::from(h)).contains(&y), "{corner:?} at y = {y}");
                if w >= h {
                    assert!((0.0..=f64::from(w)).contains(&x), "{corner:?} at x = {x}");
                }
            }
        }
    }

    #[test]
    fn degenerate_cameras_are_refused_with_their_reason() {
        let good = Camera::framing([[0.0; 3], [1.0; 3]]);
        let cases = [
            (
                Camera {
                    eye: [f64::NAN, 0.0, 0.0],
                    ..good
                },
                CameraError::NotFinite,
            ),
            (
                Camera {
                    eye: good.target,
                    ..good
                },
                CameraError::Degenerate,
            ),
            (
                Camera {
                    up: sub(good.target, good.eye),
                    ..good
                },
                CameraError::Degenerate,
            ),
            (
                Camera {
                    projection: Projection::Perspective { fov_y: 180.0 },
                    ..good
                },
                CameraError::FieldOfView(180.0),
            ),
            (
                Camera {
                    projection: Projection::Orthographic { height: 0.0 },
                    ..good
                },
                CameraError::Height(0.0),
            ),
        ];
        for (camera, error) in cases {
            assert_eq!(camera.validate(), Err(error));
        }
    }
}
