//! flatcut: cut scanned surfaces into quasi-developable segments (Surface
//! Segmentation based on Concave Region and Flattenability, CAD&A 2022) and
//! flatten each segment into a true-scale 2D pattern.
pub mod config;
pub mod cut;
pub mod daemon;
pub mod error;
pub mod evaluate;
pub mod export;
pub mod features;
pub mod flatten;
pub mod fsutil;
pub mod geometry;
pub mod load;
pub mod mesh;
pub mod nest;
pub mod params;
pub mod pipeline;
pub mod refine;
pub mod report;
pub mod surface;
pub mod surgery;
pub mod testing;
pub mod topology;
