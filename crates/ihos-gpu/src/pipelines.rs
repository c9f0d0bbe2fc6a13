//! The pipeline cache: one shader module per (family, degree, basis) the data uses (and per
//! geometry order of its curved cells, whose modules hold their map's evaluators), one
//! pipeline per (module, entry point, targets), created on first use and kept for the renderer's
//! life; and the pass modules (`ihos_family::wgsl::PASS_MODULES`: thinning, phase 2's draw
//! order), one pipeline each for all. `IHOS_SHADER_DUMP=DIR` writes the
//! WGSL of every pipeline created into `DIR`.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::PathBuf;

use ihos_family::wgsl::PassModule;
use ihos_poly::{Basis, Family};

use crate::layout::Layouts;
use crate::{GpuContext, GpuError, module_source};

/// The colour and depth formats a phase-2 pipeline draws into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Targets {
    /// The headless frame: colour (`Rgba8Unorm`), normal and distance (`Rgba32Float`), cell,
    /// surface and pipeline ids (`Rgba32Uint`), depth (`Depth32Float`).
    Frame,
    /// A caller's colour target and depth buffer (embedded rendering).
    Color {
        /// The colour target's format.
        color: wgpu::TextureFormat,
        /// The depth buffer's format.
        depth: wgpu::TextureFormat,
    },
}

/// What a pipeline runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Phase 1: `phase1_project`.
    Phase1,
    /// Phase 2: `phase2_vertex` with one of the fragment entry points.
    Phase2 {
        /// Whether the fragment writes the refined depth (`exact`) or keeps the quad's.
        exact_depth: bool,
        /// Whether the clip-plane tests are compiled in (the `CLIPPED` override constant):
        /// only for renders with clip planes.
        clipped: bool,
        /// Whether the hits of surfaces coloured by a field evaluate it (the `COLORED`
        /// override constant, `color_field.wgsl`): only for frames colouring by one.
        colored: bool,
        /// Whether the fragments refined are counted (the `COUNTED` override constant): only
        /// for the headless frame, whose work is reported.
        counted: bool,
        /// Where it draws.
        targets: Targets,
    },
    /// The mending's refinements of a headless frame (`phase2_mend`, a compute pass).
    Mend {
        /// Whether the clip-plane tests are compiled in.
        clipped: bool,
    },
    /// Phase 2's visibility, pass 1 (`visibility.wgsl`): the nearest fragment's quad depth and
    /// half-diagonal per pixel (an `Rg32Float` target and the frame's depth format).
    Front {
        /// Whether the clip-plane tests are compiled in.
        clipped: bool,
        /// Whether the fragments are counted (`p2_fragments`).
        counted: bool,
    },
    /// Phase 2's visibility, a round's choice of the fragment each pixel refines next
    /// (`visibility_choose`: an `R32Uint` target, the frame's depth format, group 2 the choice's).
    Choose {
        /// Whether the clip-plane tests are compiled in.
        clipped: bool,
    },
    /// Phase 2's visibility, the refinements of a round or of the last pass into the frame's
    /// targets (`visibility_refine_quad`, `_exact`; group 2 the refinements').
    Walk {
        /// Whether the fragment writes the refined depth.
        exact_depth: bool,
        /// Whether the clip-plane tests are compiled in.
        clipped: bool,
        /// Whether a colouring field is evaluated.
        colored: bool,
        /// Whether the fragments refined are counted.
        counted: bool,
    },
    /// One layer of depth peeling (translucency): `phase2_vertex` with
    /// `phase2_fragment_peel`, headless targets, exact depth, group 2 bound.
    Peel {
        /// Whether the clip-plane tests are compiled in.
        clipped: bool,
        /// Whether a colouring field is evaluated.
        colored: bool,
        /// Whether the fragments refined are counted.
        counted: bool,
    },
}

/// A pipeline's identity in the cache.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    /// The polynomial family of the cells it draws.
    pub family: Family,
    /// Their degree.
    pub degree: u32,
    /// The basis of their coefficients (the module's evaluators).
    pub basis: Basis,
    /// The geometry order of curved cells (a module with their map's evaluators), `None`
    /// for affine cells.
    pub geometry: Option<u32>,
    /// What it runs.
    pub stage: Stage,
}

impl PipelineKey {
    /// The key of its module.
    fn module(&self) -> ModuleKey {
        (self.family, self.degree, self.basis, self.geometry)
    }

    /// Its module's name: the evaluators' (`q3`, `q3c`), `-geom2` for curved cells of
    /// geometry order 2.
    pub fn module_name(&self) -> String {
        let field = self.basis.module_name(self.family, self.degree);
        match self.geometry {
            None => field,
            Some(g) => format!("{field}-geom{g}"),
        }
    }

