//! Matrix products: MatMul (<https://onnx.ai/onnx/operators/onnx__MatMul.html>) on 2-D
//! operands (a 1-D operand is a row or column vector, as in NumPy), and Gemm
//! (<https://onnx.ai/onnx/operators/onnx__Gemm.html>): `alpha * A' B' + beta * C`.

use crate::learn::onnx::operator::{required, Built, NodeContext, Operator};
use crate::learn::onnx::value::{Real, Value};
use ndarray::{Array2, ArrayD, Ix2, LinalgScalar};

fn matrix<T: Clone>(a: &ArrayD<T>, as_row: bool) -> Result<ndarray::ArrayView2<'_, T>, String> {
    match a.ndim() {
        1 => {
            let n = a.len();
            let shape = if as_row { (1, n) } else { (n, 1) };
            a.view()
                .into_shape_with_order(shape)
                .map_err(|e| e.to_string())
        }
        2 => a
            .view()
            .into_dimensionality::<Ix2>()
            .map_err(|e| e.to_string()),
        n => Err(format!(
            "matrix products of {n}-dimensional tensors are not evaluated here"
        )),
    }
}

fn product<T: LinalgScalar>(a: &ArrayD<T>, b: &ArrayD<T>) -> Result<ArrayD<T>, String> {
    let (ma, mb) = (matrix(a, true)?, matrix(b, false)?);
    if ma.ncols() != mb.nrows() {
        return Err(format!(
            "shapes {:?} and {:?} do not multiply",
            a.shape(),
            b.shape()
        ));
    }
    let p = ma.dot(&mb);
    // NumPy drops the dimension a 1-D operand added.
    Ok(match (a.ndim(), b.ndim()) {
        (1, 1) => p.into_shape_with_order(vec![]).map_err(|e| e.to_string())?,
        (1, _) => p
            .into_shape_with_order(vec![mb.ncols()])
            .map_err(|e| e.to_string())?,
        (_, 1) => p
            .into_shape_with_order(vec![ma.nrows()])
            .map_err(|e| e.to_string())?,
        _ => p.into_dyn(),
    })
}

/// MatMul.
pub struct MatMul;

impl Operator for MatMul {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        Ok(vec![match (required(inputs, 0)?, required(inputs, 1)?) {
            (Value::Float(a), Value::Float(b)) => Value::Float(product(a, b)?),
            (Value::Double(a), Value::Double(b)) => Value::Double(product(a, b)?),
            (a, b) => return Err(format!("MatMul of {} and {}", a.kind(), b.kind())),
        }])
    }
}

/// Gemm.
pub struct Gemm {
    alpha: f64,
    beta: f64,
    trans_a: bool,
    trans_b: bool,
}

impl Gemm {
    /// From the node's attributes.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        Ok(Box::new(Gemm {
            alpha: f64::from(a.float_or("alpha", 1.0)),
            beta: f64::from(a.float_or("beta", 1.0)),
            trans_a: a.int_or("transA", 0) != 0,
            trans_b: a.int_or("transB", 0) != 0,
        }))
    }

    fn compute<T: Real + LinalgScalar>(
        &self,
        a: &ArrayD<T>,
        b: &ArrayD<T>,
        c: Option<&ArrayD<T>>,
    ) -> Result<ArrayD<T>, String> {
        let mut ma = matrix(a, true)?;
        let mut mb = matrix(b, true)?;
        if self.trans_a {
            ma = ma.reversed_axes();
        }
        if self.trans_b {
            mb = mb.reversed_axes();
        }
        if ma.ncols() != mb.nrows() {
            return Err(format!(
                "shapes {:?} and {:?} do not multiply",
                ma.shape(),
                mb.shape()
            ));
        }
        let mut out: Array2<T> = ma.dot(&mb);
        if self.alpha != 1.0 {
            let alpha = T::of(self.alpha);
            out.mapv_inplace(|v| v * alpha);
        }
        if let Some(c) = c {
            let shape = out.raw_dim();
            let view = c
                .broadcast(shape)
                .ok_or_else(|| format!("C of shape {:?} does not broadcast", c.shape()))?;
            let beta = T::of(self.beta);
            ndarray::Zip::from(&mut out)
                .and(&view)
                .for_each(|o, &v| *o = *o + beta * v);
        }
        Ok(out.into_dyn())
    }
}

impl Operator for Gemm {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let c = inputs.get(2).copied().flatten();
        Ok(vec![
            match (required(inputs, 0)?, required(inputs, 1)?, c) {
                (Value::Float(a), Value::Float(b), None) => Value::Float(self.compute(a, b, None)?),
                (Value::Float(a), Value::Float(b), Some(Value::Float(c))) => {
                    Value::Float(self.compute(a, b, Some(c))?)
                }
                (Value::Double(a), Value::Double(b), None) => {
                    Value::Double(self.compute(a, b, None)?)
                }
                (Value::Double(a), Value::Double(b), Some(Value::Double(c))) => {
                    Value::Double(self.compute(a, b, Some(c))?)
                }
                (a, b, _) => return Err(format!("Gemm of {} and {}", a.kind(), b.kind())),
            },
        ])
    }
}
