//! Why a cut could not be made, as data: the report lists these under
//! `refused_cuts` (with the sentence of [`std::fmt::Display`] beside), and
//! tests match the variant, not the words.
use serde::Serialize;

/// Why one cut of a cluster (or of a refinement candidate) was not made.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "problem", rename_all = "snake_case")]
pub enum CutProblem {
    /// The segmentation has `max_segments` pieces already.
    MaxSegments { max_segments: usize },
    /// The paper's loop stopped at `pieces` ([`crate::cut::BASE_SEGMENTS`]):
    /// refinement spends the budget beyond it, up to `max_segments`.
    PaperBudget { pieces: usize, max_segments: usize },
    /// None of the cluster's vertices is in a segment any more.
    NotInASegment,
    /// Earlier cuts left too few of its vertices together in one segment.
    Scattered { left: usize },
    /// No seed vertex was given.
    NoSeeds,
    /// The segment has no area to fit a plane to (eq. 15).
    NoArea,
    /// The polynomial fit of eq. (20) failed (non-finite input).
    CurveFit,
    /// The split's values are not one finite number per vertex.
    BadLevelValues,
    /// The level set does not cross the segment.
    LevelMisses { level: f64 },
    /// S ∩ M has strands, none near the cluster.
    StrandTooFar { nearest: f64, limit: f64 },
    /// S ∩ M has no strand on the segment.
    NoStrand,
    /// The segment is closed and S ∩ M has no closed loop on it.
    NoClosedLoop,
    /// Cutting along these strands leaves the segment in one piece.
    DoesNotSeparate { strands: usize },
    /// A part would hold less than `CutParams::min_share` of the whole.
    SmallPart { share: f64, min_share: f64 },
    /// Each strand tried as the start failed, for these reasons.
    Tries { tries: Vec<CutProblem> },
}

impl CutProblem {
    /// The largest share of a part refused as too small, here or in a
    /// strand tried.
    pub fn small_part(&self) -> Option<f64> {
        match self {
            CutProblem::SmallPart { share, .. } => Some(*share),
            CutProblem::Tries { tries } => tries
                .iter()
                .filter_map(CutProblem::small_part)
                .max_by(f64::total_cmp),
            _ => None,
        }
    }
}

impl std::fmt::Display for CutProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CutProblem::MaxSegments { max_segments } => {
                write!(f, "not cut, max_segments = {max_segments} reached")
            }
            CutProblem::PaperBudget {
                pieces,
                max_segments,
            } => write!(
                f,
                "not cut: the paper's cuts stop at {pieces} pieces, and refinement spends max_segments = {max_segments} beyond on the pieces whose patterns miss the target"
            ),
            CutProblem::NotInASegment => write!(f, "none of its vertices is in a segment"),
            CutProblem::Scattered { left } => {
                write!(f, "only {left} of its vertices are left in one segment")
            }
            CutProblem::NoSeeds => write!(f, "no seed vertices"),
            CutProblem::NoArea => write!(f, "the segment has no area"),
            CutProblem::CurveFit => write!(f, "the curve fit failed (non-finite input)"),
            CutProblem::BadLevelValues => {
                write!(f, "the split's values are not one finite number per vertex")
            }
            CutProblem::LevelMisses { level } => {
                write!(f, "the level {level} does not cross the segment")
            }
            CutProblem::StrandTooFar { nearest, limit } => write!(
                f,
                "the nearest strand of S ∩ M passes {nearest:.3} from the cluster (median), over the limit {limit:.3}"
            ),
            CutProblem::NoStrand => write!(f, "S ∩ M has no strand on the segment"),
            CutProblem::NoClosedLoop => {
                write!(
                    f,
                    "the segment is closed and S ∩ M has no closed loop on it"
                )
            }
            CutProblem::DoesNotSeparate { strands } => write!(
                f,
                "cutting along {strands} strand(s) of S ∩ M does not separate the segment"
            ),
            CutProblem::SmallPart { share, min_share } => write!(
                f,
                "it would leave a segment with {:.2} % of the area (minimum {:.2} %)",
                100.0 * share,
                100.0 * min_share
            ),
            CutProblem::Tries { tries } => {
                for (i, t) in tries.iter().enumerate() {
                    if i > 0 {
                        f.write_str("; ")?;
                    }
                    write!(f, "{t}")?;
                }
                Ok(())
            }
        }
    }
}

/// A feature cluster the paper's loop did not cut, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClusterRefusal {
    /// The cluster's rank (0 is the largest).
    pub cluster: usize,
    /// Its feature vertices.
    pub size: usize,
    #[serde(flatten)]
    pub problem: CutProblem,
}

impl std::fmt::Display for ClusterRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "cluster {} ({} vertices): {}",
            self.cluster, self.size, self.problem
        )
    }
}
