//! Imputer (<https://onnx.ai/onnx/operators/onnx_aionnxml_Imputer.html>): every element equal
//! to `replaced_value_float` (NaN matches NaN) or `replaced_value_int64` becomes the feature's
//! imputed value (one value for all features, or one a feature).

use super::super::operator::{required, BuildError, Built, NodeContext, Operator};
use super::super::value::Value;

/// Imputer.
pub struct Imputer {
    floats: Vec<f32>,
    replaced_float: f32,
    ints: Vec<i64>,
    replaced_int: i64,
}

impl Imputer {
    /// From the imputed and replaced values.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        let floats = a.floats("imputed_value_floats");
        let ints = a.ints("imputed_value_int64s");
        if floats.is_empty() && ints.is_empty() {
            return Err(BuildError::Invalid(
                "Imputer needs imputed_value_floats or imputed_value_int64s".into(),
            ));
        }
        Ok(Box::new(Imputer {
            floats,
            replaced_float: a.float_or("replaced_value_float", 0.0),
            ints,
            replaced_int: a.int_or("replaced_value_int64", 0),
        }))
    }
}

fn pick<T: Copy>(values: &[T], j: usize, width: usize) -> Result<T, String> {
    match values.len() {
        1 => Ok(values[0]),
        n if n == width => Ok(values[j]),
        n => Err(format!("{n} imputed values for {width} features")),
    }
}

impl Operator for Imputer {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?;
        let width = *x.shape().last().ok_or("Imputer of a scalar")?;
        let out = match x {
            Value::Float(a) if !self.floats.is_empty() => {
                let mut y = a.clone();
                let nan = self.replaced_float.is_nan();
                for (k, v) in y.iter_mut().enumerate() {
                    if (nan && v.is_nan()) || *v == self.replaced_float {
                        *v = pick(&self.floats, k % width, width)?;
                    }
                }
                Value::Float(y)
            }
            Value::Double(a) if !self.floats.is_empty() => {
                let mut y = a.clone();
                let r = f64::from(self.replaced_float);
                for (k, v) in y.iter_mut().enumerate() {
                    if (r.is_nan() && v.is_nan()) || *v == r {
                        *v = f64::from(pick(&self.floats, k % width, width)?);
                    }
                }
                Value::Double(y)
            }
            Value::Int(a) if !self.ints.is_empty() => {
                let mut y = a.clone();
                for (k, v) in y.iter_mut().enumerate() {
                    if *v == self.replaced_int {
                        *v = pick(&self.ints, k % width, width)?;
                    }
                }
                Value::Int(y)
            }
            other => {
                return Err(format!(
                    "Imputer has no imputed values for {}",
                    other.kind()
                ))
            }
        };
        Ok(vec![out])
    }
}