    /// The compute or fragment entry point's name in the module.
    pub fn entry_point(&self) -> &'static str {
        match self.stage {
            Stage::Phase1 => "phase1_project",
            Stage::Phase2 {
                exact_depth,
                targets,
                ..
            } => match (exact_depth, targets) {
                (false, Targets::Frame) => "phase2_fragment_quad",
                (true, Targets::Frame) => "phase2_fragment_exact",
                (false, Targets::Color { .. }) => "phase2_fragment_quad_color",
                (true, Targets::Color { .. }) => "phase2_fragment_exact_color",
            },
            Stage::Peel { .. } => "phase2_fragment_peel",
            Stage::Mend { .. } => "phase2_mend",
            Stage::Front { .. } => "visibility_front",
            Stage::Choose { .. } => "visibility_choose",
            Stage::Walk {
                exact_depth: false, ..
            } => "visibility_refine_quad",
            Stage::Walk {
                exact_depth: true, ..
            } => "visibility_refine_exact",
        }
    }
}

/// A cached pipeline.
#[derive(Clone)]
pub(crate) enum Pipeline {
    Compute(wgpu::ComputePipeline),
    Render(wgpu::RenderPipeline),
}

/// A module's identity: the field's family, degree and basis, and the geometry order of
/// curved cells (`None`: affine).
type ModuleKey = (Family, u32, Basis, Option<u32>);

/// Shader modules and pipelines, created on demand.
pub(crate) struct PipelineCache {
    modules: HashMap<ModuleKey, wgpu::ShaderModule>,
    pipelines: HashMap<PipelineKey, Pipeline>,
    /// The pass modules' pipelines (one each for every family and degree: phase 2's draw
    /// order, thinning), by name, once used.
    passes: HashMap<&'static str, wgpu::ComputePipeline>,
    /// The composition's pipelines (`compose.wgsl`), by what they draw and the caller's colour
    /// and depth formats.
    compose: HashMap<(Composition, wgpu::TextureFormat, wgpu::TextureFormat), wgpu::RenderPipeline>,
    /// Creation order, for reports and tests.
    created: Vec<PipelineKey>,
    /// Time spent creating modules and pipelines.
    time: std::time::Duration,
    dump: Option<PathBuf>,
}

/// What a composition pipeline (`compose.wgsl`) draws into a caller's targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Composition {
    /// The frame's hits, with the cell edges: a triangle over the viewport, each hit at its
    /// refined depth, depth tested against the caller's scene.
    Frame,
    /// The overlay marks, one point each, in order, where the frame's surfaces do not hide
    /// them (over the caller's own scene).
    Marks,
    /// Translucency: one peeled layer put behind the layers so far (a pass of the frame's
    /// depth alone, writing storage).
    Accumulate,
    /// Translucency: the layers composed over the caller's colour, blended.
    Layers,
}

/// The formats of the headless frame's colour targets, in location order.
pub(crate) const FRAME_FORMATS: [wgpu::TextureFormat; 3] = [
    wgpu::TextureFormat::Rgba8Unorm,
    wgpu::TextureFormat::Rgba32Float,
    wgpu::TextureFormat::Rgba32Uint,
];

/// The headless frame's depth format (also that of the visibility passes' own depth buffer).
pub(crate) const FRAME_DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The format of the visibility's front target: the nearest fragment's quad depth and
/// half-diagonal (`visibility.wgsl`'s `vis_front`).
pub(crate) const VIS_FRONT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;

/// The format of the visibility's choice target: the chosen fragment's id (`vis_chosen`).
pub(crate) const VIS_CHOSEN: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

impl PipelineCache {
    pub fn new() -> Self {
        Self {
            modules: HashMap::new(),
            pipelines: HashMap::new(),
            passes: HashMap::new(),
            compose: HashMap::new(),
            created: Vec::new(),
            time: std::time::Duration::ZERO,
            dump: std::env::var_os("IHOS_SHADER_DUMP").map(PathBuf::from),
        }
    }

    /// The pipelines created so far, in creation order.
    pub fn created(&self) -> &[PipelineKey] {
        &self.created
    }

    /// Time spent creating modules and pipelines so far.
    pub fn time(&self) -> std::time::Duration {
        self.time
    }

    /// Pipelines created so far, the pass modules' included.
    pub fn count(&self) -> usize {
        self.created.len() + self.passes.len() + self.compose.len()
    }

