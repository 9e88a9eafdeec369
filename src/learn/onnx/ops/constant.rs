//! Constant (<https://onnx.ai/onnx/operators/onnx__Constant.html>): `value`, `value_float(s)`
//! or `value_int(s)`.

use crate::learn::onnx::operator::{BuildError, Built, NodeContext, Operator};
use crate::learn::onnx::value::Value;
use ndarray::{arr0, ArrayD};

/// Constant.
pub struct Constant(Value);

impl Constant {
    /// Decodes the value once, when the graph is built.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        let value = if let Some(t) = a.tensor("value")? {
            t
        } else if a.has("value_float") {
            Value::Float(arr0(a.float_or("value_float", 0.0)).into_dyn())
        } else if a.has("value_floats") {
            Value::Float(
                ArrayD::from_shape_vec(
                    vec![a.floats("value_floats").len()],
                    a.floats("value_floats"),
                )
                .map_err(|e| e.to_string())?,
            )
        } else if a.has("value_int") {
            Value::Int(arr0(a.int_or("value_int", 0)).into_dyn())
        } else if a.has("value_ints") {
            Value::Int(
                ArrayD::from_shape_vec(vec![a.ints("value_ints").len()], a.ints("value_ints"))
                    .map_err(|e| e.to_string())?,
            )
        } else {
            return Err(BuildError::Invalid(
                "Constant without a value agvplan reads (value, value_float(s), value_int(s))"
                    .into(),
            ));
        };
        Ok(Box::new(Constant(value)))
    }
}

impl Operator for Constant {
    fn run(&self, _: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        Ok(vec![self.0.clone()])
    }
}
