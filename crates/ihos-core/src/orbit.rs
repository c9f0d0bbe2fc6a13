//! [`Orbit`]: a camera as a point orbiting a target — azimuth about the camera's up
//! direction, elevation above the plane normal to it, distance — moved by the viewer's mouse
//! and scripts (`orbit`, `zoom`) or the Python package's `Camera.orbit`, and turned into a
//! [`Camera`] per frame.

use crate::vec3::{cross, dot, normalize, sub};
use crate::{Camera, Projection};

/// Elevations stop this far (degrees) short of the poles, where the view direction would be
/// parallel to the up direction and the camera degenerate.
pub const POLE_MARGIN_DEG: f64 = 1.0;

/// An orbiting camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// The point looked at.
    pub target: [f64; 3],
    /// Distance from the target to the eye.
    pub distance: f64,
    /// Degrees about the up direction, from the frame's first horizontal axis.
    pub azimuth: f64,
    /// Degrees above the horizontal plane (within the pole margin of ±90°).
    pub elevation: f64,
    /// Unit up direction.
    up: [f64; 3],
    /// Unit horizontal axes: azimuth 0° and 90°.
    east: [f64; 3],
    north: [f64; 3],
    /// The projection (an orthographic height scales with zoom).
    pub projection: Projection,
}

impl Orbit {
    /// The orbit that reproduces `camera` (which must be valid: eye ≠ target, up not along the
    /// view direction).
    pub fn new(camera: &Camera) -> Self {
        let up = normalize(camera.up);
        // A horizontal axis: the view direction's horizontal part, or any perpendicular.
        let offset = sub(camera.eye, camera.target);
        let distance = dot(offset, offset).sqrt();
        let east = perpendicular(up);
        let north = cross(up, east);
        let (x, y, z) = (dot(offset, east), dot(offset, north), dot(offset, up));
        let limit = 90.0 - POLE_MARGIN_DEG;
        Self {
            target: camera.target,
            distance,
            azimuth: y.atan2(x).to_degrees(),
            elevation: (z / distance).asin().to_degrees().clamp(-limit, limit),
            up,
            east,
            north,
            projection: camera.projection,
        }
    }

    /// The camera of this orbit.
    pub fn camera(&self) -> Camera {
        let (a, e) = (self.azimuth.to_radians(), self.elevation.to_radians());
        let dir = [0, 1, 2].map(|k| {
            e.cos() * (a.cos() * self.east[k] + a.sin() * self.north[k]) + e.sin() * self.up[k]
        });
        Camera {
            eye: [0, 1, 2].map(|k| self.target[k] + self.distance * dir[k]),
            target: self.target,
            up: self.up,
            projection: self.projection,
        }
    }

    /// Turns the eye `degrees_x` about the up direction and `degrees_y` up (towards the pole
    /// above), stopping short of the poles.
    pub fn rotate(&mut self, degrees_x: f64, degrees_y: f64) {
        let limit = 90.0 - POLE_MARGIN_DEG;
        self.azimuth = (self.azimuth + degrees_x).rem_euclid(360.0);
        self.elevation = (self.elevation + degrees_y).clamp(-limit, limit);
    }

    /// Moves `factor` times closer (a perspective eye's distance, an orthographic view's
    /// height divided by it); `factor` > 1 zooms in. Non-positive or non-finite factors are
    /// ignored.
    pub fn zoom(&mut self, factor: f64) {
        if !(factor > 0.0 && factor.is_finite()) {
            return;
        }
        match &mut self.projection {
            Projection::Perspective { .. } => self.distance /= factor,
            Projection::Orthographic { height } => *height /= factor,
        }
    }

    /// Moves the target (and the eye with it) by `right` and `up` fractions of the visible
    /// height at the target, in the screen's right and up directions.
    pub fn pan(&mut self, right: f64, up: f64) {
        let camera = self.camera();
        let (_, r, u) = camera.basis();
        let height = match self.projection {
            Projection::Perspective { fov_y } => {
                2.0 * self.distance * (0.5 * fov_y.to_radians()).tan()
            }
            Projection::Orthographic { height } => height,
        };
        for k in 0..3 {
            self.target[k] += height * (right * r[k] + up * u[k]);
        }
    }
}

/// A unit vector perpendicular to the unit vector `v`.
fn perpendicular(v: [f64; 3]) -> [f64; 3] {
    // Cross with the axis least aligned with v.
    let axis = if v[0].abs() <= v[1].abs() && v[0].abs() <= v[2].abs() {
        [1.0, 0.0, 0.0]
    } else if v[1].abs() <= v[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    normalize(cross(v, axis))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
    }

    fn framing() -> Camera {
        Camera::framing([[-1.0, -2.0, 0.0], [3.0, 1.0, 0.5]])
    }

    #[test]
    fn an_orbit_reproduces_its_camera() {
        let c = framing();
        let o = Orbit::new(&c);
        let back = o.camera();
        assert!(close(back.eye, c.eye, 1e-12), "{back:?} vs {c:?}");
        assert_eq!(back.target, c.target);
        // A tilted up direction too.
        let tilted = Camera {
            up: [0.3, 1.0, 0.2],
            ..c
        };
        let back = Orbit::new(&tilted).camera();
        assert!(close(back.eye, tilted.eye, 1e-12));
        assert_eq!(back.basis().2.map(|x| (x * 1e9).round()), {
            tilted.basis().2.map(|x| (x * 1e9).round())
        });
    }

    #[test]
    fn rotating_keeps_the_distance_and_a_full_turn_returns() {
        let c = framing();
        let mut o = Orbit::new(&c);
        let r0 = o.distance;
        o.rotate(37.0, 10.0);
        let moved = o.camera();
        let d = sub(moved.eye, moved.target);
        assert!((dot(d, d).sqrt() - r0).abs() < 1e-12);
        assert!(!close(moved.eye, c.eye, 1e-3));
        o.rotate(360.0 - 37.0, -10.0);
        assert!(close(o.camera().eye, c.eye, 1e-9));
        // The eye's height above the target follows the elevation.
        let mut o = Orbit::new(&c);
        o.rotate(0.0, 500.0);
        assert_eq!(o.elevation, 90.0 - POLE_MARGIN_DEG);
        assert!(o.camera().validate().is_ok());
    }

    #[test]
    fn zoom_and_pan_move_as_named() {
        let c = framing();
        let mut o = Orbit::new(&c);
        let r0 = o.distance;
        o.zoom(2.0);
        assert!((o.distance - r0 / 2.0).abs() < 1e-12);
        o.zoom(0.0);
        o.zoom(f64::NAN);
        assert!((o.distance - r0 / 2.0).abs() < 1e-12);
        // Panning right by a whole visible height moves the target along the screen's right.
        let before = o.camera();
        let (f, r, _) = before.basis();
        o.pan(0.5, 0.0);
        let after = o.camera();
        let moved = sub(after.target, before.target);
        assert!(dot(moved, f).abs() < 1e-12);
        assert!(dot(moved, r) > 0.0);
        assert!(close(
            sub(after.eye, after.target),
            sub(before.eye, before.target),
            1e-12
        ));
        let mut ortho = Orbit::new(&Camera {
            projection: Projection::Orthographic { height: 4.0 },
            ..c
        });
        ortho.zoom(4.0);
        assert_eq!(ortho.projection, Projection::Orthographic { height: 1.0 });
    }
}
