//! The integration tests of ihos-mesh, one module per area, built as one test binary (one link
//! instead of one per file).

mod arrays;
mod builtin;
mod curved;
mod fit;
mod gmsh;
mod pyfr;
mod readers;
mod shared_files;
