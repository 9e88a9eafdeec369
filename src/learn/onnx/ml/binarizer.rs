//! Binarizer (<https://onnx.ai/onnx/operators/onnx_aionnxml_Binarizer.html>): 1 where the
//! element is greater than `threshold`, else 0, in the input's type.

use super::super::operator::{required, Built, NodeContext, Operator};
use super::super::value::{onnx_real, Real, Value};

/// Binarizer.
pub struct Binarizer {
    threshold: f64,
}

impl Binarizer {
    /// From `threshold`.
    pub fn build(node: &NodeContext) -> Built {
        Ok(Box::new(Binarizer {
            threshold: f64::from(node.attributes.float_or("threshold", 0.0)),
        }))
    }
}

fn binarize<T: Real>(v: T, threshold: f64) -> T {
    if v.into() > threshold {
        T::one()
    } else {
        T::zero()
    }
}

impl Operator for Binarizer {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?;
        Ok(vec![
            onnx_real!(x, a => a.mapv(|v| binarize(v, self.threshold)))?,
        ])
    }
}
