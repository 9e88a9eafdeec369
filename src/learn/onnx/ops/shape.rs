//! Operators that only reshape: Reshape, Flatten, Squeeze, Unsqueeze, Identity, Dropout (the
//! identity at inference) and Shape (<https://onnx.ai/onnx/operators/>, each under its name).

use crate::learn::onnx::operator::{axis_index, required, Built, NodeContext, Operator};
use crate::learn::onnx::tensor::element_count;
use crate::learn::onnx::value::Value;
use ndarray::{ArrayD, IxDyn};

#[derive(Debug, Clone)]
enum Reshaping {
    Reshape { allow_zero: bool },
    Flatten { axis: i64 },
    Squeeze { axes: Option<Vec<i64>> },
    Unsqueeze { axes: Option<Vec<i64>> },
    Identity,
    Shape,
}

struct Reshaper(Reshaping);

/// The operator `op_type`.
pub fn build(op_type: &str, node: &NodeContext) -> Built {
    let a = &node.attributes;
    let axes = || a.has("axes").then(|| a.ints("axes"));
    Ok(Box::new(Reshaper(match op_type {
        "Reshape" => Reshaping::Reshape {
            allow_zero: a.int_or("allowzero", 0) != 0,
        },
        "Flatten" => Reshaping::Flatten {
            axis: a.int_or("axis", 1),
        },
        "Squeeze" => Reshaping::Squeeze { axes: axes() },
        "Unsqueeze" => Reshaping::Unsqueeze { axes: axes() },
        "Shape" => Reshaping::Shape,
        _ => Reshaping::Identity,
    })))
}

impl Reshaper {
    fn new_shape(&self, from: &[usize], inputs: &[Option<&Value>]) -> Result<Vec<usize>, String> {
        let count: usize = from.iter().product();
        match &self.0 {
            Reshaping::Reshape { allow_zero } => {
                let wanted = required(inputs, 1)?.ints()?;
                let mut shape = Vec::with_capacity(wanted.len());
                let mut infer = None;
                for (i, &d) in wanted.iter().enumerate() {
                    match d {
                        -1 if infer.is_none() => {
                            infer = Some(i);
                            shape.push(1);
                        }
                        0 if !allow_zero => shape.push(
                            *from
                                .get(i)
                                .ok_or_else(|| format!("0 at axis {i} copies no dimension"))?,
                        ),
                        d if d >= 0 => shape.push(d as usize),
                        _ => return Err(format!("shape {wanted:?} is not valid")),
                    }
                }
                let dims: Vec<i64> = shape.iter().map(|&d| d as i64).collect();
                let known = element_count(&dims)?;
                if let Some(i) = infer {
                    if known == 0 || !count.is_multiple_of(known) {
                        return Err(format!("cannot reshape {from:?} to {wanted:?}"));
                    }
                    shape[i] = count / known;
                }
                Ok(shape)
            }
            Reshaping::Flatten { axis } => {
                let rank = from.len() as i64;
                let axis = if *axis < 0 { axis + rank } else { *axis };
                if !(0..=rank).contains(&axis) {
                    return Err(format!("axis {axis} out of range for rank {rank}"));
                }
                let outer: usize = from[..axis as usize].iter().product();
                Ok(vec![outer, from[axis as usize..].iter().product()])
            }
            Reshaping::Squeeze { axes } => {
                let axes = match (axes, inputs.get(1).copied().flatten()) {
                    (Some(a), _) => Some(a.clone()),
                    (None, Some(v)) => Some(v.ints()?),
                    (None, None) => None,
                };
                match axes {
                    None => Ok(from.iter().copied().filter(|&d| d != 1).collect()),
                    Some(axes) => {
                        let drop: Vec<usize> = axes
                            .iter()
                            .map(|&a| axis_index(a, from.len()))
                            .collect::<Result<_, _>>()?;
                        if let Some(&bad) = drop.iter().find(|&&a| from[a] != 1) {
                            return Err(format!("axis {bad} of {from:?} is not 1"));
                        }
                        Ok(from
                            .iter()
                            .enumerate()
                            .filter(|(i, _)| !drop.contains(i))
                            .map(|(_, &d)| d)
                            .collect())
                    }
                }
            }
            Reshaping::Unsqueeze { axes } => {
                let axes = match (axes, inputs.get(1).copied().flatten()) {
                    (Some(a), _) => a.clone(),
                    (None, Some(v)) => v.ints()?,
                    (None, None) => return Err("Unsqueeze without axes".into()),
                };
                let rank = from.len() + axes.len();
                let mut at: Vec<usize> = axes
                    .iter()
                    .map(|&a| axis_index(a, rank))
                    .collect::<Result<_, _>>()?;
                at.sort_unstable();
                let mut shape = from.to_vec();
                for a in at {
                    shape.insert(a.min(shape.len()), 1);
                }
                Ok(shape)
            }
            Reshaping::Identity | Reshaping::Shape => Ok(from.to_vec()),
        }
    }
}

fn reshaped<T: Clone>(a: &ArrayD<T>, shape: Vec<usize>) -> Result<ArrayD<T>, String> {
    a.to_shape(IxDyn(&shape))
        .map(|v| v.to_owned())
        .map_err(|e| format!("cannot reshape {:?} to {shape:?}: {e}", a.shape()))
}

impl Operator for Reshaper {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let x = required(inputs, 0)?;
        if let Reshaping::Shape = self.0 {
            let s: Vec<i64> = x.shape().iter().map(|&d| d as i64).collect();
            return Ok(vec![Value::Int(
                ArrayD::from_shape_vec(vec![s.len()], s).unwrap(),
            )]);
        }
        if let Reshaping::Identity = self.0 {
            return Ok(vec![x.clone()]);
        }
        let shape = self.new_shape(&x.shape(), inputs)?;
        Ok(vec![match x {
            Value::Float(a) => Value::Float(reshaped(a, shape)?),
            Value::Double(a) => Value::Double(reshaped(a, shape)?),
            Value::Int(a) => Value::Int(reshaped(a, shape)?),
            Value::Text(a) => Value::Text(reshaped(a, shape)?),
            Value::Maps { .. } => return Err("cannot reshape a sequence of maps".into()),
        }])
    }
}
