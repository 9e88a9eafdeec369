//! ArgMax and ArgMin (<https://onnx.ai/onnx/operators/onnx__ArgMax.html>): the index of the
//! largest (smallest) element along `axis`, the first one unless `select_last_index`.

use crate::learn::onnx::operator::{axis_index, required, Built, NodeContext, Operator};
use crate::learn::onnx::value::Value;
use ndarray::{ArrayD, Axis};

/// ArgMax or ArgMin.
pub struct ArgExtreme {
    largest: bool,
    axis: i64,
    keep_dims: bool,
    last: bool,
}

impl ArgExtreme {
    /// From the node's attributes.
    pub fn build(op_type: &str, node: &NodeContext) -> Built {
        let a = &node.attributes;
        Ok(Box::new(ArgExtreme {
            largest: op_type == "ArgMax",
            axis: a.int_or("axis", 0),
            keep_dims: a.int_or("keepdims", 1) != 0,
            last: a.int_or("select_last_index", 0) != 0,
        }))
    }

    fn compute<T: PartialOrd + Copy>(&self, a: &ArrayD<T>) -> Result<ArrayD<i64>, String> {
        let axis = Axis(axis_index(self.axis, a.ndim())?);
        let mut out = a.map_axis(axis, |lane| {
            let mut best = 0usize;
            for (i, &v) in lane.iter().enumerate().skip(1) {
                let b = lane[best];
                let better = if self.largest { v > b } else { v < b };
                if better || (self.last && v == b) {
                    best = i;
                }
            }
            best as i64
        });
        if self.keep_dims {
            out = out.insert_axis(axis);
        }
        Ok(out)
    }
}

impl Operator for ArgExtreme {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let out = match required(inputs, 0)? {
            Value::Float(a) => self.compute(a)?,
            Value::Double(a) => self.compute(a)?,
            Value::Int(a) => self.compute(a)?,
            other => return Err(format!("ArgMax of {}", other.kind())),
        };
        Ok(vec![Value::Int(out)])
    }
}
