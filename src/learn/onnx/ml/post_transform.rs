//! The `post_transform` of the ONNX-ML classifiers and regressors: NONE, LOGISTIC, SOFTMAX,
//! SOFTMAX_ZERO, PROBIT, computed in single precision with onnxruntime's formulas
//! (`onnxruntime/core/providers/cpu/ml/ml_common.h`), since the specification names them
//! without formulas.

/// A post transform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PostTransform {
    /// The scores as they are.
    None,
    /// `1 / (1 + e^-s)` per score.
    Logistic,
    /// Softmax over the row.
    Softmax,
    /// Softmax over the row's non-zero scores (zeros stay near zero).
    SoftmaxZero,
    /// `sqrt(2) erfinv(2 s - 1)` per score.
    Probit,
}

impl PostTransform {
    /// From the `post_transform` attribute.
    pub fn parse(name: &str) -> Result<Self, String> {
        Ok(match name {
            "NONE" | "" => Self::None,
            "LOGISTIC" => Self::Logistic,
            "SOFTMAX" => Self::Softmax,
            "SOFTMAX_ZERO" => Self::SoftmaxZero,
            "PROBIT" => Self::Probit,
            other => return Err(format!("post_transform {other:?} is not one of NONE, LOGISTIC, SOFTMAX, SOFTMAX_ZERO, PROBIT")),
        })
    }

    /// Applies the transform to a row of two or more scores.
    pub fn apply_row(self, scores: &mut [f32]) {
        match self {
            Self::None => {}
            Self::Logistic => scores.iter_mut().for_each(|s| *s = logistic(*s)),
            Self::Probit => scores.iter_mut().for_each(|s| *s = probit(*s)),
            Self::Softmax => {
                let max = scores.iter().copied().fold(-f32::MAX, f32::max);
                let mut sum = 0.0f32;
                for s in scores.iter_mut() {
                    *s = (*s - max).exp();
                    sum += *s;
                }
                scores.iter_mut().for_each(|s| *s /= sum);
            }
            Self::SoftmaxZero => {
                let max = scores.iter().copied().fold(-f32::MAX, f32::max);
                let exp_neg_max = (-max).exp();
                let mut sum = 0.0f32;
                for s in scores.iter_mut() {
                    if *s > 1e-7 || *s < -1e-7 {
                        *s = (*s - max).exp();
                        sum += *s;
                    } else {
                        *s *= exp_neg_max;
                    }
                }
                scores.iter_mut().for_each(|s| *s /= sum);
            }
        }
    }
}

/// The logistic function as onnxruntime writes it (stable for large |s|).
pub fn logistic(s: f32) -> f32 {
    let v = 1.0 / (1.0 + (-s.abs()).exp());
    if s < 0.0 {
        1.0 - v
    } else {
        v
    }
}

/// Winitzki's approximation of the inverse error function, which onnxruntime uses.
fn erf_inv(x: f32) -> f32 {
    let sign = if x < 0.0 { -1.0 } else { 1.0 };
    let x = (1.0 - x) * (1.0 + x);
    let log = x.ln();
    let v = 2.0 / (std::f32::consts::PI * 0.147) + 0.5 * log;
    let v2 = 1.0 / 0.147 * log;
    let v3 = -v + (v * v - v2).sqrt();
    sign * v3.sqrt()
}

/// The probit of `s`.
pub fn probit(s: f32) -> f32 {
    std::f32::consts::SQRT_2 * erf_inv(2.0 * s - 1.0)
}

/// How a binary model that scores one class writes its two columns (onnxruntime's
/// `add_second_class`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SecondClass {
    /// Weights all positive (probabilities): `[1 - s, s]`.
    Complement,
    /// Mixed weights (margins): `[logistic(-s), logistic(s)]` under LOGISTIC, else `[-s, s]`.
    Opposite,
}

/// The two columns of a binary score `s`.
pub fn binary_columns(s: f32, second: SecondClass, transform: PostTransform) -> [f32; 2] {
    match (second, transform) {
        (_, PostTransform::Probit) => [probit(s), 0.0],
        (SecondClass::Complement, _) => [1.0 - s, s],
        (SecondClass::Opposite, PostTransform::Logistic) => [logistic(-s), logistic(s)],
        (SecondClass::Opposite, _) => [-s, s],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transforms_give_probabilities() {
        assert!((logistic(0.0) - 0.5).abs() < 1e-7);
        assert!((logistic(-3.0) + logistic(3.0) - 1.0).abs() < 1e-6);
        let mut row = [1.0f32, 2.0, 3.0];
        PostTransform::Softmax.apply_row(&mut row);
        assert!((row.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        // probit(0.975) is 1.96 to the approximation's 2e-3.
        assert!((probit(0.975) - 1.96).abs() < 5e-3, "{}", probit(0.975));
    }
}