    /// The composition's pipeline drawing `what` for a caller's `color` and `depth` formats,
    /// created on first use.
    pub fn compose(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        what: Composition,
        color: wgpu::TextureFormat,
        depth: wgpu::TextureFormat,
    ) -> Result<wgpu::RenderPipeline, GpuError> {
        if let Some(p) = self.compose.get(&(what, color, depth)) {
            return Ok(p.clone());
        }
        let m = ihos_family::wgsl::COMPOSE;
        let always = wgpu::DepthStencilState {
            format: depth,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: Default::default(),
            bias: Default::default(),
        };
        let triangle = wgpu::PrimitiveTopology::TriangleList;
        let (layout, vertex, fragment, topology, depth_stencil) = match what {
            Composition::Frame => (
                &layouts.compose_pipeline,
                "compose_vertex",
                m.entry,
                triangle,
                nearest_kept(depth),
            ),
            Composition::Marks => (
                &layouts.compose_pipeline,
                "marks_vertex",
                "marks_fragment",
                wgpu::PrimitiveTopology::PointList,
                always,
            ),
            Composition::Accumulate => (
                &layouts.layered_pipeline,
                "compose_vertex",
                "accumulate_fragment",
                triangle,
                always,
            ),
            Composition::Layers => (
                &layouts.layered_pipeline,
                "compose_vertex",
                "layers_fragment",
                triangle,
                nearest_kept(depth),
            ),
        };
        // The layers' sum over the caller's colour: rgb + (1 − a)·dst, the caller's alpha kept.
        let over = wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::Zero,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        };
        let target = [Some(wgpu::ColorTargetState {
            format: color,
            blend: (what == Composition::Layers).then_some(over),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let targets: &[Option<wgpu::ColorTargetState>] = if what == Composition::Accumulate {
            &[]
        } else {
            &target
        };
        let pipeline = self.built_from_pass(ctx, m, |module| {
            ctx.device
                .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(m.name),
                    layout: Some(layout),
                    vertex: wgpu::VertexState {
                        module,
                        entry_point: Some(vertex),
                        compilation_options: Default::default(),
                        buffers: &[],
                    },
                    primitive: wgpu::PrimitiveState {
                        topology,
                        ..Default::default()
                    },
                    depth_stencil: Some(depth_stencil),
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some(fragment),
                        compilation_options: Default::default(),
                        targets,
                    }),
                    multiview_mask: None,
                    cache: None,
                })
        })?;
        self.compose.insert((what, color, depth), pipeline.clone());
        Ok(pipeline)
    }

    /// The pipeline of pass module `m`, created on first use.
    pub fn pass(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        m: PassModule,
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        if let Some(p) = self.passes.get(m.name) {
            return Ok(p.clone());
        }
        let pipeline = self.built_from_pass(ctx, m, |module| {
            ctx.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(m.name),
                    layout: Some(layouts.pass_layout(m)),
                    module,
                    entry_point: Some(m.entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
        })?;
        self.passes.insert(m.name, pipeline.clone());
        Ok(pipeline)
    }

    /// What `make` builds from pass module `m`'s shader module (its text dumped with
    /// `IHOS_SHADER_DUMP`), its time counted.
    fn built_from_pass<T>(
        &mut self,
        ctx: &GpuContext,
        m: PassModule,
        make: impl FnOnce(&wgpu::ShaderModule) -> T,
    ) -> Result<T, GpuError> {
        let t = std::time::Instant::now();
        let source = crate::shader_source::pass_source(m);
        self.dump(&format!("{}.wgsl", m.name), &source)?;
        let made = ctx.checked(&format!("pipeline {}", m.name), || {
            let module = ctx
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(m.name),
                    source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(&source)),
                });
            make(&module)
        })?;
        self.time += t.elapsed();
        Ok(made)
    }

    /// With `IHOS_SHADER_DUMP=DIR`, writes `source` to `DIR/file`.
    fn dump(&self, file: &str, source: &str) -> Result<(), GpuError> {
        let Some(dir) = &self.dump else {
            return Ok(());
        };
        let path = dir.join(file);
        std::fs::create_dir_all(dir)
            .and_then(|()| std::fs::write(&path, source))
            .map_err(|e| GpuError::ShaderDump {
                path: path.display().to_string(),
                message: e.to_string(),
            })
    }

    /// The pipeline of `key`, created (with its module) on first use.
    pub fn get(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        key: PipelineKey,
    ) -> Result<&Pipeline, GpuError> {
        if !self.pipelines.contains_key(&key) {
            let t = std::time::Instant::now();
            let pipeline = self.create(ctx, layouts, key)?;
            self.time += t.elapsed();
            self.pipelines.insert(key, pipeline);
            self.created.push(key);
        }
        Ok(&self.pipelines[&key])
    }

    fn create(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        key: PipelineKey,
    ) -> Result<Pipeline, GpuError> {
        let PipelineKey {
            family,
            degree,
            basis,
            geometry,
            ..
        } = key;
        // The module's text is composed only where it is used: for a module not made yet, or
        // for the dump (several pipelines share one module).
        let made = self.modules.contains_key(&key.module());
        let source = if made && self.dump.is_none() {
            String::new()
        } else {
            module_source(family, degree, basis, geometry).ok_or(match geometry {
                Some(order) if (1..=10).contains(&degree) => GpuError::NoGeometry { family, order },
                _ => GpuError::NoModule { family, degree },
            })?
        };
        let name = key.module_name();
        let (clipped, colored, counted) = match key.stage {
            Stage::Phase2 {
                clipped,
                colored,
                counted,
                ..
            }
            | Stage::Peel {
                clipped,
                colored,
                counted,
            }
            | Stage::Walk {
                clipped,
                colored,
                counted,
                ..
            } => (clipped, colored, counted),
            Stage::Mend { clipped } | Stage::Choose { clipped } => (clipped, false, false),
            Stage::Front { clipped, counted } => (clipped, false, counted),
            Stage::Phase1 => (false, false, false),
        };
        let variant = format!(
            "{}{}{}",
            if clipped { "-clipped" } else { "" },
            if colored { "-colored" } else { "" },
            if counted { "-counted" } else { "" }
        );
        self.dump(
            &format!("{name}-{}{variant}.wgsl", key.entry_point()),
            &source,
        )?;
        let module = match self.modules.entry(key.module()) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(ctx.checked(&format!("module {name}.wgsl"), || {
                    ctx.device
                        .create_shader_module(wgpu::ShaderModuleDescriptor {
                            label: Some(&name),
                            source: wgpu::ShaderSource::Wgsl(Cow::Borrowed(&source)),
                        })
                })?)
            }
        };
        let module = &*module;
        let what = format!("pipeline {name}/{}{variant}", key.entry_point());
        // Phase 2's clip tests and field colouring are pipeline-overridable: off, the
        // compiler drops them.
        let constants = [
            ("CLIPPED", if clipped { 1.0 } else { 0.0 }),
            ("COLORED", if colored { 1.0 } else { 0.0 }),
            ("COUNTED", if counted { 1.0 } else { 0.0 }),
        ];
        let phase2_options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        let label = what.as_str();
        match key.stage {
            Stage::Phase1 | Stage::Mend { .. } => {
                let (layout, options) = match key.stage {
                    Stage::Phase1 => (&layouts.compute, Default::default()),
                    _ => (&layouts.mend_pipeline, phase2_options.clone()),
                };
                ctx.checked(label, || {
                    ctx.device
                        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                            label: Some(label),
                            layout: Some(layout),
                            module,
                            entry_point: Some(key.entry_point()),
                            compilation_options: options,
                            cache: None,
                        })
                })
                .map(Pipeline::Compute)
            }
            Stage::Phase2 { .. }
            | Stage::Peel { .. }
            | Stage::Front { .. }
            | Stage::Choose { .. }
            | Stage::Walk { .. } => {
                let (colors, depth): (Vec<_>, _) = match key.stage {
                    Stage::Phase2 {
                        targets: Targets::Color { color, depth },
                        ..
                    } => (vec![color], depth),
                    Stage::Front { .. } => (vec![VIS_FRONT], FRAME_DEPTH),
                    Stage::Choose { .. } => (vec![VIS_CHOSEN], FRAME_DEPTH),
                    _ => (FRAME_FORMATS.to_vec(), FRAME_DEPTH),
                };
                let layout = match key.stage {
                    Stage::Peel { .. } => &layouts.render_peel,
                    Stage::Choose { .. } => &layouts.render_choose,
                    Stage::Walk { .. } => &layouts.render_refine,
                    _ => &layouts.render,
                };
                let colors: Vec<Option<wgpu::ColorTargetState>> = colors
                    .into_iter()
                    .map(|format| Some(format.into()))
                    .collect();
                ctx.checked(label, || {
                    ctx.device
                        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                            label: Some(label),
                            layout: Some(layout),
                            vertex: wgpu::VertexState {
                                module,
                                entry_point: Some("phase2_vertex"),
                                compilation_options: phase2_options.clone(),
                                buffers: &[],
                            },
                            primitive: wgpu::PrimitiveState {
                                topology: wgpu::PrimitiveTopology::TriangleStrip,
                                ..Default::default()
                            },
                            depth_stencil: Some(nearest_kept(depth)),
                            multisample: Default::default(),
                            fragment: Some(wgpu::FragmentState {
                                module,
                                entry_point: Some(key.entry_point()),
                                compilation_options: phase2_options.clone(),
                                targets: &colors,
                            }),
                            multiview_mask: None,
                            cache: None,
                        })
                })
                .map(Pipeline::Render)
            }
        }
    }
}

/// The depth test of phase 2 and of the composition: the nearest fragment kept, its depth
/// written.
fn nearest_kept(format: wgpu::TextureFormat) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: Default::default(),
        bias: Default::default(),
    }
}
