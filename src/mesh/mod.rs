//! Triangle meshes for the scene preview: the built-in shapes
//! ([`geometry`]) and the user's own from glTF 2.0 and OBJ ([`io`]). No GPU
//! and no UI, so the fuzz targets reach the readers.

pub mod geometry;
pub mod io;

pub use geometry::{Mesh, Shape, Vertex};
