//! ArrayFeatureExtractor
//! (<https://onnx.ai/onnx/operators/onnx_aionnxml_ArrayFeatureExtractor.html>): the elements
//! of the last axis at the given indices; a 1-D input gives `[1, k]`, as in onnxruntime.

use super::super::operator::{required, Operator};
use super::super::value::Value;
use ndarray::{ArrayD, Axis, IxDyn};

/// ArrayFeatureExtractor.
pub struct ArrayFeatureExtractor;

fn extract<T: Clone>(x: &ArrayD<T>, indices: &[i64]) -> Result<ArrayD<T>, String> {
    let last = x.ndim().checked_sub(1).ok_or("a scalar has no features")?;
    let width = x.shape()[last];
    let at: Vec<usize> = indices
        .iter()
        .map(|&i| {
            usize::try_from(i)
                .ok()
                .filter(|&i| i < width)
                .ok_or_else(|| format!("index {i} out of range for {width} features"))
        })
        .collect::<Result<_, _>>()?;
    let picked = x.select(Axis(last), &at);
    if x.ndim() == 1 {
        return picked
            .into_shape_with_order(IxDyn(&[1, at.len()]))
            .map_err(|e| e.to_string());
    }
    Ok(picked)
}

impl Operator for ArrayFeatureExtractor {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let indices = required(inputs, 1)?.ints()?;
        Ok(vec![match required(inputs, 0)? {
            Value::Float(a) => Value::Float(extract(a, &indices)?),
            Value::Double(a) => Value::Double(extract(a, &indices)?),
            Value::Int(a) => Value::Int(extract(a, &indices)?),
            Value::Text(a) => Value::Text(extract(a, &indices)?),
            other => return Err(format!("ArrayFeatureExtractor of {}", other.kind())),
        }])
    }
}
