//! TreeEnsembleRegressor
//! (<https://onnx.ai/onnx/operators/onnx_aionnxml_TreeEnsembleRegressor.html>): each target
//! is the aggregate (SUM, AVERAGE, MIN, MAX) of its leaf weights plus `base_values`, then
//! `post_transform`. With one target only PROBIT applies, as in onnxruntime.

use super::super::attributes::Attributes;
use super::super::operator::{required, BuildError, Built, NodeContext, Operator};
use super::super::value::Value;
use super::post_transform::{probit, PostTransform};
use super::tree_ensemble::{Aggregate, Scores, TreeEnsemble};
use ndarray::Array2;
use std::sync::OnceLock;
use tract_onnx::pb::NodeProto;

/// TreeEnsembleRegressor.
pub struct TreeEnsembleRegressor {
    node: NodeProto,
    single: TreeEnsemble<f32>,
    double: OnceLock<Result<TreeEnsemble<f64>, String>>,
    targets: usize,
    base_values: Vec<f64>,
    transform: PostTransform,
}

impl TreeEnsembleRegressor {
    /// Checks and lays out the ensemble.
    pub fn build(node: &NodeContext) -> Built {
        let a = &node.attributes;
        let targets = a.int_or("n_targets", 1);
        if !(1..=1 << 16).contains(&targets) {
            return Err(BuildError::Invalid(format!("n_targets {targets}")));
        }
        let aggregate = Aggregate::parse(&a.string_or("aggregate_function", "SUM"))?;
        Ok(Box::new(TreeEnsembleRegressor {
            node: a.node().clone(),
            single: TreeEnsemble::<f32>::build(a, "target", targets as usize, aggregate)?,
            double: OnceLock::new(),
            targets: targets as usize,
            base_values: a.reals("base_values")?,
            transform: PostTransform::parse(&a.string_or("post_transform", "NONE"))?,
        }))
    }

    fn outputs(&self, s: Scores, rows: usize, trees: usize, aggregate: Aggregate) -> Vec<Value> {
        let n = self.targets;
        let mut z = Array2::<f32>::zeros((rows, n));
        let use_base = self.base_values.len() == n;
        let origin = if self.base_values.len() == 1 {
            self.base_values[0]
        } else {
            0.0
        };
        for r in 0..rows {
            let mut row: Vec<f32> = (0..n)
                .map(|j| {
                    let (v, has) = (s.value[r * n + j], s.has[r * n + j]);
                    let v = match aggregate {
                        Aggregate::Average => v / trees as f64,
                        Aggregate::Sum => v,
                        Aggregate::Min | Aggregate::Max if has => v,
                        Aggregate::Min | Aggregate::Max => 0.0,
                    };
                    let base = if n == 1 {
                        origin
                    } else if use_base {
                        self.base_values[j]
                    } else {
                        0.0
                    };
                    (v + base) as f32
                })
                .collect();
            if n == 1 {
                if self.transform == PostTransform::Probit {
                    row[0] = probit(row[0]);
                }
            } else {
                self.transform.apply_row(&mut row);
            }
            for (j, v) in row.into_iter().enumerate() {
                z[[r, j]] = v;
            }
        }
        vec![Value::Float(z.into_dyn())]
    }
}

impl Operator for TreeEnsembleRegressor {
    fn preferred_rows(&self) -> Option<usize> {
        Some(super::tree_ensemble::BLOCK_ROWS)
    }

    fn run(&self, inputs: &[Option<&Value>]) -> Result<Vec<Value>, String> {
        let (scores, rows, trees, aggregate) = match required(inputs, 0)? {
            Value::Float(a) => {
                let (s, r) = self.single.score_tensor(a)?;
                (s, r, self.single.trees(), self.single.aggregate())
            }
            other => {
                let x = other.to_f64()?;
                let e = self
                    .double
                    .get_or_init(|| {
                        let a = Attributes::of(&self.node);
                        let aggregate =
                            Aggregate::parse(&a.string_or("aggregate_function", "SUM"))?;
                        TreeEnsemble::<f64>::build(&a, "target", self.targets, aggregate)
                    })
                    .as_ref()
                    .map_err(|e| e.clone())?;
                let (s, r) = e.score_tensor(&x)?;
                (s, r, e.trees(), e.aggregate())
            }
        };
        Ok(self.outputs(scores, rows, trees, aggregate))
    }
}
