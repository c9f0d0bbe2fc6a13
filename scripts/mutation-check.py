#!/usr/bin/env python3
"""The mutation check (docs/testing.md): each feature below is broken on purpose — one edit
to its source — and the tests named for it must then fail; the source is restored after each.
First every named test must pass on the code as it is; then each edit must compile (a test
that fails to build proves nothing) and make its tests fail. Prints a Markdown table
(feature, the edit's file, the test run, whether it failed: it must) and exits 1 where a
broken feature passed its tests or a step could not be taken. Needs a GPU adapter (lavapipe will do) for
the GPU rows; takes 10–20 minutes on 2 cores (each edit rebuilds its crate and the tests').

Usage: scripts/mutation-check.py [FEATURE...]   (default: every feature)
"""

import datetime
import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

# (feature, file, the text as it is, the text broken, the test command)
MUTATIONS = [
    ("thinning (CPU)", "crates/ihos-cpu/src/thinning.rs",
     "    let rule = Rule::of(&cell_samples);",
     "    let rule = Rule::of(&cell_samples);\n    if !cell_samples.is_empty() { return cell_samples; }",
     "cargo test -q -p ihos-cpu --lib thinning"),
    ("thinning (GPU)", "shaders/common/thinning.wgsl",
     "        t_counts[pair_index] = total;",
     "        t_counts[pair_index] = n;",
     "cargo test -q -p ihos-gpu --test it phase1_matches_the_cpu"),
    ("curved samples (GPU)", "shaders/common/geometry_curved.wgsl",
     "    return CellFrame(frame_point(j), j, inverse_rows(j));",
     "    return CellFrame(affine_apply(cell.to_world, p), cell.to_world, cell.to_local);",
     "cargo test -q -p ihos-gpu --test it curved::phase1"),
    ("curved thinning keys (GPU)", "shaders/common/phase1.wgsl",
     "            if CURVED_GEOMETRY {",
     "            if CURVED_GEOMETRY && p.x > 9.0 {",
     "cargo test -q -p ihos-gpu --test it curved::phase1"),
    ("curved refinement (GPU)", "shaders/common/geometry_curved.wgsl",
     "            step = solve_rows(a0, a1, vg.yzw, vec3<f32>(dot(n1, r), dot(n2, r), vg.x - iso));",
     "            step = 0.0 * solve_rows(a0, a1, vg.yzw, vec3<f32>(dot(n1, r), dot(n2, r), vg.x - iso));",
     "cargo test -q -p ihos-gpu --test it curved::curved_frames"),
    ("seed reach", "crates/ihos-core/src/policy.rs",
     "    SEED_REACH * (SEED_REACH_S_Q / s_q).powi(2).max(1.0)",
     "    f64::INFINITY + 0.0 * SEED_REACH * SEED_REACH_S_Q * s_q",
     "cargo test -q -p ihos-cpu --test it thinned_samples"),
    ("mending", "crates/ihos-cpu/src/phase2/mend.rs",
     "    let jobs = jobs(frame, &pass.rays);",
     "    let jobs = jobs(frame, &pass.rays);\n    if frame.width > 0 { return; }",
     "cargo test -q -p ihos-cpu --lib mend"),
    ("mending's choice of hit", "crates/ihos-core/src/mend.rs",
     "best.is_none_or(|(t, _)| h.t < t)",
     "best.is_none_or(|(t, _)| h.t > t)",
     "cargo test -q -p ihos-core --lib mend"),
    ("mending (GPU refinements)", "shaders/common/phase2.wgsl",
     "    mend_results[k] = out;",
     "    mend_results[k] = MendResult(out.normal, -1.0);",
     "cargo test -q -p ihos-gpu --test it the_gpu_mends"),
    ("mending (GPU results)", "crates/ihos-gpu/src/mend.rs",
     "            t: f64::from(r.t) * length,",
     "            t: f64::from(r.t) * length * 0.99,",
     "cargo test -q -p ihos-gpu --test it the_gpu_mends"),
    ("surfaces past the palette (GPU)", "shaders/common/view.wgsl",
     "    return min(s, arrayLength(&looks) - 1u);",
     "    return min(s % 6u, arrayLength(&looks) - 1u);",
     "cargo test -q -p ihos-gpu --test it surfaces_past"),
    ("viewer any number of surfaces", "crates/ihos-viewer/src/embed.rs",
     "    let on_device = plan.count(PassKind::Shading) == 0 || lights.len() <= MAX_LIGHTS;",
     "    let on_device = plan.count(PassKind::Shading) == 0\n        || (lights.len() <= MAX_LIGHTS && scene.surfaces.len() <= 6);",
     "cargo test -q -p ihos-viewer --lib"),
    ("colouring fields read once", "crates/ihos-scene/src/data.rs",
     "        if let Some((_, f)) = fields.iter().find(|(k, _)| *k == key) {",
     "        if let Some((_, f)) = fields.iter().find(|(k, _)| *k == key && key.0.field.is_empty()) {",
     "cargo test -q -p ihos-scene --test effects a_colouring"),
    ("quads trimmed to their cells (GPU)", "shaders/common/phase2.wgsl",
     "    out.ok = in.trim == 0u || inside_element(",
     "    out.ok = in.trim != 7u || inside_element(",
     "cargo test -q -p ihos-gpu --test it the_gpu_does_the_cpus_work"),
    ("fragments and refinements counted (GPU)", "crates/ihos-gpu/src/phase2.rs",
     "            .map(|&n| u64::from(n))\n            .sum()",
     "            .map(|&n| u64::from(n) / 2)\n            .sum()",
     "cargo test -q -p ihos-gpu --test it the_gpu_does_the_cpus_work"),
    ("the walk's rounds (GPU)", "shaders/common/visibility.wgsl",
     "            s.flags |= VIS_DONE;\n        } else if",
     "            s.flags |= 0u;\n        } else if",
     "cargo test -q -p ihos-gpu --test it the_gpu_does_the_cpus_work"),
    ("f32 noise bracketed (GPU)", "shaders/common/phase2.wgsl",
     "            wide = min(2.0 * abs(step), EXIT_MARGIN / len);\n            break;",
     "            out.ok = true;\n            return out;",
     "cargo test -q -p ihos-gpu --test it the_gpu_errs_no_more"),
    ("lights past eight shadowed (GPU)", "shaders/common/compose.wgsl",
     "    if s.layer < 0 {",
     "    if s.layer < 0 || k >= 8u {",
     "cargo test -q -p ihos-gpu --test it a_dozen_lights"),
    ("adaptive coverage", "crates/ihos-core/src/coverage.rs",
     "    params.coverage == Coverage::Fixed || data.monotone()[cell as usize]",
     "    params.coverage == Coverage::Fixed || data.monotone()[cell as usize] || cell < u32::MAX",
     "cargo test -q -p ihos-cpu --test it coverage"),
    ("FTLE quad sizing", "crates/ihos-core/src/prepared.rs",
     "        let scaled = |c: u32| params.ftle && uses_lattice(self, c, params);",
     "        let scaled = |c: u32| params.ftle && uses_lattice(self, c, params) && c == u32::MAX;",
     "cargo test -q -p ihos-cpu --test it ftle"),
    ("clip planes", "crates/ihos-core/src/clip.rs",
     "        self.margin(p) >= 0.0",
     "        self.margin(p) >= 0.0 || p[0].is_finite()",
     "cargo test -q -p ihos-cpu --test it clip"),
    ("certified verification", "crates/ihos-cpu/src/certified.rs",
     "    if !(inside && crosses) {",
     "    if !(inside && crosses) && t.is_nan() {",
     "cargo test -q -p ihos-cpu --test it certified"),
    ("metrics (holes)", "crates/ihos-core/src/metrics.rs",
     "        holes += usize::from(b && !a);",
     "        holes += usize::from(b && !a && a);",
     "cargo test -q -p ihos-core --lib metrics"),
    ("outline", "crates/ihos-scene/src/effects.rs",
     "                line(&mut marks, o.camera, o.size, e, o.ink, s);",
     "                let _ = e;",
     "cargo test -q -p ihos-scene --test effects the_outline"),
    ("colour bar", "crates/ihos-scene/src/effects.rs",
     "                colorbar(&mut marks, o.size, legend, o.ink);",
     "                let _ = legend;",
     "cargo test -q -p ihos-scene --test effects"),
    ("shadows", "crates/ihos-scene/src/render.rs",
     "            shadows[k] = Some(map);",
     "            let _ = map;",
     "cargo test -q -p ihos-scene --test effects shadows"),
    ("shadow placement", "crates/ihos-scene/src/effects.rs",
     "        let (ix, iy) = (px.floor() as i64, py.floor() as i64);",
     "        let (ix, iy) = (px.floor() as i64 + 6, py.floor() as i64);",
     "cargo test -q -p ihos-scene --test effects a_sphere_shadows"),
    ("outline placement", "crates/ihos-scene/src/effects.rs",
     "                let (px, py) = (x.floor() as i64 + dx - half, y.floor() as i64 + dy - half);",
     "                let (px, py) = (x.floor() as i64 + dx - half + 2, y.floor() as i64 + dy - half);",
     "cargo test -q -p ihos-scene --test effects the_outline_draws"),
    ("axes placement", "crates/ihos-scene/src/effects.rs",
     "        line(marks, o.camera, o.size, [lo, end], color, s + 1);",
     "        line(marks, o.camera, o.size, [hi, end], color, s + 1);",
     "cargo test -q -p ihos-scene --test effects the_axes_start"),
    ("colour bar direction", "crates/ihos-scene/src/effects.rs",
     "                .color((y1 - y) as f64 / (y1 - y0).max(1) as f64),",
     "                .color((y - y0) as f64 / (y1 - y0).max(1) as f64),",
     "cargo test -q -p ihos-scene --test effects the_colour_bar_shows"),
    ("error image", "crates/ihos-core/src/metrics.rs",
     "            (false, true) => [255, 40, 40, 255],",
     "            (false, true) => [40, 80, 255, 255],",
     "cargo test -q -p ihos-core --lib metrics"),
    ("exact renderer on cancelling cells", "crates/ihos-cpu/src/exact.rs",
     "const RESTRICTION_LIMIT: f64 = 1e-9;",
     "const RESTRICTION_LIMIT: f64 = f64::INFINITY;",
     "cargo test -q -p ihos-cpu --test it cancelling_monomials"),
    ("fuzz replay (probe CSV)", "crates/ihos/src/probe.rs",
     "            let f = fields\n                .get(i)\n",
     "            let f = Some(&fields[i])\n",
     "cargo test -q -p ihos-cli --test it fuzz_seeds"),
    ("GPU device loss", "crates/ihos-gpu/src/context.rs",
     "        if self.lost.get().is_none() {\n            let _ = self.device.poll(wgpu::PollType::Poll);\n        }",
     "        if self.lost.get().is_none() && self.info.name.is_empty() {\n            let _ = self.device.poll(wgpu::PollType::Poll);\n        }",
     "cargo test -q -p ihos-gpu --test it device_loss"),
    ("viewer fallback on device loss", "crates/ihos-viewer/src/app.rs",
     "            .and_then(|g| g.context.lost().map(str::to_owned))",
     "            .and_then(|g| g.context.lost().map(str::to_owned).filter(|_| false))",
     "cargo test -q -p ihos-cli --test it a_lost_device"),
    ("lights on the device (GPU)", "shaders/common/phase2.wgsl",
     "        if any(light.xyz != vec3<f32>(0.0)) {",
     "        if any(light.xyz != vec3<f32>(0.0)) && false {",
     "cargo test -q -p ihos-gpu --test it embedded"),
    ("cell edges on the device (GPU)", "shaders/common/compose.wgsl",
     "    if compose.continuity >= 0.0 && (across",
     "    if compose.continuity < -1.0 && (across",
     "cargo test -q -p ihos-gpu --test it embedded"),
    ("overlay marks on the device (GPU)", "shaders/common/compose.wgsl",
     "    if ids.z != 0u && !(m.least <= textureLoad(frame_normal_t, m.pixel, 0).w) {",
     "    if ids.z != 0u && !(m.least <= 3.4e38) {",
     "cargo test -q -p ihos-gpu --test it embedded"),
    ("shadows on the device (GPU)", "shaders/common/compose.wgsl",
     "            seen += u32(d == 0.0 || t <= d + bias);",
     "            seen += 1u;",
     "cargo test -q -p ihos-gpu --test it shadows_on_the_device"),
    ("translucency on the device (GPU)", "shaders/common/compose.wgsl",
     "    accumulated[i] = vec4<f32>(acc.rgb + (1.0 - acc.a) * a * c, acc.a + (1.0 - acc.a) * a);",
     "    accumulated[i] = vec4<f32>(acc.rgb + (1.0 - acc.a) * c, acc.a + (1.0 - acc.a) * a);",
     "cargo test -q -p ihos-gpu --test it translucent_layers"),
    ("colour by a field on the device (GPU)", "shaders/common/view.wgsl",
     "    return view.colormaps[map][i].xyz * (1.0 - w) + view.colormaps[map][i + 1u].xyz * w;",
     "    return view.colormaps[map][i].xyz;",
     "cargo test -q -p ihos-gpu --test it colour_by_a_field"),
    ("colour by a field, composed (GPU)", "shaders/common/compose.wgsl",
     "    return lit(base_color(ids.y), n, ray.dir, blocked);",
     "    return lit(view.palette[ids.y & 0xffu].xyz, n, ray.dir, blocked);",
     "cargo test -q -p ihos-gpu --test it colour_by_a_field"),
    ("colour by a field, peeled (GPU)", "crates/ihos-gpu/src/phase2.rs",
     "        colored: field.is_some(),\n    };\n    for layer",
     "        colored: false,\n    };\n    for layer",
     "cargo test -q -p ihos-gpu --test it translucent_layers"),
    ("colouring field evaluator (GPU)", "shaders/common/color_field.wgsl",
     "                i_max = n - j - k;",
     "                i_max = n - j;",
     "cargo test -q -p ihos-gpu --lib eval"),
    ("viewer colour by fields on the device", "crates/ihos-viewer/src/embed.rs",
     "            Some((f, by.colormap))",
     "            Some((f, Colormap::default()))",
     "cargo test -q -p ihos-cli --test it on_the_gpu_colour_by"),
    ("phase 1's count without a read-back (GPU)", "crates/ihos-core/src/session.rs",
     "        if current.stats.is_none() {\n            self.backend\n                .request_phase1_stats",
     "        if current.stats.is_none() && false {\n            self.backend\n                .request_phase1_stats",
     "cargo test -q -p ihos-gpu --test it render_with_counts"),
    ("viewer series colour field per step", "crates/ihos-viewer/src/worker.rs",
     "                r.scene.data = series.steps[self.step].spec.clone();",
     "                r.scene.data = series.steps[0].spec.clone();",
     "cargo test -q -p ihos-cli --test it a_series_colours"),
    ("viewer fallback on out of memory", "crates/ihos-viewer/src/app.rs",
     "                } if failure.exceeds_device => self.exceeded = Some(failure.message),",
     "                } if failure.exceeds_device && false => self.exceeded = Some(failure.message),",
     "cargo test -q -p ihos-cli --test it a_device_out_of_memory"),
    ("memory bound (zlib)", "crates/ihos-mesh/src/vtu/data.rs",
     "            .take(want as u64 + 1)",
     "            .take(u64::MAX)",
     "cargo test -q -p ihos-mesh --test malformed"),
]


