//! Scenes for ihos: a TOML scene file ([`Scene`]), the render plan derived from it ([`Plan`]:
//! the passes this scene needs and nothing else, each with the key that asked for it), and
//! the effects ([`effects`]), run through any backend's [`ihos_core::RenderSession`]
//! ([`render::run`]).
//!
//! The backends render the isosurfaces (with the scene's clip planes, which every method
//! applies per hit: `ihos_core::ClipPlanes`) into a [`ihos_core::Frame`], whose per-pixel
//! depth, normal, cell and surface are a G-buffer; the effects work on it, so they are the
//! same for the CPU and GPU backends and the exact and certified methods. A scene without
//! effects runs phases 1 and 2 only: what `ihos render` does.
//!
//! # The scene file
//! ```toml
//! [data]            # file = "x.vtu" (.pvtu, .pvd, or .mesh with gf = "x.gf"), or builtin = "dg-flow"
//! file = "run.vtu"  # relative to the scene file
//! field = "Density" # optional: the point-data array (a built-in's field: dg-flow has density, pressure)
//! component = 0     # optional, for a vector field: an index or "magnitude"
//! allow_non_affine = false
//! [image]
//! size = [1024, 1024]          # default 512x512
//! background = [1.0, 1.0, 1.0] # RGB in [0, 1]; default ihos's dark grey
//! [camera]          # any of: eye, target, up, and fov (degrees) or ortho (visible height)
//! eye = [8.0, 6.0, -10.0]      # omitted keys: the default framing
//! target = [0.0, 0.0, 0.0]
//! up = [0.0, 1.0, 0.0]
//! fov = 40.0
//! [[surface]]       # one per isovalue; none: one at the middle of the field's range
//! iso = 1.02
//! color = [0.85, 0.55, 0.3]    # default: the palette's colour of its index
//! opacity = 1.0                # below 1: translucent (not drawn yet: an error)
//! color_by = "Pressure"        # instead of color: colour by another field (MFEM: a .gf file)
//! component = "magnitude"      # with color_by, for a vector field
//! colormap = "viridis"         # viridis (default), cividis, coolwarm
//! range = [0.9, 1.1]           # the values at the map's ends; default the field's range
//! [[clip]]          # keep the side the normal points to; up to six
//! point = [0.0, 0.0, 0.0]
//! normal = [1.0, 0.0, 0.0]
//! [[light]]         # default: one headlight of intensity 1
//! direction = [-1.0, -2.0, 1.0] # the direction the light travels; or headlight = true
//! intensity = 1.0
//! [effects]
//! outline = false    # the domain's bounding box
//! axes = false       # an axis triad at the box's lowest corner
//! shadows = false    # shadows cast by the surfaces from the directional lights
//! cell_edges = false # element boundaries on the surfaces
//! colorbar = true    # the legend, when a surface is coloured by a field
//! [method]           # name = ihos | exact | certified; backend = auto | cpu | gpu; and the
//! name = "ihos"      # parameters of `ihos render`: preset, ns, ni, nn1, eps1, nn2, eps2, sq,
//! sq = 1.5           # coverage (adaptive | fixed), ftle, depth (quad | exact)
//! ```
//! Unknown keys are errors; every error is one line naming the file, the line and the key.
#![deny(missing_docs)]

pub mod colormap;
pub mod data;
pub mod effects;
pub mod file;
pub mod font;
pub mod plan;
pub mod render;

pub use colormap::Colormap;
pub use file::{ColorBy, DataSpec, Effects, Light, Scene, Surface};
pub use plan::{Method, PassKind, Plan, Ran};
