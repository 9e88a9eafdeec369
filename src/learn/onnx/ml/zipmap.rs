//! ZipMap (<https://onnx.ai/onnx/operators/onnx_aionnxml_ZipMap.html>): a row of class scores
//! becomes a map from class label to score, one map a row.

use super::super::operator::{as_matrix, required, BuildError, Built, NodeContext, Operator};
use super::super::value::{MapKeys, Value};

/// ZipMap.
pub struct ZipMap(MapKeys);

impl ZipMap {
    /// From `classlabels_int64s` or `classlabels_strings`.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        let (ints, strings) = (
            a.ints("classlabels_int64s"),
            a.strings("classlabels_strings"),
        );
        Ok(Box::new(ZipMap(
            match (ints.is_empty(), strings.is_empty()) {
                (false, true) => MapKeys::Int(ints),
                (true, false) => MapKeys::Text(strings),
                _ => {
                    return Err(BuildError::Invalid(
                        "ZipMap needs exactly one of classlabels_int64s and classlabels_strings"
                            .into(),
                    ))
                }
            },
        )))
    }
}

impl Operator for ZipMap {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?.as_f32()?;
        let m = as_matrix(&x)?;
        let keys = match &self.0 {
            MapKeys::Int(k) => k.len(),
            MapKeys::Text(k) => k.len(),
        };
        if m.ncols() != keys {
            return Err(format!("{} scores a row for {keys} labels", m.ncols()));
        }
        Ok(vec![Value::Maps {
            keys: self.0.clone(),
            values: m.to_owned(),
        }])
    }
}
