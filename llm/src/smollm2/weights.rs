//! Loading the weights, Q4_1 matrices re-quantized to Q8_0.
//!
//! candle's CPU kernels have AVX2 dot products for Q4_0 and Q8_0 blocks but only a scalar
//! one for Q4_1, which made a 500-token prompt take tens of seconds on two cores. Q8_0
//! (32 values, one scale, 8-bit) holds every Q4_1 value (`d * q + m`, 4-bit `q`) to within
//! half a step of `max |x| / 127`, about a seventeenth of Q4_1's own step: the model is the
//! same to well within its quantization, at 1.06 bytes a weight (about 150 MB in all).

use std::io::{Cursor, Read, Seek};

use candle_core::quantized::{gguf_file, GgmlDType, QTensor};
use candle_core::Device;
use candle_transformers::models::quantized_llama::ModelWeights;

/// Reads the weights of `content` from `reader`, Q4_1 tensors as Q8_0.
pub(crate) fn load<R: Read + Seek>(
    content: gguf_file::Content,
    reader: &mut R,
) -> candle_core::Result<ModelWeights> {
    let device = Device::Cpu;
    let any_q4_1 = content
        .tensor_infos
        .values()
        .any(|info| info.ggml_dtype == GgmlDType::Q4_1);
    if !any_q4_1 {
        return ModelWeights::from_gguf(content, reader, &device);
    }
    let mut names: Vec<&String> = content.tensor_infos.keys().collect();
    names.sort();
    let mut tensors: Vec<(&str, QTensor)> = Vec::with_capacity(names.len());
    for name in names {
        let tensor = content.tensor(reader, name, &device)?;
        let tensor = if tensor.dtype() == GgmlDType::Q4_1 {
            QTensor::quantize(&tensor.dequantize(&device)?, GgmlDType::Q8_0)?
        } else {
            tensor
        };
        tensors.push((name.as_str(), tensor));
    }
    // The model's hyper-parameters only; the tokenizer is read elsewhere.
    let mut metadata: Vec<(&str, &gguf_file::Value)> = content
        .metadata
        .iter()
        .filter(|(key, _)| key.starts_with("llama.") || key.starts_with("general."))
        .map(|(key, value)| (key.as_str(), value))
        .collect();
    metadata.sort_by(|a, b| a.0.cmp(b.0));
    let refs: Vec<(&str, &QTensor)> = tensors.iter().map(|(n, t)| (*n, t)).collect();
    let mut buffer = Cursor::new(Vec::new());
    gguf_file::write(&mut buffer, &metadata, &refs)?;
    drop(tensors);
    buffer.set_position(0);
    let requantized = gguf_file::Content::read(&mut buffer)?;
    ModelWeights::from_gguf(requantized, &mut buffer, &device)
}
