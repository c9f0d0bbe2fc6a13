//! The sweep's error-against-time plot, drawn directly into an RGB image: log-scaled axes with
//! decade grid lines and labels, one marker shape and colour per method, the Pareto front
//! joined, a legend. Text uses a built-in 3×5 pixel font (digits, lowercase letters and the few
//! symbols the labels need), drawn at twice its size, so the plot needs no font files.

use ihos_core::Picture;

/// One point of the plot.
pub struct Point {
    /// Seconds (x, log scale; must be positive).
    pub time: f64,
    /// The error (y, log scale; values below [`ERROR_FLOOR`] sit on it).
    pub error: f64,
    /// Index into the series (legend entries).
    pub series: usize,
    /// Whether the point is on the Pareto front.
    pub pareto: bool,
}

const WIDTH: u32 = 760;
const HEIGHT: u32 = 500;
const LEFT: i64 = 70;
const RIGHT: i64 = 20;
const TOP: i64 = 56;
const BOTTOM: i64 = 50;
/// The smallest error shown (a point with none sits here): the exact renderer's tolerance.
pub const ERROR_FLOOR: f64 = 1e-12;
const SCALE: i64 = 2;

/// The series' colours and marker shapes, in legend order.
const COLOURS: [[u8; 3]; 6] = [
    [31, 119, 180],
    [44, 160, 44],
    [214, 39, 40],
    [255, 127, 14],
    [148, 103, 189],
    [140, 86, 75],
];

/// The glyph of `c` as five rows of three pixels (bit 2 = left), or `None`.
fn glyph(c: char) -> Option<[u8; 5]> {
    let rows = |s: &str| {
        let mut out = [0u8; 5];
        for (r, row) in s.split(' ').enumerate() {
            out[r] = row
                .bytes()
                .fold(0, |acc, b| (acc << 1) | u8::from(b == b'#'));
        }
        out
    };
    let pattern = match c {
        '0' => "### #.# #.# #.# ###",
        '1' => ".#. ##. .#. .#. ###",
        '2' => "### ..# ### #.. ###",
        '3' => "### ..# ### ..# ###",
        '4' => "#.# #.# ### ..# ..#",
        '5' => "### #.. ### ..# ###",
        '6' => "### #.. ### #.# ###",
        '7' => "### ..# ..# ..# ..#",
        '8' => "### #.# ### #.# ###",
        '9' => "### #.# ### ..# ###",
        '.' => "... ... ... ... .#.",
        ',' => "... ... ... .#. #..",
        ':' => "... .#. ... .#. ...",
        '-' => "... ... ### ... ...",
        '+' => "... .#. ### .#. ...",
        '=' => "... ### ... ### ...",
        '%' => "#.. ..# .#. #.. ..#",
        '(' => ".#. #.. #.. #.. .#.",
        ')' => ".#. ..# ..# ..# .#.",
        '/' => "..# ..# .#. #.. #..",
        ' ' => "... ... ... ... ...",
        'a' => "... .## #.# #.# .##",
        'b' => "#.. ##. #.# #.# ##.",
        'c' => "... .## #.. #.. .##",
        'd' => "..# .## #.# #.# .##",
        'e' => ".#. #.# ### #.. .##",
        'f' => ".## #.. ### #.. #..",
        'g' => "... .## #.# .## ##.",
        'h' => "#.. ##. #.# #.# #.#",
        'i' => ".#. ... .#. .#. .#.",
        'j' => "..# ... ..# #.# .#.",
        'k' => "#.. #.# ##. #.# #.#",
        'l' => "##. .#. .#. .#. ###",
        'm' => "... ### ### #.# #.#",
        'n' => "... ##. #.# #.# #.#",
        'o' => "... .#. #.# #.# .#.",
        'p' => "... ##. #.# ##. #..",
        'q' => "... .## #.# .## ..#",
        'r' => "... #.# ##. #.. #..",
        's' => "... .## #.. ..# ##.",
        't' => ".#. ### .#. .#. .##",
        'u' => "... #.# #.# #.# .##",
        'v' => "... #.# #.# #.# .#.",
        'w' => "... #.# #.# ### ###",
        'x' => "... #.# .#. .#. #.#",
        'y' => "... #.# .## ..# ##.",
        'z' => "... ### .#. #.. ###",
        _ => return None,
    };
    Some(rows(pattern))
}

