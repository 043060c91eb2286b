//! Greedy decoding constrained to the answer's grammar.
//!
//! Each step: the bytes the grammar forces (the fixed keys and punctuation, the rest of a
//! tool's name once it is unique, a string's closing quote at its limit) are tokenized and
//! queued without asking the model; otherwise the queued tokens are fed in one forward
//! pass and the highest-logit token whose bytes keep the answer a valid prefix is taken
//! (special tokens never: the answer ends when the grammar says it is complete). If the
//! token budget runs out first, the answer is closed with the grammar's shortest
//! completion ([`Matcher::shortest_completion`]), so the text is always a complete answer.
//!
//! A repetition penalty (CTRL, Keskar et al. 2019; llama.cpp's `repeat_penalty`) keeps a
//! small model's free text from looping (SmolLM2-135M's reasons ran into repeated digits):
//! before each choice, the logits of the tokens the model chose among the last
//! [`REPEAT_LAST_N`] are divided by [`REPEAT_PENALTY`] (multiplied, when negative). Forced
//! tokens (keys, punctuation) are not counted.

use std::time::Instant;

use candle_core::{DType, Device, Tensor};
use candle_transformers::models::quantized_llama::ModelWeights;

use super::constrain::{Matcher, ToolGrammar};
use super::tokenizer::Tokenizer;
use crate::error::LlmError;

/// How many of the best tokens are sorted first; the rest only if none of them fits.
const SHORTLIST: usize = 256;

/// The repetition penalty: a chosen token's logit is divided by this (multiplied when
/// negative) while it is among the last [`REPEAT_LAST_N`] chosen (CTRL's 1.2).
pub const REPEAT_PENALTY: f32 = 1.2;

/// How many of the model's last chosen tokens the penalty counts (llama.cpp's default).
pub const REPEAT_LAST_N: usize = 64;

/// Applies [`REPEAT_PENALTY`] to the logits of the `recent` tokens, once each.
fn penalize_repeats(logits: &mut [f32], recent: &std::collections::VecDeque<u32>) {
    let mut seen: Vec<u32> = recent.iter().copied().collect();
    seen.sort_unstable();
    seen.dedup();
    for id in seen {
        if let Some(l) = logits.get_mut(id as usize) {
            *l = if *l > 0.0 {
                *l / REPEAT_PENALTY
            } else {
                *l * REPEAT_PENALTY
            };
        }
    }
}

/// A causal language model: feed tokens, read the next token's logits.
pub(crate) trait Forward {
    /// Feeds `ids` at positions `index_pos..` (0 starts afresh) and returns the logits
    /// after the last one.
    fn forward_ids(&mut self, ids: &[u32], index_pos: usize) -> Result<Vec<f32>, LlmError>;
}

fn model_error(e: candle_core::Error) -> LlmError {
    LlmError::Model(e.to_string())
}

impl Forward for ModelWeights {
    fn forward_ids(&mut self, ids: &[u32], index_pos: usize) -> Result<Vec<f32>, LlmError> {
        let input = Tensor::new(ids, &Device::Cpu)
            .and_then(|t| t.unsqueeze(0))
            .map_err(model_error)?;
        ModelWeights::forward(self, &input, index_pos)
            .and_then(|logits| logits.squeeze(0))
            .and_then(|logits| logits.to_dtype(DType::F32))
            .and_then(|logits| logits.to_vec1::<f32>())
            .map_err(model_error)
    }
}

/// How one answer was computed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DecodeStats {
    /// Prompt tokens.
    pub prompt_tokens: usize,
    /// Answer tokens the model chose.
    pub sampled_tokens: usize,
    /// Answer tokens the grammar forced.
    pub forced_tokens: usize,
    /// Tokens of the shortest completion appended when the budget ran out (0 otherwise).
    pub completion_tokens: usize,
    /// Forward passes.
    pub forward_calls: usize,
    /// Seconds of the first forward pass (the prompt and the forced start of the answer).
    pub prompt_secs: f64,
    /// Seconds of the other forward passes and the token choices.
    pub answer_secs: f64,
    /// Whether the budget ran out before the answer was complete.
    pub budget_exhausted: bool,
}

impl DecodeStats {
    /// All answer tokens.
    pub fn answer_tokens(&self) -> usize {
        self.sampled_tokens + self.forced_tokens + self.completion_tokens
    }
}

