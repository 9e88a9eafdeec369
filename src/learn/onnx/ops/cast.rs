//! Cast (<https://onnx.ai/onnx/operators/onnx__Cast.html>): to float, double, an integer type,
//! bool or string.

use crate::learn::onnx::operator::{required, BuildError, Built, NodeContext, Operator};
use crate::learn::onnx::value::{ElementType, Value};

/// Cast.
pub struct Cast {
    to: ElementType,
    /// BOOL (9): non-zero becomes 1.
    to_bool: bool,
}

impl Cast {
    /// From the `to` attribute.
    pub fn build(node: &NodeContext) -> Built {
        let code = node.attributes.int_or("to", 0) as i32;
        let to = ElementType::from_code(code).ok_or_else(|| {
            BuildError::Invalid(format!(
                "Cast to element type {code}, which agvplan does not hold"
            ))
        })?;
        Ok(Box::new(Cast {
            to,
            to_bool: code == 9,
        }))
    }
}

impl Operator for Cast {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?;
        let out = match (self.to, x) {
            (ElementType::Float, Value::Float(a)) => Value::Float(a.clone()),
            (ElementType::Float, Value::Double(a)) => Value::Float(a.mapv(|v| v as f32)),
            (ElementType::Float, Value::Int(a)) => Value::Float(a.mapv(|v| v as f32)),
            (ElementType::Double, Value::Float(a)) => Value::Double(a.mapv(f64::from)),
            (ElementType::Double, Value::Double(a)) => Value::Double(a.clone()),
            (ElementType::Double, Value::Int(a)) => Value::Double(a.mapv(|v| v as f64)),
            (ElementType::Int, Value::Float(a)) if self.to_bool => {
                Value::Int(a.mapv(|v| i64::from(v != 0.0)))
            }
            (ElementType::Int, Value::Double(a)) if self.to_bool => {
                Value::Int(a.mapv(|v| i64::from(v != 0.0)))
            }
            (ElementType::Int, Value::Int(a)) if self.to_bool => {
                Value::Int(a.mapv(|v| i64::from(v != 0)))
            }
            (ElementType::Int, Value::Float(a)) => Value::Int(a.mapv(|v| v as i64)),
            (ElementType::Int, Value::Double(a)) => Value::Int(a.mapv(|v| v as i64)),
            (ElementType::Int, Value::Int(a)) => Value::Int(a.clone()),
            (ElementType::Text, Value::Int(a)) => Value::Text(a.mapv(|v| v.to_string())),
            (ElementType::Text, Value::Text(a)) => Value::Text(a.clone()),
            (ElementType::Float, Value::Text(a)) => Value::Float(
                a.iter()
                    .map(|s| s.trim().parse::<f32>().map_err(|e| format!("{s:?}: {e}")))
                    .collect::<Result<Vec<_>, _>>()
                    .map(|v| ndarray::ArrayD::from_shape_vec(a.raw_dim(), v).unwrap())?,
            ),
            (to, x) => return Err(format!("Cast of {} to {to:?}", x.kind())),
        };
        Ok(vec![out])
    }
}
