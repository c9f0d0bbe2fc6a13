//! Scenes for ihos: a TOML scene file ([`Scene`]), the render plan derived from it ([`Plan`]:
//! the passes this scene needs and nothing else, each with the key that asked for it), and
//! the effects ([`effects`]), run through any backend's [`ihos_core::RenderSession`]
//! ([`render::render_plan`]).
//!
//! The backends render the isosurfaces (with the scene's clip planes, which every method
//! applies per hit: `ihos_core::ClipPlanes`) into a [`ihos_core::Frame`], whose per-pixel
//! depth, normal, cell and surface are a G-buffer; the effects work on it, so they are the
//! same for the CPU and GPU backends and the exact and certified methods. A scene without
//! effects runs phases 1 and 2 only: what `ihos render` does.
//!
//! # The scene file
//! TOML, read by [`Scene::read`] or [`Scene::parse`]. Unknown keys are errors; every error is
//! one line naming the file, the line and the key. Every table and key, with an example, is
//! written once, in the user guide (`docs/guide.md`, "Scene files"); a unit test of [`mod@file`]
//! parses every example there with [`Scene::parse`], so the guide cannot drift from the parser.
#![deny(missing_docs)]

pub mod colormap;
pub mod data;
pub mod effects;
mod error;
pub mod file;
pub mod font;
pub mod plan;
pub mod render;
pub mod series;

pub use colormap::Colormap;
pub use error::SceneError;
pub use file::{ColorBy, DataSpec, Effects, Light, Scene, Surface};
pub use plan::{PassKind, Plan, Ran};
