//! Softmax and LogSoftmax (<https://onnx.ai/onnx/operators/onnx__Softmax.html>): along
//! `axis` (default -1) from opset 13; before, over the input flattened to 2-D at `axis`
//! (default 1), which for the 2-D inputs of tabular models is the same.

use crate::learn::onnx::operator::{axis_index, required, Built, NodeContext, Operator};
use crate::learn::onnx::value::{onnx_real, Real, Value};
use ndarray::{ArrayD, Axis};

/// Softmax or LogSoftmax.
pub struct Softmax {
    log: bool,
    axis: i64,
    flatten: bool,
}

impl Softmax {
    /// From the node's attributes and opset.
    pub fn build(op_type: &str, node: &NodeContext) -> Built {
        let flatten = node.opset < 13;
        Ok(Box::new(Softmax {
            log: op_type == "LogSoftmax",
            axis: node.attributes.int_or("axis", if flatten { 1 } else { -1 }),
            flatten,
        }))
    }

    fn compute<T: Real>(&self, a: &ArrayD<T>) -> Result<ArrayD<T>, String> {
        let axis = axis_index(self.axis, a.ndim())?;
        let shape = a.shape().to_vec();
        // Before opset 13 the softmax runs over all axes from `axis` on.
        let (work, lane_axis) = if self.flatten && axis + 1 < a.ndim() {
            let outer: usize = shape[..axis].iter().product();
            let inner: usize = shape[axis..].iter().product();
            let flat = a
                .to_shape((outer, inner))
                .map_err(|e| e.to_string())?
                .to_owned()
                .into_dyn();
            (flat, 1)
        } else {
            (a.clone(), axis)
        };
        let mut out = work;
        for mut lane in out.lanes_mut(Axis(lane_axis)) {
            let max = lane.iter().copied().fold(T::neg_infinity(), T::max);
            let mut sum = T::zero();
            for v in lane.iter_mut() {
                *v = (*v - max).exp();
                sum = sum + *v;
            }
            for v in lane.iter_mut() {
                *v = if self.log { (*v / sum).ln() } else { *v / sum };
            }
        }
        out.into_shape_with_order(shape).map_err(|e| e.to_string())
    }
}

impl Operator for Softmax {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?;
        Ok(vec![onnx_real!(x, a => self.compute(a)?)?])
    }
}
