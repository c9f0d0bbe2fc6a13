//! `ihos render`.

use std::path::PathBuf;
use std::time::Instant;

use ihos_render::bvh::Bvh;
use ihos_render::{Camera, exact};

use crate::input::Input;

/// Arguments of `ihos render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    input: Input,
    /// Isovalues, one coloured surface each (default: the middle of the field's range).
    #[arg(long, allow_negative_numbers = true)]
    iso: Vec<f64>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "512x512")]
    size: String,
    /// The PNG to write.
    #[arg(long, short, default_value = "ihos.png")]
    out: PathBuf,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--size {s}: expected WIDTHxHEIGHT, e.g. 512x512");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("--size {s}: each side must be 1..=16384"));
    }
    Ok((w, h))
}

/// Loads, culls, renders, writes the PNG and prints one summary line.
pub fn run(args: RenderArgs) -> Result<(), String> {
    let (width, height) = parse_size(&args.size)?;
    let input = args.input.or_builtin("dg-flow");
    let t = Instant::now();
    let ds = input.load()?;
    let load = t.elapsed();
    let isos = if args.iso.is_empty() {
        vec![0.5 * (ds.field_range[0] + ds.field_range[1])]
    } else {
        args.iso
    };
    if isos.len() > 254 {
        return Err("at most 254 isovalues".into());
    }
    let t = Instant::now();
    let tree = ds.range_tree();
    let mut active: Vec<u32> = Vec::new();
    for &iso in &isos {
        tree.stab(iso, |c| active.push(c as u32));
    }
    active.sort_unstable();
    active.dedup();
    let bvh = Bvh::over(&ds.cells, active.clone());
    let cull = t.elapsed();
    let camera = Camera::framing(ds.bounds());
    let t = Instant::now();
    let frame = exact::render(&ds, &bvh, &isos, &camera, width, height);
    let render = t.elapsed();
    frame.write_png(&args.out)?;
    let isos_text: Vec<String> = isos.iter().map(|v| format!("{v}")).collect();
    println!(
        "{}: {} cells, {} active at iso {}, method exact, {width}x{height}, {} pixels hit, load {load:.1?}, culling {cull:.1?}, render {render:.2?} (cpu, {} threads) -> {}",
        ds.source,
        ds.cells.len(),
        active.len(),
        isos_text.join(","),
        frame.hits(),
        rayon::current_num_threads(),
        args.out.display()
    );
    Ok(())
}
