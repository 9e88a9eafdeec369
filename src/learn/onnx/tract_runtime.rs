//! tract, the fallback runtime: a model whose standard operators agvplan does not all evaluate
//! itself (a convolution, HardSwish, ...) runs in tract, a pure-Rust inference engine.

use super::OnnxOutput;
use ndarray::Array2;
use std::path::Path;
use tract_onnx::prelude::*;

/// A model planned by tract for inputs `[N, width]`.
pub struct TractModel {
    plan: Arc<TypedSimplePlan>,
    output: usize,
    /// How the output reads, resolved from its shape.
    pub reading: OnnxOutput,
}

impl TractModel {
    /// Loads `path` with its input fixed to `[N, width]` floats, reading the first
    /// floating-point output as `reading` says.
    pub fn load(path: &Path, width: usize, reading: OnnxOutput) -> Result<Self, String> {
        let plan = Self::plan_for(path, width).map_err(|e| format!("{e:#}"))?;
        let (output, reading) = Self::pick_output(&plan, reading)?;
        Ok(TractModel {
            plan,
            output,
            reading,
        })
    }

    fn plan_for(path: &Path, width: usize) -> TractResult<Arc<TypedSimplePlan>> {
        let model = tract_onnx::onnx().model_for_path(path)?;
        let n = model.sym("N");
        let model = model.with_input_fact(
            0,
            InferenceFact::dt_shape(f32::datum_type(), tvec![n.to_dim(), width.to_dim()]),
        )?;
        model.into_optimized()?.into_runnable()
    }

    fn pick_output(
        plan: &Arc<TypedSimplePlan>,
        reading: OnnxOutput,
    ) -> Result<(usize, OnnxOutput), String> {
        let model = plan.model();
        let outlets = model.output_outlets().map_err(|e| e.to_string())?;
        for (i, _) in outlets.iter().enumerate() {
            let fact = model.output_fact(i).map_err(|e| e.to_string())?;
            if !fact.datum_type.is_float() {
                continue;
            }
            let rank = fact.shape.rank();
            let width = fact.shape.get(1).and_then(|d| d.as_i64());
            return super::resolve_reading(reading, rank, width)
                .map(|r| (i, r))
                .map_err(|_| {
                    format!(
                        "output {i} has shape {:?}, which does not read as {reading:?} ([N], [N, 1] or [N, 2])",
                        fact.shape
                    )
                });
        }
        Err("the model has no floating-point output".into())
    }

    /// The output for `x`, flattened.
    pub fn run(&self, x: &Array2<f64>) -> Result<Vec<f64>, String> {
        let (rows, width) = x.dim();
        let data: Vec<f32> = x.iter().map(|&v| v as f32).collect();
        let input = Tensor::from_shape(&[rows, width], &data).map_err(|e| e.to_string())?;
        let out = self
            .plan
            .run(tvec![input.into()])
            .map_err(|e| format!("ONNX inference failed: {e}"))?;
        let t = out[self.output]
            .cast_to::<f64>()
            .map_err(|e| e.to_string())?
            .into_owned();
        let view = t.to_plain_array_view::<f64>().map_err(|e| e.to_string())?;
        Ok(view.iter().copied().collect())
    }
}
