//! Normalizer (<https://onnx.ai/onnx/operators/onnx_aionnxml_Normalizer.html>): each row
//! divided by its MAX, L1 or L2 norm (a zero norm leaves the row as it is); the output is float.

use super::super::operator::{as_matrix, required, BuildError, Built, NodeContext, Operator};
use super::super::value::Value;

#[derive(Debug, Clone, Copy)]
enum Norm {
    Max,
    L1,
    L2,
}

/// Normalizer.
pub struct Normalizer(Norm);

impl Normalizer {
    /// From `norm`.
    pub fn build(node: &NodeContext) -> Built {
        let norm = match node.attributes.string_or("norm", "MAX").as_str() {
            "MAX" => Norm::Max,
            "L1" => Norm::L1,
            "L2" => Norm::L2,
            other => {
                return Err(BuildError::Invalid(format!(
                    "norm {other:?} is not MAX, L1 or L2"
                )))
            }
        };
        Ok(Box::new(Normalizer(norm)))
    }
}

impl Operator for Normalizer {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?.to_f64()?;
        let m = as_matrix(&x)?;
        let mut out = m.mapv(|v| v as f32);
        for (mut row, src) in out.rows_mut().into_iter().zip(m.rows()) {
            let norm = match self.0 {
                Norm::Max => src.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                Norm::L1 => src.iter().map(|v| v.abs()).sum(),
                Norm::L2 => src.iter().map(|v| v * v).sum::<f64>().sqrt(),
            };
            if norm != 0.0 {
                row.zip_mut_with(&src, |y, &v| *y = (v / norm) as f32);
            }
        }
        let shape = x.raw_dim();
        Ok(vec![Value::Float(
            out.into_shape_with_order(shape)
                .map_err(|e| e.to_string())?,
        )])
    }
}
