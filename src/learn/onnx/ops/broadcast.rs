//! Binary arithmetic with NumPy-style broadcasting: Add, Sub, Mul, Div, Pow, and the variadic
//! Max, Min, Sum and Mean (<https://onnx.ai/onnx/operators/>, each under its name).

use crate::learn::onnx::operator::{required, BuildError, Built, Operator};
use crate::learn::onnx::value::{Real, Value};
use ndarray::{ArrayD, Zip};

#[derive(Debug, Clone, Copy)]
enum Arithmetic {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Max,
    Min,
    Sum,
    Mean,
}

impl Arithmetic {
    #[inline(always)]
    fn combine<T: Real>(self, a: T, b: T) -> T {
        match self {
            Arithmetic::Add | Arithmetic::Sum | Arithmetic::Mean => a + b,
            Arithmetic::Sub => a - b,
            Arithmetic::Mul => a * b,
            Arithmetic::Div => a / b,
            Arithmetic::Pow => a.powf(b),
            Arithmetic::Max => a.max(b),
            Arithmetic::Min => a.min(b),
        }
    }

    fn combine_int(self, a: i64, b: i64) -> Result<i64, String> {
        match self {
            Arithmetic::Add | Arithmetic::Sum => Ok(a.wrapping_add(b)),
            Arithmetic::Sub => Ok(a.wrapping_sub(b)),
            Arithmetic::Mul => Ok(a.wrapping_mul(b)),
            Arithmetic::Div if b != 0 => Ok(a / b),
            Arithmetic::Div => Err("integer division by zero".into()),
            Arithmetic::Max => Ok(a.max(b)),
            Arithmetic::Min => Ok(a.min(b)),
            Arithmetic::Pow | Arithmetic::Mean => {
                Err("this operator is not defined on integer tensors here".into())
            }
        }
    }
}

/// The broadcast shape of `a` and `b` (NumPy rules), or an error naming both.
fn broadcast_shape(a: &[usize], b: &[usize]) -> Result<Vec<usize>, String> {
    let n = a.len().max(b.len());
    let mut out = vec![0; n];
    for i in 0..n {
        let da = if i + a.len() >= n {
            a[i + a.len() - n]
        } else {
            1
        };
        let db = if i + b.len() >= n {
            b[i + b.len() - n]
        } else {
            1
        };
        out[i] = match (da, db) {
            (x, y) if x == y => x,
            (1, y) => y,
            (x, 1) => x,
            _ => return Err(format!("shapes {a:?} and {b:?} do not broadcast")),
        };
    }
    Ok(out)
}

fn zip_with<A: Clone, R>(
    a: &ArrayD<A>,
    b: &ArrayD<A>,
    f: impl Fn(A, A) -> R,
) -> Result<ArrayD<R>, String> {
    // The common cases of a model's graph as plain slice loops: equal shapes, and a bias (or
    // scale) on the trailing axes, `[N, K] op [K]` either way round.
    if let (Some(sa), Some(sb)) = (a.as_slice(), b.as_slice()) {
        // `short` broadcasts along the leading axes of `long` (leading 1s of `short` dropped).
        let trailing = |long: &[usize], short: &[usize]| {
            let first = short.iter().position(|&d| d != 1).unwrap_or(short.len());
            let core = &short[first..];
            short.len() <= long.len() && long.ends_with(core) && !core.is_empty() && long != short
        };
        if a.shape() == b.shape() {
            let v = sa
                .iter()
                .zip(sb)
                .map(|(x, y)| f(x.clone(), y.clone()))
                .collect();
            return ArrayD::from_shape_vec(a.raw_dim(), v).map_err(|e| e.to_string());
        }
        if trailing(a.shape(), b.shape()) {
            let mut v = Vec::with_capacity(sa.len());
            for chunk in sa.chunks(sb.len()) {
                v.extend(chunk.iter().zip(sb).map(|(x, y)| f(x.clone(), y.clone())));
            }
            return ArrayD::from_shape_vec(a.raw_dim(), v).map_err(|e| e.to_string());
        }
        if trailing(b.shape(), a.shape()) {
            let mut v = Vec::with_capacity(sb.len());
            for chunk in sb.chunks(sa.len()) {
                v.extend(sa.iter().zip(chunk).map(|(x, y)| f(x.clone(), y.clone())));
            }
            return ArrayD::from_shape_vec(b.raw_dim(), v).map_err(|e| e.to_string());
        }
    }
    let shape = broadcast_shape(a.shape(), b.shape())?;
    let va = a.broadcast(shape.clone()).ok_or("broadcast failed")?;
    let vb = b.broadcast(shape).ok_or("broadcast failed")?;
    Ok(Zip::from(&va)
        .and(&vb)
        .map_collect(|x, y| f(x.clone(), y.clone())))
}