/// Draws `text` with its top-left corner at `(x, y)`; characters without a glyph (upper case
/// is drawn as lower case) are left blank.
fn text(img: &mut Picture, x: i64, y: i64, text: &str, colour: [u8; 3]) {
    for (i, c) in text.chars().enumerate() {
        let Some(rows) = glyph(c.to_ascii_lowercase()) else {
            continue;
        };
        let x0 = x + i as i64 * 4 * SCALE;
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) != 0 {
                    fill(
                        img,
                        x0 + col * SCALE,
                        y + r as i64 * SCALE,
                        SCALE,
                        SCALE,
                        colour,
                    );
                }
            }
        }
    }
}

/// The width in pixels of `s` drawn by [`text`].
fn text_width(s: &str) -> i64 {
    s.chars().count() as i64 * 4 * SCALE - SCALE
}

fn put(img: &mut Picture, x: i64, y: i64, colour: [u8; 3]) {
    if x >= 0 && y >= 0 && x < i64::from(img.width) && y < i64::from(img.height) {
        let [r, g, b] = colour;
        img.pixels[(y * i64::from(img.width) + x) as usize] = [r, g, b, 255];
    }
}

fn fill(img: &mut Picture, x: i64, y: i64, w: i64, h: i64, colour: [u8; 3]) {
    for yy in y..y + h {
        for xx in x..x + w {
            put(img, xx, yy, colour);
        }
    }
}

/// A line from `a` to `b`, `width` pixels thick (square pen).
fn line(img: &mut Picture, a: (f64, f64), b: (f64, f64), width: i64, colour: [u8; 3]) {
    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as i64).max(1);
    for s in 0..=steps {
        let t = s as f64 / steps as f64;
        let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        fill(
            img,
            x.round() as i64 - width / 2,
            y.round() as i64 - width / 2,
            width,
            width,
            colour,
        );
    }
}

/// A marker of `series`'s shape centred at `(x, y)`: square, disc, diamond, triangle, …
fn marker(img: &mut Picture, x: i64, y: i64, series: usize, hollow: bool) {
    let colour = COLOURS[series % COLOURS.len()];
    let r = 5i64;
    for dy in -r..=r {
        for dx in -r..=r {
            let inside = |r: i64| match series % 4 {
                0 => dx.abs() <= r && dy.abs() <= r,
                1 => dx * dx + dy * dy <= r * r,
                2 => dx.abs() + dy.abs() <= r,
                _ => dy <= r && dy >= -r && 2 * dx.abs() <= dy + r,
            };
            if inside(r) && !(hollow && inside(r - 2)) {
                put(img, x + dx, y + dy, colour);
            }
        }
    }
}

/// The decades `[lo, hi]` (powers of ten) that enclose `values`.
fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    let lo = lo.log10().floor() as i32;
    let hi = (hi.log10().ceil() as i32).max(lo + 1);
    (lo, hi)
}

/// `10^k` as a short label: `0.01`, `1`, `100`, `1e-5`.
fn decade_label(k: i32) -> String {
    match k {
        -2..=-1 => format!("{}", 10f64.powi(k)),
        0..=3 => format!("{}", 10i64.pow(k as u32)),
        _ => format!("1e{k}"),
    }
}

