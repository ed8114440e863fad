//! `flatten::Memo`: a job's flattenings recalled by the disk they
//! flattened.
use flatcut::flatten::{FlattenParams, Memo, flatten};
use flatcut::testing::polar;

/// A disk flattened through the memo twice is flattened once, and both
/// times gives what `flatten` gives; a different disk is flattened anew,
/// and either kind (`flatten`, `flatten_folding`) is remembered apart.
#[test]
fn a_disk_met_again_is_recalled_not_flattened_again() {
    let params = FlattenParams::default();
    let bent = polar(6, 24, |r, a| [r * a.cos(), r * a.sin(), 0.4 * r * r]);
    let flat = polar(6, 24, |r, a| [r * a.cos(), r * a.sin(), 0.0]);
    let memo = Memo::new(&params, 0.02);
    let direct = flatten(&bent, &params, 0.02).unwrap();
    let first = memo.flatten(&bent).unwrap();
    assert_eq!((memo.len(), memo.asked()), (1, (1, 0)));
    let again = memo.flatten(&bent).unwrap();
    assert_eq!(
        (memo.len(), memo.asked()),
        (1, (1, 1)),
        "met again: recalled"
    );
    assert_eq!(first.uv, direct.uv);
    assert_eq!(again.uv, direct.uv);
    assert_eq!(again.distortion.edge_max, direct.distortion.edge_max);
    memo.flatten(&flat).unwrap();
    assert_eq!(memo.len(), 2, "another disk: flattened anew");
    memo.flatten_folding(&bent).unwrap();
    assert_eq!(memo.len(), 3, "the other kind: kept apart");
}