struct Binary(Arithmetic);

/// One arithmetic operation, fixed at compile time so that the element loops are specialised.
trait Combine {
    const OP: Arithmetic;
}

macro_rules! combiners {
    ($($name:ident),*) => {
        $(
            struct $name;
            impl Combine for $name {
                const OP: Arithmetic = Arithmetic::$name;
            }
        )*
    };
}
combiners!(Add, Sub, Mul, Div, Pow, Max, Min, Sum, Mean);

fn pair_with<C: Combine>(a: &Value, b: &Value) -> Result<Value, String> {
    let op = C::OP;
    Ok(match (a, b) {
        (Value::Float(x), Value::Float(y)) => {
            Value::Float(zip_with(x, y, |p, q| op.combine(p, q))?)
        }
        (Value::Double(x), Value::Double(y)) => {
            Value::Double(zip_with(x, y, |p, q| op.combine(p, q))?)
        }
        (Value::Int(x), Value::Int(y)) => {
            let r = zip_with(x, y, |p, q| op.combine_int(p, q))?;
            let mut out = ArrayD::zeros(r.raw_dim());
            for (o, v) in out.iter_mut().zip(r) {
                *o = v?;
            }
            Value::Int(out)
        }
        // Pow may raise a real to an integer power.
        (Value::Float(x), Value::Int(y)) if matches!(op, Arithmetic::Pow) => {
            Value::Float(zip_with(x, &y.mapv(|v| v as f32), |p, q| op.combine(p, q))?)
        }
        (Value::Double(x), Value::Int(y)) if matches!(op, Arithmetic::Pow) => {
            Value::Double(zip_with(x, &y.mapv(|v| v as f64), |p, q| op.combine(p, q))?)
        }
        _ => {
            return Err(format!(
                "inputs of different types: {} and {}",
                a.kind(),
                b.kind()
            ))
        }
    })
}

impl Binary {
    fn pair(&self, a: &Value, b: &Value) -> Result<Value, String> {
        match self.0 {
            Arithmetic::Add => pair_with::<Add>(a, b),
            Arithmetic::Sub => pair_with::<Sub>(a, b),
            Arithmetic::Mul => pair_with::<Mul>(a, b),
            Arithmetic::Div => pair_with::<Div>(a, b),
            Arithmetic::Pow => pair_with::<Pow>(a, b),
            Arithmetic::Max => pair_with::<Max>(a, b),
            Arithmetic::Min => pair_with::<Min>(a, b),
            Arithmetic::Sum => pair_with::<Sum>(a, b),
            Arithmetic::Mean => pair_with::<Mean>(a, b),
        }
    }
}

impl Operator for Binary {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let first = required(inputs, 0)?;
        let count = inputs.len();
        let mut acc = match inputs.len() {
            1 => first.clone(),
            _ => self.pair(first, required(inputs, 1)?)?,
        };
        for i in 2..count {
            acc = self.pair(&acc, required(inputs, i)?)?;
        }
        if matches!(self.0, Arithmetic::Mean) {
            let n = count as f64;
            acc = match acc {
                Value::Float(a) => Value::Float(a.mapv(|v| v / n as f32)),
                Value::Double(a) => Value::Double(a.mapv(|v| v / n)),
                other => return Err(format!("Mean of {}", other.kind())),
            };
        }
        Ok(vec![acc])
    }
}

/// The broadcasting operator `op_type`.
pub fn build(op_type: &str) -> Built {
    let op = match op_type {
        "Add" => Arithmetic::Add,
        "Sub" => Arithmetic::Sub,
        "Mul" => Arithmetic::Mul,
        "Div" => Arithmetic::Div,
        "Pow" => Arithmetic::Pow,
        "Max" => Arithmetic::Max,
        "Min" => Arithmetic::Min,
        "Sum" => Arithmetic::Sum,
        "Mean" => Arithmetic::Mean,
        _ => return Err(BuildError::Unsupported),
    };
    Ok(Box::new(Binary(op)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_broadcast_as_numpy_does() {
        assert_eq!(broadcast_shape(&[4, 1], &[3]).unwrap(), vec![4, 3]);
        assert_eq!(broadcast_shape(&[2, 3], &[2, 3]).unwrap(), vec![2, 3]);
        assert!(broadcast_shape(&[2, 3], &[4]).is_err());
    }
}
