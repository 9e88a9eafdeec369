//! The values that flow between the operators of an ONNX graph: tensors of the element types
//! the exporters of tabular models write, and ZipMap's sequence of maps.

use ndarray::{Array2, ArrayD};

/// A value of the graph.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `tensor(float)`.
    Float(ArrayD<f32>),
    /// `tensor(double)`.
    Double(ArrayD<f64>),
    /// Every integer and boolean tensor, widened to `i64` (booleans are 0 and 1).
    Int(ArrayD<i64>),
    /// `tensor(string)`.
    Text(ArrayD<String>),
    /// `seq(map(K, float))` as ZipMap writes it: row `r` maps `keys[j]` to `values[[r, j]]`.
    Maps {
        /// The keys, the same for every row.
        keys: MapKeys,
        /// One row a map.
        values: Array2<f32>,
    },
}

/// The keys of ZipMap's maps.
#[derive(Debug, Clone, PartialEq)]
pub enum MapKeys {
    /// `classlabels_int64s`.
    Int(Vec<i64>),
    /// `classlabels_strings`.
    Text(Vec<String>),
}

/// ONNX's element types (`TensorProto.DataType`) that agvplan evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementType {
    /// FLOAT (1).
    Float,
    /// DOUBLE (11).
    Double,
    /// INT8, INT16, INT32, INT64, UINT8, UINT16, UINT32, UINT64 and BOOL, held as `i64`.
    Int,
    /// STRING (8).
    Text,
}

impl ElementType {
    /// The element type of ONNX's `TensorProto.DataType` code, if agvplan holds it.
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            1 => Some(Self::Float),
            11 => Some(Self::Double),
            2..=7 | 9 | 12 | 13 => Some(Self::Int),
            8 => Some(Self::Text),
            _ => None,
        }
    }
}

impl Value {
    /// What the value holds, for error messages: `tensor(float)`, `seq(map)`, ...
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Float(_) => "tensor(float)",
            Value::Double(_) => "tensor(double)",
            Value::Int(_) => "tensor(int64)",
            Value::Text(_) => "tensor(string)",
            Value::Maps { .. } => "seq(map)",
        }
    }

    /// The shape of a tensor (a sequence of maps is `[rows, keys]`).
    pub fn shape(&self) -> Vec<usize> {
        match self {
            Value::Float(a) => a.shape().to_vec(),
            Value::Double(a) => a.shape().to_vec(),
            Value::Int(a) => a.shape().to_vec(),
            Value::Text(a) => a.shape().to_vec(),
            Value::Maps { values, .. } => values.shape().to_vec(),
        }
    }

    /// The integers of an integer tensor (shapes, axes, indices).
    pub fn ints(&self) -> Result<Vec<i64>, String> {
        match self {
            Value::Int(a) => Ok(a.iter().copied().collect()),
            other => Err(format!("expected an integer tensor, got {}", other.kind())),
        }
    }

    /// A numeric tensor as `f32`: a float tensor borrowed, any other converted (the ONNX-ML
    /// operators that compute in single precision take their input so).
    pub fn as_f32(&self) -> Result<std::borrow::Cow<'_, ArrayD<f32>>, String> {
        match self {
            Value::Float(a) => Ok(std::borrow::Cow::Borrowed(a)),
            other => Ok(std::borrow::Cow::Owned(other.to_f64()?.mapv(|v| v as f32))),
        }
    }

    /// A float or double tensor as `f64`, copied.
    pub fn to_f64(&self) -> Result<ArrayD<f64>, String> {
        match self {
            Value::Float(a) => Ok(a.mapv(f64::from)),
            Value::Double(a) => Ok(a.clone()),
            Value::Int(a) => Ok(a.mapv(|v| v as f64)),
            other => Err(format!("expected a numeric tensor, got {}", other.kind())),
        }
    }
}

/// The real element types of tensors: `f32` and `f64`.
pub trait Real:
    num_traits::Float + Into<f64> + Default + std::fmt::Debug + Send + Sync + 'static
{
    /// `v` rounded to this type.
    fn of(v: f64) -> Self;
}

impl Real for f32 {
    fn of(v: f64) -> Self {
        v as f32
    }
}

impl Real for f64 {
    fn of(v: f64) -> Self {
        v
    }
}

/// Applies a function generic over `f32` and `f64` to a float or double tensor, keeping its
/// element type; any other value is an error naming what was found.
macro_rules! onnx_real {
    ($value:expr, $a:ident => $body:expr) => {
        match $value {
            $crate::learn::onnx::value::Value::Float($a) => {
                Ok($crate::learn::onnx::value::Value::Float($body))
            }
            $crate::learn::onnx::value::Value::Double($a) => {
                Ok($crate::learn::onnx::value::Value::Double($body))
            }
            other => Err(format!(
                "expected a float or double tensor, got {}",
                other.kind()
            )),
        }
    };
}
pub(crate) use onnx_real;
