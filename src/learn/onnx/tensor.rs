//! Decoding ONNX's `TensorProto` (initializers, Constant values, tensor attributes) into
//! [`Value`]s. The element count the dimensions promise is checked against the data the file
//! holds before anything is allocated, so a hostile header cannot ask for memory.

use super::value::{ElementType, Value};
use ndarray::{ArrayD, IxDyn};
use tract_onnx::pb::TensorProto;

/// The largest tensor agvplan decodes (elements): 2^28, 1 GiB of floats.
pub const MAX_ELEMENTS: usize = 1 << 28;

/// The element count of `dims`, refused when negative or over [`MAX_ELEMENTS`].
pub fn element_count(dims: &[i64]) -> Result<usize, String> {
    let mut count: u128 = 1;
    for &d in dims {
        if d < 0 {
            return Err(format!("negative dimension {d} in {dims:?}"));
        }
        count = count.saturating_mul(d as u128);
    }
    if count > MAX_ELEMENTS as u128 {
        return Err(format!(
            "a tensor of shape {dims:?} has {count} elements, more than agvplan's limit of {MAX_ELEMENTS}"
        ));
    }
    Ok(count as usize)
}

/// Decodes one tensor. External data (a separate file) is refused: agvplan's models are one file.
pub fn decode_tensor(t: &TensorProto) -> Result<Value, String> {
    let label = if t.name.is_empty() {
        "a tensor".to_string()
    } else {
        format!("tensor {:?}", t.name)
    };
    if !t.external_data.is_empty() || t.data_location == Some(1) {
        return Err(format!(
            "{label} keeps its data in an external file, which agvplan does not read"
        ));
    }
    let count = element_count(&t.dims).map_err(|e| format!("{label}: {e}"))?;
    let shape: Vec<usize> = t.dims.iter().map(|&d| d as usize).collect();
    let kind = ElementType::from_code(t.data_type).ok_or_else(|| {
        format!(
            "{label} has element type {}, which agvplan does not evaluate",
            t.data_type
        )
    })?;
    let raw = !t.raw_data.is_empty();
    let width = match t.data_type {
        1 | 6 | 12 => 4,
        11 | 7 | 13 => 8,
        2 | 3 | 9 => 1,
        4 | 5 => 2,
        _ => 0,
    };
    let held = if raw {
        if width == 0 {
            return Err(format!(
                "{label}: raw data for an element type without a width"
            ));
        }
        t.raw_data.len() / width
    } else {
        match kind {
            ElementType::Float => t.float_data.len(),
            ElementType::Double => t.double_data.len(),
            ElementType::Text => t.string_data.len(),
            ElementType::Int => match t.data_type {
                7 => t.int64_data.len(),
                13 => t.uint64_data.len(),
                12 => t.uint64_data.len(),
                _ => t.int32_data.len(),
            },
        }
    };
    if held != count || (raw && t.raw_data.len() != count * width) {
        return Err(format!(
            "{label}: its shape {:?} asks for {count} elements, the file holds {held}",
            t.dims
        ));
    }
    let bytes = |i: usize| &t.raw_data[i * width..(i + 1) * width];
    let value = match kind {
        ElementType::Float => {
            let v: Vec<f32> = if raw {
                (0..count)
                    .map(|i| f32::from_le_bytes(bytes(i).try_into().unwrap()))
                    .collect()
            } else {
                t.float_data.clone()
            };
            Value::Float(ArrayD::from_shape_vec(IxDyn(&shape), v).map_err(|e| e.to_string())?)
        }
        ElementType::Double => {
            let v: Vec<f64> = if raw {
                (0..count)
                    .map(|i| f64::from_le_bytes(bytes(i).try_into().unwrap()))
                    .collect()
            } else {
                t.double_data.clone()
            };
            Value::Double(ArrayD::from_shape_vec(IxDyn(&shape), v).map_err(|e| e.to_string())?)
        }
        ElementType::Int => {
            let v: Vec<i64> = if raw {
                (0..count)
                    .map(|i| {
                        let b = bytes(i);
                        match t.data_type {
                            7 => i64::from_le_bytes(b.try_into().unwrap()),
                            13 => u64::from_le_bytes(b.try_into().unwrap()) as i64,
                            6 => i32::from_le_bytes(b.try_into().unwrap()) as i64,
                            12 => u32::from_le_bytes(b.try_into().unwrap()) as i64,
                            5 => i16::from_le_bytes(b.try_into().unwrap()) as i64,
                            4 => u16::from_le_bytes(b.try_into().unwrap()) as i64,
                            3 => b[0] as i8 as i64,
                            _ => b[0] as i64,
                        }
                    })
                    .collect()
            } else {
                match t.data_type {
                    7 => t.int64_data.clone(),
                    12 | 13 => t.uint64_data.iter().map(|&v| v as i64).collect(),
                    _ => t.int32_data.iter().map(|&v| v as i64).collect(),
                }
            };
            Value::Int(ArrayD::from_shape_vec(IxDyn(&shape), v).map_err(|e| e.to_string())?)
        }
        ElementType::Text => {
            let v: Vec<String> = t
                .string_data
                .iter()
                .map(|s| String::from_utf8_lossy(s).into_owned())
                .collect();
            Value::Text(ArrayD::from_shape_vec(IxDyn(&shape), v).map_err(|e| e.to_string())?)
        }
    };
    Ok(value)
}
