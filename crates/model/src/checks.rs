//! What an algorithm checks before it runs: that the [`Data`] belongs to the model
//! ([`check_data`], Pinocchio's `checkData`) and that every vector has the model's length.

use crate::chain::Chain;
use crate::data::Data;
use crate::error::ModelError;
use crate::model::RobotModel;

/// Check that `data` can serve `model`: it was created by `model.create_data()`, or by a model
/// with the same chain structure (the same number of coordinates and frames, and the same joint
/// in every frame; placements, axes and inertias may differ). Otherwise
/// [`ModelError::DataMismatch`] with both sizes: a `Data` from another model holds scratch sized
/// and laid out for that model's chain. Every algorithm of [`crate::algorithms`] that takes a
/// model calls it first.
pub fn check_data(model: &dyn RobotModel, data: &Data) -> Result<(), ModelError> {
    check_chain_data(model.chain(), data)
}

#[inline]
fn check_chain_data(chain: &Chain, data: &Data) -> Result<(), ModelError> {
    if data.layout == chain.layout {
        return Ok(());
    }
    Err(ModelError::DataMismatch {
        model_nq: chain.nq(),
        model_frames: chain.frames().len(),
        data_nq: data.nq,
        data_frames: data.frames,
    })
}

/// [`check_data`], then the length of every vector argument `(name, vector)` against `nq`;
/// the model's chain when all pass.
#[inline]
pub(crate) fn check_args<'m>(
    model: &'m dyn RobotModel,
    data: &Data,
    vectors: &[(&'static str, &[f64])],
) -> Result<&'m Chain, ModelError> {
    let chain = model.chain();
    check_chain_data(chain, data)?;
    let n = chain.nq();
    for (what, v) in vectors {
        check_len(what, n, v.len())?;
    }
    Ok(chain)
}

/// `got == expected`, or [`ModelError::DimensionMismatch`] naming the argument.
pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), ModelError> {
    if expected == got {
        Ok(())
    } else {
        Err(ModelError::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}
