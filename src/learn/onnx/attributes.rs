//! A node's attributes, read by name with the type the operator's spec gives them.

use super::tensor::decode_tensor;
use super::value::Value;
use tract_onnx::pb::{AttributeProto, NodeProto};

/// The attributes of one node.
pub struct Attributes<'a> {
    node: &'a NodeProto,
}

impl<'a> Attributes<'a> {
    /// The attributes of `node`.
    pub fn of(node: &'a NodeProto) -> Self {
        Self { node }
    }

    /// The node itself.
    pub fn node(&self) -> &'a NodeProto {
        self.node
    }

    fn get(&self, name: &str) -> Option<&'a AttributeProto> {
        self.node.attribute.iter().find(|a| a.name == name)
    }

    /// Whether the node has attribute `name`.
    pub fn has(&self, name: &str) -> bool {
        self.get(name).is_some()
    }

    /// An integer attribute, or `default`.
    pub fn int_or(&self, name: &str, default: i64) -> i64 {
        self.get(name).map_or(default, |a| a.i)
    }

    /// A float attribute, or `default`.
    pub fn float_or(&self, name: &str, default: f32) -> f32 {
        self.get(name).map_or(default, |a| a.f)
    }

    /// A string attribute (UTF-8), or `default`.
    pub fn string_or(&self, name: &str, default: &str) -> String {
        self.get(name).map_or(default.to_string(), |a| {
            String::from_utf8_lossy(&a.s).into_owned()
        })
    }

    /// An integer list attribute (empty when absent).
    pub fn ints(&self, name: &str) -> Vec<i64> {
        self.get(name).map_or_else(Vec::new, |a| a.ints.clone())
    }

    /// A float list attribute (empty when absent).
    pub fn floats(&self, name: &str) -> Vec<f32> {
        self.get(name).map_or_else(Vec::new, |a| a.floats.clone())
    }

    /// A string list attribute (empty when absent).
    pub fn strings(&self, name: &str) -> Vec<String> {
        self.get(name).map_or_else(Vec::new, |a| {
            a.strings
                .iter()
                .map(|s| String::from_utf8_lossy(s).into_owned())
                .collect()
        })
    }

    /// A tensor attribute, decoded.
    pub fn tensor(&self, name: &str) -> Result<Option<Value>, String> {
        match self.get(name).and_then(|a| a.t.as_ref()) {
            Some(t) => decode_tensor(t).map(Some),
            None => Ok(None),
        }
    }

    /// A list of reals given as floats (`name`) or, from ai.onnx.ml opset 3, as a float or
    /// double tensor (`name_as_tensor`), widened to `f64`.
    pub fn reals(&self, name: &str) -> Result<Vec<f64>, String> {
        if let Some(t) = self.tensor(&format!("{name}_as_tensor"))? {
            return Ok(t.to_f64()?.iter().copied().collect());
        }
        Ok(self.floats(name).into_iter().map(f64::from).collect())
    }

    /// A list of reals that must be present.
    pub fn required_reals(&self, name: &str) -> Result<Vec<f64>, String> {
        if !self.has(name) && !self.has(&format!("{name}_as_tensor")) {
            return Err(format!("attribute {name} is missing"));
        }
        self.reals(name)
    }
}
