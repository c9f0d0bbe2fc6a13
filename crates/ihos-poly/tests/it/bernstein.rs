//! Bernstein enclosures over `[-1,1]³`.

use ihos_poly::{Family, Poly, all_family_degrees};
use ihos_testkit::poly::{Rng, random_poly, test_polys};

#[test]
fn enclosure_contains_sampled_values_for_every_family_and_degree() {
    let mut rng = Rng::new(0xB3);
    for (family, n) in all_family_degrees() {
        let poly = random_poly(&mut rng, family, n);
        let [lo, hi] = poly.bernstein_box().range();
        assert!(lo <= hi);
        let (mut smin, mut smax) = (f64::INFINITY, f64::NEG_INFINITY);
        for _ in 0..10_000 {
            let v = poly.value(rng.point(1.0));
            assert!(lo <= v && v <= hi, "{family}{n}: {v} outside [{lo}, {hi}]");
            smin = smin.min(v);
            smax = smax.max(v);
        }
        // Not vacuous: the enclosure is within a modest factor of the sampled spread.
        assert!(
            hi - lo <= 50.0 * (smax - smin),
            "{family}{n}: [{lo},{hi}] vs [{smin},{smax}]"
        );
    }
}

#[test]
fn de_casteljau_on_the_bernstein_form_reproduces_the_polynomial() {
    let mut rng = Rng::new(0xDC);
    for (family, n) in all_family_degrees() {
        for poly in test_polys(&mut rng, family, n) {
            let bern = poly.bernstein_box();
            let scale: f64 = poly.coeffs().iter().map(|c| c.abs()).sum();
            for _ in 0..20 {
                let p = rng.point(1.0);
                let diff = (bern.value(p) - poly.value(p)).abs();
                assert!(diff <= 1e-12 * scale, "{family}{n} at {p:?}: {diff:e}");
            }
        }
    }
}

/// `Π_a (x_a + s_a)^e_a · scale + shift` with `s_a ≥ 1`: monotone in each variable on the box,
/// so the extrema lie at two opposite corners.
fn corner_extremal(family: Family, n: u32, shifts: [f64; 3], exps: [u32; 3], scale: f64) -> Poly {
    let binom = |m: u32, k: u32| (0..k).fold(1.0, |a, i| a * f64::from(m - i) / f64::from(i + 1));
    Poly::from_fn(family, n, |[i, j, k]| {
        let term = |e: u32, p: u32, s: f64| {
            if p > e {
                0.0
            } else {
                binom(e, p) * s.powi((e - p) as i32)
            }
        };
        let c =
            term(exps[0], i, shifts[0]) * term(exps[1], j, shifts[1]) * term(exps[2], k, shifts[2]);
        c * scale + if [i, j, k] == [0, 0, 0] { 0.25 } else { 0.0 }
    })
    .unwrap()
}

#[test]
fn enclosure_is_exact_when_extrema_lie_at_corners() {
    for (family, n) in all_family_degrees() {
        // Exponents that fit the family, as high as possible.
        let exps = match family {
            Family::P => [n - n / 2, n / 2, 0],
            Family::Q => [n, n, n],
            Family::W => [n - n / 2, n / 2, n],
        };
        for (shifts, scale) in [([1.0, 1.5, 2.0], 1.0), ([1.0, 1.0, 1.0], -3.0)] {
            let poly = corner_extremal(family, n, shifts, exps, scale);
            let corners = [-1.0f64, 1.0];
            let values: Vec<f64> = corners
                .iter()
                .flat_map(|&x| {
                    corners
                        .iter()
                        .flat_map(move |&y| corners.map(|z| [x, y, z]))
                })
                .map(|p| poly.value(p))
                .collect();
            let min = values.iter().copied().fold(f64::INFINITY, f64::min);
            let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let bern = poly.bernstein_box();
            let [lo, hi] = bern.range();
            let tol = 4.0 * bern.margin() + 1e-14 * (max - min).abs();
            assert!(
                (lo - min).abs() <= tol && (hi - max).abs() <= tol,
                "{family}{n}: enclosure [{lo}, {hi}] vs corner range [{min}, {max}]"
            );
        }
    }
}

/// A uniform-ish point of the family's reference element (rejection from the box).
fn element_point(rng: &mut Rng, family: Family) -> [f64; 3] {
    loop {
        let [x, y, z] = rng.point(1.0);
        let inside = match family {
            Family::Q => true,
            Family::P => x + y + z <= -1.0,
            Family::W => x + y <= 0.0,
        };
        if inside {
            return [x, y, z];
        }
    }
}

