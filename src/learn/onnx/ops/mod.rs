//! Standard ONNX operators (domain `ai.onnx`) that the exporters of tabular models emit.

mod argmax;
mod broadcast;
mod cast;
mod concat;
mod constant;
mod elementwise;
mod matmul;
mod normalization;
mod reduce;
mod shape;
mod softmax;

use super::operator::{BuildError, Built, NodeContext};

/// The standard operator `op_type`, or [`BuildError::Unsupported`].
pub fn build(op_type: &str, node: &NodeContext) -> Built {
    if let Some(op) = elementwise::build(op_type, node)? {
        return Ok(op);
    }
    match op_type {
        "Add" | "Sub" | "Mul" | "Div" | "Pow" | "Max" | "Min" | "Sum" | "Mean" => {
            broadcast::build(op_type)
        }
        "MatMul" => Ok(Box::new(matmul::MatMul)),
        "Gemm" => matmul::Gemm::build(node),
        "Cast" => cast::Cast::build(node),
        "Concat" => concat::Concat::build(node),
        "Constant" => constant::Constant::build(node),
        "ArgMax" | "ArgMin" => argmax::ArgExtreme::build(op_type, node),
        "ReduceSum" | "ReduceMean" | "ReduceMax" | "ReduceMin" | "ReduceL1" | "ReduceL2" => {
            reduce::Reduce::build(op_type, node)
        }
        "Softmax" | "LogSoftmax" => softmax::Softmax::build(op_type, node),
        "Reshape" | "Flatten" | "Squeeze" | "Unsqueeze" | "Identity" | "Dropout" | "Shape" => {
            shape::build(op_type, node)
        }
        "BatchNormalization" => normalization::BatchNormalization::build(node),
        _ => Err(BuildError::Unsupported),
    }
}
