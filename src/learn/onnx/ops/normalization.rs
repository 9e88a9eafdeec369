//! BatchNormalization at inference
//! (<https://onnx.ai/onnx/operators/onnx__BatchNormalization.html>):
//! `y = scale (x - mean) / sqrt(var + epsilon) + B` over the channel axis 1.

use crate::learn::onnx::operator::{required, Built, NodeContext, Operator};
use crate::learn::onnx::value::{Real, Value};
use ndarray::{ArrayD, Axis};

/// BatchNormalization.
pub struct BatchNormalization {
    epsilon: f64,
}

impl BatchNormalization {
    /// From the `epsilon` attribute.
    pub fn build(node: &NodeContext) -> Built {
        Ok(Box::new(BatchNormalization {
            epsilon: f64::from(node.attributes.float_or("epsilon", 1e-5)),
        }))
    }

    fn compute<T: Real>(&self, x: &ArrayD<T>, p: [&ArrayD<T>; 4]) -> Result<ArrayD<T>, String> {
        if x.ndim() < 2 {
            return Err("BatchNormalization needs [N, C, ...]".into());
        }
        let channels = x.shape()[1];
        if p.iter().any(|a| a.len() != channels) {
            return Err(format!("parameters do not have {channels} channels"));
        }
        let eps = T::of(self.epsilon);
        let mut y = x.clone();
        for (c, mut lane) in y.axis_iter_mut(Axis(1)).enumerate() {
            let (scale, bias, mean, var) = (
                p[0].as_slice().unwrap()[c],
                p[1].as_slice().unwrap()[c],
                p[2].as_slice().unwrap()[c],
                p[3].as_slice().unwrap()[c],
            );
            let k = scale / (var + eps).sqrt();
            lane.mapv_inplace(|v| (v - mean) * k + bias);
        }
        Ok(y)
    }
}

impl Operator for BatchNormalization {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let get = |i| required(inputs, i);
        Ok(vec![match (get(0)?, get(1)?, get(2)?, get(3)?, get(4)?) {
            (
                Value::Float(x),
                Value::Float(s),
                Value::Float(b),
                Value::Float(m),
                Value::Float(v),
            ) => Value::Float(self.compute(x, [s, b, m, v])?),
            (
                Value::Double(x),
                Value::Double(s),
                Value::Double(b),
                Value::Double(m),
                Value::Double(v),
            ) => Value::Double(self.compute(x, [s, b, m, v])?),
            _ => return Err("BatchNormalization of mixed types".into()),
        }])
    }
}