def main() -> int:
    wanted = set(sys.argv[1:])
    env = dict(os.environ, IHOS_REQUIRE_GPU="1", CARGO_INCREMENTAL="0")
    chosen = [m for m in MUTATIONS if not wanted or m[0] in wanted]
    for test in dict.fromkeys(m[4] for m in chosen):
        if subprocess.run(test.split(), cwd=ROOT, env=env, capture_output=True).returncode != 0:
            print(f"`{test}` fails on the code as it is: fix it first", file=sys.stderr)
            return 1
    print(f"{datetime.date.today()}, {os.cpu_count()} cores\n")
    print("| feature | broken in | tests run | they fail |")
    print("|---|---|---|---|")
    status = 0
    for feature, file, before, after, test in chosen:
        path = ROOT / file
        text = path.read_text()
        if text.count(before) != 1:
            print(f"| {feature} | `{file}` | — | the text to break is not there once: update this script |")
            status = 1
            continue
        try:
            path.write_text(text.replace(before, after))
            built = subprocess.run(test.split() + ["--no-run"], cwd=ROOT, env=env, capture_output=True)
            run = built if built.returncode != 0 else subprocess.run(
                test.split(), cwd=ROOT, env=env, capture_output=True
            )
        finally:
            path.write_text(text)
        if built.returncode != 0:
            print(f"| {feature} | `{file}` | — | the edit does not compile: update this script |")
            status = 1
            continue
        fails = run.returncode != 0
        if not fails:
            status = 1
        # The tests that failed, as the harness names them.
        failed = re.findall(r"^---- (\S+) stdout ----", run.stdout.decode(errors="replace"), re.M)
        verdict = "yes: " + ", ".join(f"`{t}`" for t in failed) if fails else "**no: the tests passed**"
        shown = test.removeprefix("cargo test -q ")
        print(f"| {feature} | `{file}` | `{shown}` | {verdict} |", flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
