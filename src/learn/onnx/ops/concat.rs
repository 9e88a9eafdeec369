//! Concat (<https://onnx.ai/onnx/operators/onnx__Concat.html>).

use crate::learn::onnx::operator::{axis_index, required, Built, NodeContext, Operator};
use crate::learn::onnx::value::Value;
use ndarray::{ArrayD, Axis};

/// Concat along `axis`.
pub struct Concat {
    axis: i64,
}

impl Concat {
    /// From the `axis` attribute.
    pub fn build(node: &NodeContext) -> Built {
        Ok(Box::new(Concat {
            axis: node.attributes.int_or("axis", 0),
        }))
    }
}

fn join<T: Clone>(parts: Vec<&ArrayD<T>>, axis: i64) -> Result<ArrayD<T>, String> {
    let axis = axis_index(axis, parts[0].ndim())?;
    let views: Vec<_> = parts.iter().map(|p| p.view()).collect();
    ndarray::concatenate(Axis(axis), &views).map_err(|e| e.to_string())
}

impl Operator for Concat {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let values: Vec<&Value> = (0..inputs.len())
            .map(|i| required(inputs, i))
            .collect::<Result<_, _>>()?;
        macro_rules! all {
            ($variant:ident) => {{
                let parts: Option<Vec<_>> = values
                    .iter()
                    .map(|v| match v {
                        Value::$variant(a) => Some(a),
                        _ => None,
                    })
                    .collect();
                parts.map(|p| join(p, self.axis).map(Value::$variant))
            }};
        }
        let out = all!(Float)
            .or_else(|| all!(Double))
            .or_else(|| all!(Int))
            .or_else(|| all!(Text))
            .ok_or("inputs of different types")??;
        Ok(vec![out])
    }
}
