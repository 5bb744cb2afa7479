//! The `gcfseg` command line: reads a mesh file (or makes the built-in default mesh),
//! segments it through the core crate's API (`gcfseg::fiedler_segment`,
//! `gcfseg::refine_segment`) and writes what a person can open: a coloured PLY, the labels,
//! a picture of the segments, the Fiedler profile plot and a JSON summary.
//!
//! Modules: [`io`] (mesh formats), [`demo`] (the default mesh), [`render`] (the picture),
//! [`plot`] (the profile), [`palette`], [`app`] (the commands), [`batch`] (`gcfseg batch`: a
//! folder of meshes).

pub mod app;
pub mod batch;
pub mod demo;
pub mod io;
pub mod palette;
pub mod plot;
pub mod render;
