//! ReduceSum, ReduceMean, ReduceMax, ReduceMin, ReduceL1, ReduceL2
//! (<https://onnx.ai/onnx/operators/onnx__ReduceSum.html> and siblings): axes as an attribute
//! before opset 13 (18 for all but ReduceSum), as the second input after; no axes reduces all
//! unless `noop_with_empty_axes`.

use crate::learn::onnx::operator::{axis_index, required, Built, NodeContext, Operator};
use crate::learn::onnx::value::{onnx_real, Real, Value};
use ndarray::{ArrayD, Axis};

#[derive(Debug, Clone, Copy)]
enum Reduction {
    Sum,
    Mean,
    Max,
    Min,
    L1,
    L2,
}

/// One of the reductions.
pub struct Reduce {
    reduction: Reduction,
    attribute_axes: Option<Vec<i64>>,
    keep_dims: bool,
    noop_with_empty_axes: bool,
}

impl Reduce {
    /// From the node's attributes and opset.
    pub fn build(op_type: &str, node: &NodeContext) -> Built {
        let a = &node.attributes;
        let reduction = match op_type {
            "ReduceSum" => Reduction::Sum,
            "ReduceMean" => Reduction::Mean,
            "ReduceMax" => Reduction::Max,
            "ReduceMin" => Reduction::Min,
            "ReduceL1" => Reduction::L1,
            _ => Reduction::L2,
        };
        Ok(Box::new(Reduce {
            reduction,
            attribute_axes: a.has("axes").then(|| a.ints("axes")),
            keep_dims: a.int_or("keepdims", 1) != 0,
            noop_with_empty_axes: a.int_or("noop_with_empty_axes", 0) != 0,
        }))
    }

    fn compute<T: Real>(&self, a: &ArrayD<T>, axes: &[i64]) -> Result<ArrayD<T>, String> {
        let mut axes: Vec<usize> = if axes.is_empty() {
            (0..a.ndim()).collect()
        } else {
            axes.iter()
                .map(|&x| axis_index(x, a.ndim()))
                .collect::<Result<_, _>>()?
        };
        axes.sort_unstable();
        axes.dedup();
        let mut out = a.clone();
        for &axis in axes.iter().rev() {
            let lane_len = out.shape()[axis];
            let reduced = out.map_axis(Axis(axis), |lane| {
                let it = lane.iter().copied();
                match self.reduction {
                    Reduction::Sum => it.fold(T::zero(), |s, v| s + v),
                    Reduction::Mean => it.fold(T::zero(), |s, v| s + v) / T::of(lane_len as f64),
                    Reduction::Max => it.fold(T::neg_infinity(), T::max),
                    Reduction::Min => it.fold(T::infinity(), T::min),
                    Reduction::L1 => it.fold(T::zero(), |s, v| s + v.abs()),
                    Reduction::L2 => it.fold(T::zero(), |s, v| s + v * v).sqrt(),
                }
            });
            out = if self.keep_dims {
                reduced.insert_axis(Axis(axis))
            } else {
                reduced
            };
        }
        Ok(out)
    }
}

impl Operator for Reduce {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?;
        let axes = match (&self.attribute_axes, inputs.get(1).copied().flatten()) {
            (Some(axes), _) => axes.clone(),
            (None, Some(v)) => v.ints()?,
            (None, None) => Vec::new(),
        };
        if axes.is_empty() && self.noop_with_empty_axes {
            return Ok(vec![x.clone()]);
        }
        Ok(vec![onnx_real!(x, a => self.compute(a, &axes)?)?])
    }
}