#[test]
fn element_range_contains_sampled_values_on_tets_and_prisms() {
    let mut rng = Rng::new(0xE1);
    for (family, n) in all_family_degrees() {
        let poly = random_poly(&mut rng, family, n);
        let [lo, hi] = ihos_poly::element_range(&poly);
        for _ in 0..10_000 {
            let v = poly.value(element_point(&mut rng, family));
            assert!(lo <= v && v <= hi, "{family}{n}: {v} outside [{lo}, {hi}]");
        }
    }
}

#[test]
fn element_range_is_exact_for_linear_fields_and_tighter_than_the_box() {
    let mut rng = Rng::new(0xE2);
    for family in [Family::P, Family::W] {
        let mut ratio_sum = 0.0;
        for n in 1..=10 {
            let g = [
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
            ];
            let linear = Poly::from_fn(family, n, |e| match e {
                [0, 0, 0] => 0.5,
                [1, 0, 0] => g[0],
                [0, 1, 0] => g[1],
                [0, 0, 1] => g[2],
                _ => 0.0,
            })
            .unwrap();
            let vertices: &[[f64; 3]] = match family {
                Family::P => &[
                    [-1.0, -1.0, -1.0],
                    [1.0, -1.0, -1.0],
                    [-1.0, 1.0, -1.0],
                    [-1.0, -1.0, 1.0],
                ],
                _ => &[
                    [-1.0, -1.0, -1.0],
                    [1.0, -1.0, -1.0],
                    [-1.0, 1.0, -1.0],
                    [-1.0, -1.0, 1.0],
                    [1.0, -1.0, 1.0],
                    [-1.0, 1.0, 1.0],
                ],
            };
            let vals: Vec<f64> = vertices.iter().map(|&v| linear.value(v)).collect();
            let (min, max) = vals
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let [lo, hi] = ihos_poly::element_range(&linear);
            assert!(
                (lo - min).abs() < 1e-12 && (hi - max).abs() < 1e-12,
                "{family}{n}: [{lo},{hi}] vs [{min},{max}]"
            );
            let poly = random_poly(&mut rng, family, n);
            let [a, b] = ihos_poly::element_range(&poly);
            let [c, d] = poly.bernstein_box().range();
            ratio_sum += (b - a) / (d - c);
        }
        let mean = ratio_sum / 10.0;
        println!("{family}: element enclosure / box enclosure width, mean over degrees: {mean:.2}");
        assert!(
            mean < 1.0,
            "{family}: element enclosure not tighter than the box ({mean})"
        );
    }
}

/// The point `p` of `[-1,1]³` in the coordinates of the half of the box along `axis` that holds
/// it (`0` low, `1` high), mapped back to `[-1,1]³`.
fn into_half(p: [f64; 3], axis: usize) -> (usize, [f64; 3]) {
    let mut q = p;
    let half = usize::from(p[axis] > 0.0);
    q[axis] = if half == 0 {
        2.0 * p[axis] + 1.0
    } else {
        2.0 * p[axis] - 1.0
    };
    (half, q)
}

#[test]
fn split_halves_reproduce_the_polynomial_and_enclose_it() {
    let mut rng = Rng::new(0x5B);
    for (family, n) in all_family_degrees() {
        let poly = random_poly(&mut rng, family, n);
        let bern = poly.bernstein_box();
        let scale: f64 = poly.coeffs().iter().map(|c| c.abs()).sum();
        for axis in 0..3 {
            let halves = bern.split(axis);
            for _ in 0..50 {
                let p = rng.point(1.0);
                let (h, q) = into_half(p, axis);
                let v = poly.value(p);
                let diff = (halves[h].value(q) - v).abs();
                assert!(diff <= 1e-12 * scale, "{family}{n} axis {axis}: {diff:e}");
                let [lo, hi] = halves[h].range();
                assert!(lo <= v && v <= hi, "{family}{n}: {v} outside [{lo}, {hi}]");
            }
            // A half's enclosure is never wider than the whole box's.
            for half in &halves {
                let ([lo, hi], [blo, bhi]) = (half.range(), bern.range());
                assert!(lo >= blo - 1e-12 * scale && hi <= bhi + 1e-12 * scale);
            }
        }
    }
}

