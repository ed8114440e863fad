//! Everything a job needs besides its input: each stage's parameter struct
//! (defined in its stage), gathered into [`JobParams`]. It sits below the
//! stages that take the whole set (`refine`, `report`, `pipeline`) and above
//! the stages that own their part, so the imports point one way.
use serde::Serialize;

use crate::cut::CutParams;
use crate::features::FeatureParams;
use crate::flatten::FlattenParams;
use crate::mesh::ReadOptions;
use crate::nest::NestParams;

/// Everything a job needs besides its input.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct JobParams {
    pub read: ReadOptions,
    pub features: FeatureParams,
    pub cut: CutParams,
    pub flatten: FlattenParams,
    pub nest: NestParams,
}