/// Decodes one answer to `prompt` of at most `budget` tokens.
pub(crate) fn generate<F: Forward>(
    model: &mut F,
    tokenizer: &Tokenizer,
    grammar: &ToolGrammar,
    prompt: &[u32],
    budget: usize,
) -> Result<(String, DecodeStats), LlmError> {
    let mut stats = DecodeStats {
        prompt_tokens: prompt.len(),
        ..DecodeStats::default()
    };
    let mut matcher = grammar.matcher();
    let mut answer: Vec<u8> = Vec::new();
    let mut pending: Vec<u32> = prompt.to_vec();
    let mut index_pos = 0;
    let mut used = 0;
    let mut recent = std::collections::VecDeque::with_capacity(REPEAT_LAST_N);
    while !matcher.is_complete() {
        let forced = matcher.forced();
        if let Ok(text) = std::str::from_utf8(&forced) {
            if !forced.is_empty() {
                let ids = tokenizer.encode_ordinary(text);
                if used + ids.len() > budget {
                    stats.budget_exhausted = true;
                    break;
                }
                if !matcher.push_bytes(&forced) {
                    return Err(LlmError::Model("the grammar refused its own bytes".into()));
                }
                answer.extend_from_slice(&forced);
                used += ids.len();
                stats.forced_tokens += ids.len();
                pending.extend(ids);
                continue;
            }
        }
        if used >= budget {
            stats.budget_exhausted = true;
            break;
        }
        let started = Instant::now();
        let mut logits = model.forward_ids(&pending, index_pos)?;
        penalize_repeats(&mut logits, &recent);
        index_pos += pending.len();
        pending.clear();
        stats.forward_calls += 1;
        let chosen = best_token(&logits, &matcher, tokenizer);
        let secs = started.elapsed().as_secs_f64();
        if stats.forward_calls == 1 {
            stats.prompt_secs = secs;
        } else {
            stats.answer_secs += secs;
        }
        let Some((id, next)) = chosen else {
            // No token fits (a vocabulary without some byte): close the answer.
            break;
        };
        matcher = next;
        answer.extend_from_slice(tokenizer.token_bytes(id).unwrap_or(&[]));
        pending.push(id);
        if recent.len() == REPEAT_LAST_N {
            recent.pop_front();
        }
        recent.push_back(id);
        used += 1;
        stats.sampled_tokens += 1;
    }
    if !matcher.is_complete() {
        let tail = matcher.shortest_completion();
        stats.completion_tokens = tokenizer
            .encode_ordinary(&String::from_utf8_lossy(&tail))
            .len();
        if !matcher.push_bytes(&tail) || !matcher.is_complete() {
            return Err(LlmError::Model(
                "the grammar cannot complete the answer".into(),
            ));
        }
        answer.extend(tail);
    }
    let text = String::from_utf8(answer)
        .map_err(|e| LlmError::Model(format!("the answer is not UTF-8: {e}")))?;
    Ok((text, stats))
}