#[test]
fn monotone_axis_and_sign_changes_read_the_derivative() {
    // x³ + 2y + 3 is monotone in y only (x³'s derivative vanishes at 0: its Bernstein
    // differences there are zero, which proves nothing); along x no sign changes.
    let cubic_x = Poly::from_fn(Family::Q, 3, |e| match e {
        [3, 0, 0] => 1.0,
        [0, 1, 0] => 2.0,
        [0, 0, 0] => 3.0,
        _ => 0.0,
    })
    .unwrap();
    let b = cubic_x.bernstein_box();
    assert_eq!(b.monotone_axis(), Some(1));
    // T₄(x) = 8x⁴ − 8x² + 1 has three critical points in (−1, 1), 0 and ±1/√2; its
    // derivative's Bernstein coefficients change sign three times.
    let t4 = Poly::from_fn(Family::Q, 4, |e| match e {
        [4, 0, 0] => 8.0,
        [2, 0, 0] => -8.0,
        [0, 0, 0] => 1.0,
        _ => 0.0,
    })
    .unwrap();
    let b = t4.bernstein_box();
    assert_eq!(b.monotone_axis(), None);
    assert_eq!(b.sign_changes(0), 3);
    assert_eq!((b.sign_changes(1), b.sign_changes(2)), (0, 0));
    // Split at x = 0: the half [−1, 0] still holds −1/√2 inside, and its quarter [−½, 0] has
    // the derivative vanish at its end x = 0 (a zero coefficient proves nothing): neither is
    // proven monotone. [−1, −½] holds −1/√2; of its halves, [−1, −¾] is monotone and
    // [−¾, −½] (holding −0.707) is not.
    let [low, _] = b.split(0);
    assert_eq!(low.monotone_axis(), None);
    let [ll, lh] = low.split(0);
    assert_eq!((ll.monotone_axis(), lh.monotone_axis()), (None, None));
    let [a, c] = ll.split(0);
    assert_eq!((a.monotone_axis(), c.monotone_axis()), (Some(0), None));
    let [lo, hi] = b.range();
    assert!(b.may_take(1.0) && b.may_take(-1.0) && !b.may_take(hi + 0.5) && !b.may_take(lo - 0.5));
}

#[test]
fn slope_bounds_hold_and_exclusion_never_drops_a_root() {
    let mut rng = Rng::new(0x51);
    let (mut excluded, mut tried) = (0usize, 0usize);
    for (family, n) in all_family_degrees() {
        for poly in test_polys(&mut rng, family, n) {
            let bound = poly.bernstein_box().slope_bound();
            for _ in 0..200 {
                let p = rng.point(1.0);
                // The gradient at a point is within the bound on every axis.
                let (_, g) = poly.value_grad(p);
                for (a, (g, s)) in g.iter().zip(bound.slope).enumerate() {
                    assert!(g.abs() <= s, "{family}{n}: ∂{a} {g} > {s}");
                }
                // A short segment around p, inside the box, and an isovalue near f(p).
                let d = rng.point(1.0);
                let half = 0.2 * rng.unit();
                let inside = |t: f64| (0..3).all(|a| (p[a] + t * d[a]).abs() <= 1.0);
                if !inside(half) || !inside(-half) {
                    continue;
                }
                let v = poly.value(p);
                let iso = v
                    + (rng.unit() - 0.5)
                        * 4.0
                        * half
                        * (bound.slope[0] + bound.slope[1] + bound.slope[2]);
                tried += 1;
                if !bound.excludes(v - iso, d, half, 0.0) {
                    continue;
                }
                excluded += 1;
                for k in 0..=100 {
                    let t = -half + 2.0 * half * f64::from(k) / 100.0;
                    let w = poly.value([0, 1, 2].map(|a| p[a] + t * d[a]));
                    assert!(
                        (w - iso) * (v - iso) > 0.0,
                        "{family}{n}: the isovalue {iso} is taken at t = {t} of an excluded segment"
                    );
                }
            }
        }
    }
    // Not vacuous: a good share of the segments are excluded.
    assert!(excluded * 10 > tried, "{excluded} of {tried} excluded");
}

#[test]
fn a_combination_of_bernstein_forms_is_the_form_of_the_combination() {
    let mut rng = Rng::new(0xC0);
    for (family, n) in all_family_degrees() {
        let polys: Vec<Poly> = (0..3).map(|_| random_poly(&mut rng, family, n)).collect();
        let (w, k) = ([0.7, -1.3, 0.25], -0.4);
        let combined = Poly::new(
            family,
            n,
            (0..polys[0].coeffs().len())
                .map(|i| {
                    let c: f64 = (0..3).map(|a| w[a] * polys[a].coeffs()[i]).sum();
                    // The constant term is the monomial 1, index 0.
                    if i == 0 { c + k } else { c }
                })
                .collect(),
        )
        .unwrap();
        let boxes: Vec<_> = polys.iter().map(Poly::bernstein_box).collect();
        let refs: Vec<_> = boxes.iter().collect();
        let got = ihos_poly::BernsteinBox::combine(&refs, &w, k);
        let want = combined.bernstein_box();
        let scale: f64 = combined.coeffs().iter().map(|c| c.abs()).sum();
        for (a, b) in got.coeffs().iter().zip(want.coeffs()) {
            assert!((a - b).abs() <= 1e-13 * scale, "{family}{n}: {a} vs {b}");
        }
        // Its range encloses the combination's values.
        let [lo, hi] = got.range();
        for _ in 0..200 {
            let v = combined.value(rng.point(1.0));
            assert!(lo <= v && v <= hi, "{family}{n}: {v} outside [{lo}, {hi}]");
        }
    }
}
