//! Unary element-wise operators: Relu, Sigmoid, Tanh, Exp, Log, Neg, Abs, Sqrt, Reciprocal,
//! Floor, Ceil, Softplus, LeakyRelu, Elu, Selu, HardSigmoid, Clip
//! (<https://onnx.ai/onnx/operators/>, each under its name).

use crate::learn::onnx::operator::{required, BuildError, NodeContext, Operator};
use crate::learn::onnx::value::{onnx_real, Real, Value};

/// The function an element-wise operator applies.
#[derive(Debug, Clone, Copy)]
enum Function {
    Relu,
    Sigmoid,
    Tanh,
    Exp,
    Log,
    Neg,
    Abs,
    Sqrt,
    Reciprocal,
    Floor,
    Ceil,
    Softplus,
    LeakyRelu(f64),
    Elu(f64),
    Selu(f64, f64),
    HardSigmoid(f64, f64),
    /// Clip with its bounds as attributes (opset < 11); later opsets give them as inputs.
    Clip(Option<f64>, Option<f64>),
}

impl Function {
    /// Applies the function to every element; the variant is matched once, so each loop is
    /// specialised (and vectorised where it can be).
    fn apply_all<T: Real>(self, a: &ndarray::ArrayD<T>) -> ndarray::ArrayD<T> {
        use Function as F;
        // Each arm applies a constant variant, so the per-element match folds away.
        match self {
            F::Relu => map_contiguous(a, |v| F::Relu.apply(v)),
            F::Sigmoid => map_contiguous(a, |v| F::Sigmoid.apply(v)),
            F::Tanh => map_contiguous(a, |v| F::Tanh.apply(v)),
            F::Exp => map_contiguous(a, |v| F::Exp.apply(v)),
            F::Log => map_contiguous(a, |v| F::Log.apply(v)),
            F::Neg => map_contiguous(a, |v| F::Neg.apply(v)),
            F::Abs => map_contiguous(a, |v| F::Abs.apply(v)),
            F::Sqrt => map_contiguous(a, |v| F::Sqrt.apply(v)),
            F::Reciprocal => map_contiguous(a, |v| F::Reciprocal.apply(v)),
            F::Floor => map_contiguous(a, |v| F::Floor.apply(v)),
            F::Ceil => map_contiguous(a, |v| F::Ceil.apply(v)),
            F::Softplus => map_contiguous(a, |v| F::Softplus.apply(v)),
            F::LeakyRelu(x) => map_contiguous(a, |v| F::LeakyRelu(x).apply(v)),
            F::Elu(x) => map_contiguous(a, |v| F::Elu(x).apply(v)),
            F::Selu(x, y) => map_contiguous(a, |v| F::Selu(x, y).apply(v)),
            F::HardSigmoid(x, y) => map_contiguous(a, |v| F::HardSigmoid(x, y).apply(v)),
            F::Clip(lo, hi) => map_contiguous(a, |v| F::Clip(lo, hi).apply(v)),
        }
    }

    #[inline(always)]
    fn apply<T: Real>(self, x: T) -> T {
        let f = |v: f64| T::of(v);
        match self {
            Function::Relu => x.max(T::zero()),
            // Written as onnxruntime does, stable for large |x|.
            Function::Sigmoid => {
                if x >= T::zero() {
                    T::one() / (T::one() + (-x).exp())
                } else {
                    let e = x.exp();
                    e / (T::one() + e)
                }
            }
            Function::Tanh => x.tanh(),
            Function::Exp => x.exp(),
            Function::Log => x.ln(),
            Function::Neg => -x,
            Function::Abs => x.abs(),
            Function::Sqrt => x.sqrt(),
            Function::Reciprocal => x.recip(),
            Function::Floor => x.floor(),
            Function::Ceil => x.ceil(),
            Function::Softplus => x.exp().ln_1p(),
            Function::LeakyRelu(alpha) => {
                if x < T::zero() {
                    f(alpha) * x
                } else {
                    x
                }
            }
            Function::Elu(alpha) => {
                if x < T::zero() {
                    f(alpha) * x.exp_m1()
                } else {
                    x
                }
            }
            Function::Selu(alpha, gamma) => {
                if x <= T::zero() {
                    f(gamma) * (f(alpha) * x.exp() - f(alpha))
                } else {
                    f(gamma) * x
                }
            }
            Function::HardSigmoid(alpha, beta) => {
                (f(alpha) * x + f(beta)).max(T::zero()).min(T::one())
            }
            Function::Clip(lo, hi) => {
                let mut v = x;
                if let Some(lo) = lo {
                    v = v.max(f(lo));
                }
                if let Some(hi) = hi {
                    v = v.min(f(hi));
                }
                v
            }
        }
    }
}

/// `f` on every element, as a plain loop over the data when it is contiguous.
fn map_contiguous<T: Real>(a: &ndarray::ArrayD<T>, f: impl Fn(T) -> T) -> ndarray::ArrayD<T> {
    match a.as_slice() {
        Some(s) => {
            let v: Vec<T> = s.iter().map(|&x| f(x)).collect();
            ndarray::ArrayD::from_shape_vec(a.raw_dim(), v).expect("same length")
        }
        None => a.mapv(f),
    }
}

struct Elementwise {
    function: Function,
    /// Clip from opset 11: bounds as inputs 1 and 2.
    bounds_from_inputs: bool,
}

fn scalar(v: Option<&Value>) -> Result<Option<f64>, String> {
    match v {
        None => Ok(None),
        Some(v) => {
            let a = v.to_f64()?;
            a.iter()
                .next()
                .copied()
                .map(Some)
                .ok_or_else(|| "an empty bound".to_string())
        }
    }
}

impl Operator for Elementwise {
    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let mut function = self.function;
        if self.bounds_from_inputs {
            function = Function::Clip(
                scalar(inputs.get(1).copied().flatten())?,
                scalar(inputs.get(2).copied().flatten())?,
            );
        }
        let x = required(inputs, 0)?;
        Ok(vec![onnx_real!(x, a => function.apply_all(a))?])
    }
}

/// The element-wise operator `op_type`, if it is one.
pub fn build(op_type: &str, node: &NodeContext) -> Result<Option<Box<dyn Operator>>, BuildError> {
    let a = &node.attributes;
    let alpha = |d: f32| f64::from(a.float_or("alpha", d));
    let function = match op_type {
        "Relu" => Function::Relu,
        "Sigmoid" => Function::Sigmoid,
        "Tanh" => Function::Tanh,
        "Exp" => Function::Exp,
        "Log" => Function::Log,
        "Neg" => Function::Neg,
        "Abs" => Function::Abs,
        "Sqrt" => Function::Sqrt,
        "Reciprocal" => Function::Reciprocal,
        "Floor" => Function::Floor,
        "Ceil" => Function::Ceil,
        "Softplus" => Function::Softplus,
        "LeakyRelu" => Function::LeakyRelu(alpha(0.01)),
        "Elu" => Function::Elu(alpha(1.0)),
        "Selu" => Function::Selu(
            alpha(1.673_263_2),
            f64::from(a.float_or("gamma", 1.050_701)),
        ),
        "HardSigmoid" => Function::HardSigmoid(alpha(0.2), f64::from(a.float_or("beta", 0.5))),
        "Clip" => {
            let bound = |name: &str| a.has(name).then(|| f64::from(a.float_or(name, 0.0)));
            Function::Clip(bound("min"), bound("max"))
        }
        _ => return Ok(None),
    };
    Ok(Some(Box::new(Elementwise {
        function,
        bounds_from_inputs: op_type == "Clip" && node.opset >= 11,
    })))
}