/// The highest-logit token (lowest id on ties) whose bytes the matcher accepts, and the
/// matcher after it.
fn best_token<'g>(
    logits: &[f32],
    matcher: &Matcher<'g>,
    tokenizer: &Tokenizer,
) -> Option<(u32, Matcher<'g>)> {
    let fits = |id: u32| -> Option<(u32, Matcher<'g>)> {
        if tokenizer.is_special(id) {
            return None;
        }
        let bytes = tokenizer.token_bytes(id).filter(|b| !b.is_empty())?;
        let mut next = *matcher;
        next.push_bytes(bytes).then_some((id, next))
    };
    let by_logit = |a: &u32, b: &u32| {
        let la = logits
            .get(*a as usize)
            .copied()
            .unwrap_or(f32::NEG_INFINITY);
        let lb = logits
            .get(*b as usize)
            .copied()
            .unwrap_or(f32::NEG_INFINITY);
        lb.total_cmp(&la).then(a.cmp(b))
    };
    let count = u32::try_from(logits.len().min(tokenizer.vocab_size())).unwrap_or(u32::MAX);
    let mut order: Vec<u32> = (0..count).collect();
    if order.len() > SHORTLIST {
        order.select_nth_unstable_by(SHORTLIST, by_logit);
        let (head, tail) = order.split_at_mut(SHORTLIST);
        head.sort_unstable_by(by_logit);
        if let Some(found) = head.iter().find_map(|&id| fits(id)) {
            return Some(found);
        }
        tail.sort_unstable_by(by_logit);
        return tail.iter().find_map(|&id| fits(id));
    }
    order.sort_unstable_by(by_logit);
    order.into_iter().find_map(fits)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::smollm2::constrain::tests::check_shape;
    use crate::smollm2::fixtures::heroic_tools;
    use crate::smollm2::tokenizer::byte_to_char;

    /// Byte tokens, the specials, and a few words.
    fn tokenizer() -> Tokenizer {
        let mut tokens: Vec<String> = vec![
            "<|endoftext|>".into(),
            "<|im_start|>".into(),
            "<|im_end|>".into(),
        ];
        tokens.extend((0..=255u8).map(|b| byte_to_char(b).to_string()));
        let merges: Vec<String> = ["s c", "sc a", "sca n", "Ġ Ġ", "ĠĠ ĠĠ"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for m in &merges {
            tokens.push(m.replace(' ', ""));
        }
        Tokenizer::new(&tokens, &merges, &[0, 1, 2], 1, 2).unwrap()
    }

    /// Scores tokens by a fixed preference list (earlier is better), everything else by
    /// id; records what it was fed.
    struct Scripted {
        preferred: Vec<u32>,
        fed: Vec<(usize, usize)>,
        vocab: usize,
    }

    impl Forward for Scripted {
        fn forward_ids(&mut self, ids: &[u32], index_pos: usize) -> Result<Vec<f32>, LlmError> {
            self.fed.push((index_pos, ids.len()));
            let mut logits: Vec<f32> = (0..self.vocab).map(|i| -(i as f32) * 1e-3).collect();
            for (rank, &id) in self.preferred.iter().enumerate() {
                if let Some(l) = logits.get_mut(id as usize) {
                    *l = 1000.0 - rank as f32;
                }
            }
            Ok(logits)
        }
    }

    #[test]
    fn answers_are_valid_whatever_the_model_prefers() {
        let tok = tokenizer();
        let grammar = ToolGrammar::new(&heroic_tools()).unwrap();
        // The model loves the end token, then newlines, then "scan".
        let scan = tok.encode_ordinary("scan");
        assert_eq!(scan.len(), 1);
        let newline = tok.encode_ordinary("\n");
        let mut model = Scripted {
            preferred: vec![2, newline[0], scan[0]],
            fed: Vec::new(),
            vocab: tok.vocab_size(),
        };
        let prompt = tok.encode("<|im_start|>user\nhi<|im_end|>\n<|im_start|>assistant\n");
        let (text, stats) = generate(&mut model, &tok, &grammar, &prompt, 300).unwrap();
        assert!(
            text.starts_with(r#"{"tool": "scan_area", "args": {}, "reason": ""#),
            "{text}"
        );
        check_shape(&text, &heroic_tools()).unwrap();
        assert!(!stats.budget_exhausted);
        // The prompt and the forced start in one pass, fed at position 0.
        assert_eq!(
            model.fed.first(),
            Some(&(0, prompt.len() + tok.encode_ordinary("{\"tool\": \"").len()))
        );
        // Positions follow each other.
        let mut next = 0;
        for &(at, len) in &model.fed {
            assert_eq!(at, next);
            next = at + len;
        }
    }

    #[test]
    fn a_small_budget_still_closes_the_answer() {
        let tok = tokenizer();
        let grammar = ToolGrammar::new(&heroic_tools()).unwrap();
        let mut model = Scripted {
            preferred: vec![],
            fed: Vec::new(),
            vocab: tok.vocab_size(),
        };
        for budget in [0, 1, 5, 12, 20] {
            let (text, stats) = generate(&mut model, &tok, &grammar, &[1], budget).unwrap();
            check_shape(&text, &heroic_tools()).unwrap();
            assert!(stats.sampled_tokens + stats.forced_tokens <= budget);
        }
    }

    /// A model that prefers one letter, then another by a little: once the first has been
    /// chosen the penalty lets the close second through (penalised once per token, not per
    /// use: with both recent, the first leads again).
    #[test]
    fn a_repeated_token_gives_way_to_a_close_second() {
        struct Close {
            first: u32,
            second: u32,
            vocab: usize,
        }
        impl Forward for Close {
            fn forward_ids(&mut self, _: &[u32], _: usize) -> Result<Vec<f32>, LlmError> {
                let mut logits = vec![-50.0; self.vocab];
                logits[self.first as usize] = 10.0;
                logits[self.second as usize] = 9.0;
                Ok(logits)
            }
        }
        let tok = tokenizer();
        let grammar = ToolGrammar::new(&heroic_tools()).unwrap();
        // Neither letter starts a tool's name, so both are first chosen in free text.
        let (x, y) = (tok.encode_ordinary("x")[0], tok.encode_ordinary("y")[0]);
        let mut logits = vec![-50.0; tok.vocab_size()];
        logits[x as usize] = 10.0;
        logits[y as usize] = 9.0;
        let recent: std::collections::VecDeque<u32> = [x, x, x].into_iter().collect();
        penalize_repeats(&mut logits, &recent);
        assert!(
            (logits[x as usize] - 10.0 / REPEAT_PENALTY).abs() < 1e-5,
            "once per token"
        );
        assert!(logits[y as usize] > logits[x as usize]);
        let mut model = Close {
            first: x,
            second: y,
            vocab: tok.vocab_size(),
        };
        let (text, _) = generate(&mut model, &tok, &grammar, &[1], 120).unwrap();
        check_shape(&text, &heroic_tools()).unwrap();
        assert!(text.contains("\"xy"), "{text}");
    }

    #[test]
    fn same_prompt_same_answer() {
        let tok = tokenizer();
        let grammar = ToolGrammar::new(&heroic_tools()).unwrap();
        let run = || {
            let mut model = Scripted {
                preferred: vec![40, 41, 77],
                fed: Vec::new(),
                vocab: tok.vocab_size(),
            };
            generate(&mut model, &tok, &grammar, &[1, 2, 3], 100)
                .unwrap()
                .0
        };
        assert_eq!(run(), run());
    }
}