/// The plot of `points` (series named by `names`), titled `title`, with its axis labels.
pub fn draw(
    points: &[Point],
    names: &[String],
    title: &str,
    x_label: &str,
    y_label: &str,
) -> Picture {
    let mut img = Picture {
        width: WIDTH,
        height: HEIGHT,
        pixels: vec![[255; 4]; (WIDTH * HEIGHT) as usize],
    };
    let (x0, x1) = (LEFT, i64::from(WIDTH) - RIGHT);
    let (y0, y1) = (TOP, i64::from(HEIGHT) - BOTTOM);
    let error = |p: &Point| p.error.max(ERROR_FLOOR);
    let (tx0, tx1) = decades(points.iter().map(|p| p.time));
    let (ey0, ey1) = decades(points.iter().map(error));
    let px =
        |t: f64| x0 as f64 + (t.log10() - f64::from(tx0)) / f64::from(tx1 - tx0) * (x1 - x0) as f64;
    let py =
        |e: f64| y1 as f64 - (e.log10() - f64::from(ey0)) / f64::from(ey1 - ey0) * (y1 - y0) as f64;
    let grid = [225, 225, 225];
    let ink = [40, 40, 40];
    for k in tx0..=tx1 {
        let x = px(10f64.powi(k));
        line(&mut img, (x, y0 as f64), (x, y1 as f64), 1, grid);
        let label = decade_label(k);
        text(
            &mut img,
            x as i64 - text_width(&label) / 2,
            y1 + 8,
            &label,
            ink,
        );
    }
    for k in ey0..=ey1 {
        let y = py(10f64.powi(k));
        line(&mut img, (x0 as f64, y), (x1 as f64, y), 1, grid);
        let label = decade_label(k);
        text(
            &mut img,
            x0 - 8 - text_width(&label),
            y as i64 - 5,
            &label,
            ink,
        );
    }
    line(
        &mut img,
        (x0 as f64, y1 as f64),
        (x1 as f64, y1 as f64),
        2,
        ink,
    );
    line(
        &mut img,
        (x0 as f64, y0 as f64),
        (x0 as f64, y1 as f64),
        2,
        ink,
    );
    text(
        &mut img,
        (x0 + x1) / 2 - text_width(x_label) / 2,
        y1 + 30,
        x_label,
        ink,
    );
    text(&mut img, 8, y0 - 22, y_label, ink);
    text(
        &mut img,
        (x0 + x1) / 2 - text_width(title) / 2,
        8,
        title,
        ink,
    );
    // The Pareto front, in time order.
    let mut front: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.pareto)
        .map(|p| (px(p.time), py(error(p))))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in front.windows(2) {
        line(&mut img, w[0], w[1], 2, [90, 90, 90]);
    }
    for p in points {
        marker(
            &mut img,
            px(p.time) as i64,
            py(error(p)) as i64,
            p.series,
            !p.pareto,
        );
    }
    // The legend, top right: filled markers are on the front, hollow ones are not.
    let shown: Vec<(usize, &String)> = names
        .iter()
        .enumerate()
        .filter(|&(i, _)| points.iter().any(|p| p.series == i))
        .collect();
    let width = shown.iter().map(|(_, n)| text_width(n)).max().unwrap_or(0) + 30;
    let (lx, mut ly) = (x1 - width - 8, y0 + 8);
    let entries = shown.len() as i64;
    fill(
        &mut img,
        lx - 6,
        ly - 6,
        width + 12,
        22 * entries + 6,
        [248, 248, 248],
    );
    for &(i, name) in &shown {
        marker(&mut img, lx + 6, ly + 5, i, false);
        text(&mut img, lx + 20, ly, name, ink);
        ly += 22;
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_label_character_has_a_glyph() {
        for c in "0123456789.,:-+=%()/ abcdefghijklmnopqrstuvwxyz".chars() {
            assert!(glyph(c).is_some(), "{c:?}");
        }
        assert_eq!(decade_label(-2), "0.01");
        assert_eq!(decade_label(2), "100");
        assert_eq!(decade_label(-5), "1e-5");
    }

    #[test]
    fn markers_land_where_their_values_are() {
        let points = [
            Point {
                time: 0.01,
                error: 10.0,
                series: 0,
                pareto: true,
            },
            Point {
                time: 1.0,
                error: 0.0,
                series: 1,
                pareto: true,
            },
        ];
        let img = draw(&points, &["a".into(), "b".into()], "t", "x", "y");
        // The first point: x at the left axis (decade 1e-2), y at the top decade (10).
        let at = |x: i64, y: i64| {
            let [r, g, b, _] = img.pixels[(y * i64::from(WIDTH) + x) as usize];
            [r, g, b]
        };
        assert_eq!(at(LEFT, TOP), COLOURS[0]);
        // The second: the right end, on the floor (the bottom axis).
        assert_eq!(
            at(i64::from(WIDTH) - RIGHT, i64::from(HEIGHT) - BOTTOM - 3),
            COLOURS[1]
        );
    }
}
