//! Byte-level BPE (GPT-2 style) built from a GGUF file's tokenizer metadata.
//!
//! Encoding: special (control) tokens such as `<|im_start|>` are cut out first and map to
//! their single ids ([`Tokenizer::encode`]; [`Tokenizer::encode_ordinary`] treats them as
//! text); the rest is pre-tokenized the way SmolLM2's tokenizer does (GGUF `pre = smollm`):
//! every numeric character on its own, then GPT-2's split
//! `'s|'t|'re|'ve|'m|'ll|'d| ?\p{L}+| ?\p{N}+| ?[^\s\p{L}\p{N}]+|\s+(?!\S)|\s+`,
//! hand-written over `char` classes (`char::is_alphabetic` stands for `\p{L}`, which agree
//! on everything but a few combining marks). Each piece's bytes are mapped to GPT-2's
//! printable byte alphabet and merged by rank, lowest first.
//!
//! Decoding maps each token's characters back to bytes and assembles UTF-8 across tokens
//! (a character may be split between two tokens).

use std::collections::HashMap;

use candle_core::quantized::gguf_file;

use crate::error::LlmError;

/// GGUF's token type of a control token (`tokenizer.ggml.token_type`).
const TOKEN_TYPE_CONTROL: i32 = 3;
/// GGUF's token type of a user-defined token, also matched as one piece.
const TOKEN_TYPE_USER_DEFINED: i32 = 4;

/// A byte-level BPE tokenizer.
#[derive(Clone, Debug)]
pub struct Tokenizer {
    /// Each token's raw bytes, by id.
    token_bytes: Vec<Vec<u8>>,
    /// Whether a token is special (control or user-defined): never produced from text by
    /// [`Tokenizer::encode_ordinary`], never chosen by constrained decoding.
    special: Vec<bool>,
    /// The id of each byte's single-character token, where the vocabulary has one.
    byte_ids: [Option<u32>; 256],
    /// `(left, right)` → `(rank, merged id)`.
    merges: HashMap<(u32, u32), (u32, u32)>,
    /// Special tokens' texts and ids, longest text first.
    specials: Vec<(String, u32)>,
    /// Beginning-of-sequence id.
    bos_id: u32,
    /// End-of-sequence id.
    eos_id: u32,
}

impl Tokenizer {
    /// Builds a tokenizer from its vocabulary (token texts in GPT-2's byte alphabet, by
    /// id), its merges (`"left right"`, by rank), the ids of its special tokens, and the
    /// begin/end ids. Fails when an id is out of range; merges naming unknown tokens are
    /// skipped, and so are bytes of the text that have no single-byte token (the way
    /// Hugging Face's BPE without an unknown token drops them).
    pub fn new(
        tokens: &[String],
        merges: &[String],
        special_ids: &[u32],
        bos_id: u32,
        eos_id: u32,
    ) -> Result<Self, LlmError> {
        let count = tokens.len();
        let in_range = |id: u32| usize::try_from(id).is_ok_and(|i| i < count);
        if let Some(bad) = [bos_id, eos_id]
            .iter()
            .chain(special_ids)
            .find(|id| !in_range(**id))
        {
            return Err(LlmError::Model(format!(
                "tokenizer: token id {bad} out of a vocabulary of {count}"
            )));
        }
        let char_to_byte = char_to_byte_map();
        let mut ids: HashMap<&str, u32> = HashMap::with_capacity(count);
        let mut special = vec![false; count];
        for &id in special_ids {
            if let Some(slot) = special.get_mut(id as usize) {
                *slot = true;
            }
        }
        let mut token_bytes = Vec::with_capacity(count);
        for (id, (text, is_special)) in tokens.iter().zip(&special).enumerate() {
            let id = u32::try_from(id)
                .map_err(|_| LlmError::Model("tokenizer: vocabulary too large".into()))?;
            ids.entry(text.as_str()).or_insert(id);
            token_bytes.push(if *is_special {
                text.as_bytes().to_vec()
            } else {
                text_to_bytes(text, &char_to_byte)
            });
        }

        // SmolLM2 lacks a few: control bytes (0x04, 0x06, 0x13, 0x14, 0x16, 0x1d) and bytes
        // no UTF-8 text has (0xc0, 0xc1, 0xf5..) or almost none (0xf1, 0xf2, planes 4-11).
        let mut byte_ids = [None; 256];
        for (byte, slot) in byte_ids.iter_mut().enumerate() {
            let ch = byte_to_char(byte as u8);
            let mut buf = [0u8; 4];
            let key: &str = ch.encode_utf8(&mut buf);
            *slot = ids.get(key).copied();
        }

        let mut merge_map = HashMap::with_capacity(merges.len());
        for (rank, line) in merges.iter().enumerate() {
            let Some((left, right)) = line.split_once(' ') else {
                continue;
            };
            let merged = format!("{left}{right}");
            if let (Some(&l), Some(&r), Some(&m)) =
                (ids.get(left), ids.get(right), ids.get(merged.as_str()))
            {
                let rank = u32::try_from(rank).unwrap_or(u32::MAX);
                merge_map.entry((l, r)).or_insert((rank, m));
            }
        }

        let mut specials: Vec<(String, u32)> = special_ids
            .iter()
            .filter_map(|&id| tokens.get(id as usize).map(|t| (t.clone(), id)))
            .filter(|(t, _)| !t.is_empty())
            .collect();
        specials.sort_by(|a, b| b.0.len().cmp(&a.0.len()).then(a.1.cmp(&b.1)));
        specials.dedup();

        Ok(Self {
            token_bytes,
            special,
            byte_ids,
            merges: merge_map,
            specials,
            bos_id,
            eos_id,
        })
    }

    /// Builds the tokenizer a GGUF file describes (`tokenizer.ggml.model = gpt2`).
    pub fn from_gguf(content: &gguf_file::Content) -> Result<Self, LlmError> {
        let md = &content.metadata;
        let get = |key: &str| {
            md.get(key)
                .ok_or_else(|| LlmError::Model(format!("tokenizer: GGUF lacks {key}")))
        };
        let bad = |key: &str, e: candle_core::Error| {
            LlmError::Model(format!("tokenizer: GGUF {key}: {e}"))
        };
        if let Some(kind) = md.get("tokenizer.ggml.model") {
            let kind = kind
                .to_string()
                .map_err(|e| bad("tokenizer.ggml.model", e))?;
            if kind != "gpt2" {
                return Err(LlmError::Model(format!(
                    "tokenizer: model `{kind}` is not byte-level BPE (gpt2)"
                )));
            }
        }
        let strings = |key: &str| -> Result<Vec<String>, LlmError> {
            get(key)?
                .to_vec()
                .map_err(|e| bad(key, e))?
                .iter()
                .map(|v| v.to_string().cloned().map_err(|e| bad(key, e)))
                .collect()
        };
        let tokens = strings("tokenizer.ggml.tokens")?;
        let merges = strings("tokenizer.ggml.merges")?;
        let mut special_ids = Vec::new();
        if let Some(types) = md.get("tokenizer.ggml.token_type") {
            let types = types
                .to_vec()
                .map_err(|e| bad("tokenizer.ggml.token_type", e))?;
            for (id, kind) in types.iter().enumerate() {
                let kind = kind
                    .to_i32()
                    .map_err(|e| bad("tokenizer.ggml.token_type", e))?;
                if kind == TOKEN_TYPE_CONTROL || kind == TOKEN_TYPE_USER_DEFINED {
                    special_ids.push(u32::try_from(id).unwrap_or(u32::MAX));
                }
            }
        }
        let id =
            |key: &str| -> Result<u32, LlmError> { get(key)?.to_u32().map_err(|e| bad(key, e)) };
        let bos_id = id("tokenizer.ggml.bos_token_id")?;
        let eos_id = id("tokenizer.ggml.eos_token_id")?;
        Self::new(&tokens, &merges, &special_ids, bos_id, eos_id)
    }

    /// How many tokens the vocabulary has.
    pub fn vocab_size(&self) -> usize {
        self.token_bytes.len()
    }

    /// The beginning-of-sequence id.
    pub fn bos_id(&self) -> u32 {
        self.bos_id
    }

    /// The end-of-sequence id.
    pub fn eos_id(&self) -> u32 {
        self.eos_id
    }

    /// The id of a special token's text (`<|im_start|>`), if it is one.
    pub fn special_id(&self, text: &str) -> Option<u32> {
        self.specials
            .iter()
            .find(|(t, _)| t == text)
            .map(|(_, id)| *id)
    }

    /// Whether a token is special (control or user-defined).
    pub fn is_special(&self, id: u32) -> bool {
        self.special.get(id as usize).copied().unwrap_or(false)
    }

    /// A token's raw bytes (a special token's are its text); `None` for an unknown id.
    pub fn token_bytes(&self, id: u32) -> Option<&[u8]> {
        self.token_bytes.get(id as usize).map(Vec::as_slice)
    }

    /// Encodes text, special tokens' texts (`<|im_start|>`) becoming their single ids.
    pub fn encode(&self, text: &str) -> Vec<u32> {
        let mut ids = Vec::new();
        let mut rest = text;
        while !rest.is_empty() {
            match self.next_special(rest) {
                Some((at, len, id)) => {
                    let (before, after) = rest.split_at(at);
                    self.encode_into(before, &mut ids);
                    ids.push(id);
                    rest = after.get(len..).unwrap_or("");
                }
                None => {
                    self.encode_into(rest, &mut ids);
                    rest = "";
                }
            }
        }
        ids
    }

    /// Encodes text as text only: special tokens' texts are split like any other.
    pub fn encode_ordinary(&self, text: &str) -> Vec<u32> {
        let mut ids = Vec::new();
        self.encode_into(text, &mut ids);
        ids
    }

    /// Decodes ids into text; bytes that are not valid UTF-8 (a character cut off at
    /// either end) become U+FFFD. Unknown ids are skipped.
    pub fn decode(&self, ids: &[u32]) -> String {
        let bytes: Vec<u8> = ids
            .iter()
            .filter_map(|&id| self.token_bytes(id))
            .flatten()
            .copied()
            .collect();
        String::from_utf8_lossy(&bytes).into_owned()
    }

    /// The earliest special token in `text`: its byte offset, length and id.
    fn next_special(&self, text: &str) -> Option<(usize, usize, u32)> {
        let mut best: Option<(usize, usize, u32)> = None;
        for (special, id) in &self.specials {
            if let Some(at) = text.find(special.as_str()) {
                // Longest first, so a strictly earlier start is needed to replace.
                if best.is_none_or(|(b, _, _)| at < b) {
                    best = Some((at, special.len(), *id));
                }
            }
        }
        best
    }

    fn encode_into(&self, text: &str, ids: &mut Vec<u32>) {
        for piece in pre_tokenize(text) {
            self.bpe(piece.as_bytes(), ids);
        }
    }

    /// Merges one piece's bytes, lowest rank first (leftmost on ties).
    fn bpe(&self, bytes: &[u8], ids: &mut Vec<u32>) {
        let mut symbols: Vec<u32> = bytes
            .iter()
            .filter_map(|&b| self.byte_ids.get(usize::from(b)).copied().flatten())
            .collect();
        loop {
            let best = symbols
                .windows(2)
                .enumerate()
                .filter_map(|(at, pair)| match pair {
                    [l, r] => self.merges.get(&(*l, *r)).map(|&(rank, m)| (rank, at, m)),
                    _ => None,
                })
                .min_by_key(|&(rank, at, _)| (rank, at));
            let Some((_, at, merged)) = best else {
                break;
            };
            if let Some(slot) = symbols.get_mut(at) {
                *slot = merged;
            }
            symbols.remove(at + 1);
        }
        ids.extend(symbols);
    }
}

/// SmolLM2's pre-tokenizer: numeric characters one by one, then GPT-2's split of the rest.
pub fn pre_tokenize(text: &str) -> Vec<&str> {
    let mut pieces = Vec::new();
    let mut start = 0;
    for (at, ch) in text.char_indices() {
        if ch.is_numeric() {
            if let Some(before) = text.get(start..at) {
                split_gpt2(before, &mut pieces);
            }
            let end = at + ch.len_utf8();
            if let Some(digit) = text.get(at..end) {
                pieces.push(digit);
            }
            start = end;
        }
    }
    if let Some(rest) = text.get(start..) {
        split_gpt2(rest, &mut pieces);
    }
    pieces
}

fn is_letter(c: char) -> bool {
    c.is_alphabetic()
}

fn is_number(c: char) -> bool {
    c.is_numeric()
}

fn is_other(c: char) -> bool {
    !c.is_whitespace() && !is_letter(c) && !is_number(c)
}

/// GPT-2's regex split, by hand.
fn split_gpt2<'a>(text: &'a str, pieces: &mut Vec<&'a str>) {
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let offset = |k: usize| chars.get(k).map_or(text.len(), |&(at, _)| at);
    let class_run = |from: usize, class: fn(char) -> bool| {
        from + chars
            .get(from..)
            .unwrap_or(&[])
            .iter()
            .take_while(|(_, c)| class(*c))
            .count()
    };
    let mut i = 0;
    while let Some(&(_, c)) = chars.get(i) {
        let next = chars.get(i + 1).map(|&(_, c)| c);
        let after_next = chars.get(i + 2).map(|&(_, c)| c);
        let end = if c == '\'' && contraction_len(next, after_next) > 0 {
            i + 1 + contraction_len(next, after_next)
        } else if c == ' ' && next.is_some_and(is_letter) {
            class_run(i + 1, is_letter)
        } else if c == ' ' && next.is_some_and(is_number) {
            class_run(i + 1, is_number)
        } else if c == ' ' && next.is_some_and(is_other) {
            class_run(i + 1, is_other)
        } else if is_letter(c) {
            class_run(i, is_letter)
        } else if is_number(c) {
            class_run(i, is_number)
        } else if is_other(c) {
            class_run(i, is_other)
        } else {
            // `\s+(?!\S)`: the whole run at the end, else all but its last character
            // (which then leads the next piece); a lone one is `\s+`.
            let run_end = class_run(i, char::is_whitespace);
            if run_end == chars.len() || run_end - i == 1 {
                run_end
            } else {
                run_end - 1
            }
        };
        if let Some(piece) = text.get(offset(i)..offset(end)) {
            pieces.push(piece);
        }
        i = end.max(i + 1);
    }
}

/// The length after the apostrophe of `'s|'t|'re|'ve|'m|'ll|'d`, or 0.
fn contraction_len(next: Option<char>, after_next: Option<char>) -> usize {
    match (next, after_next) {
        (Some('r'), Some('e')) | (Some('v'), Some('e')) | (Some('l'), Some('l')) => 2,
        (Some('s' | 't' | 'm' | 'd'), _) => 1,
        _ => 0,
    }
}

/// GPT-2's map from a byte to a printable character: printable Latin-1 bytes stand for
/// themselves, the others (controls, space, DEL, NBSP, soft hyphen) for U+0100 on, in order.
pub fn byte_to_char(byte: u8) -> char {
    let printable = |b: u8| matches!(b, b'!'..=b'~' | 0xA1..=0xAC | 0xAE..=0xFF);
    if printable(byte) {
        char::from(byte)
    } else {
        let rank = (0..byte).filter(|&b| !printable(b)).count() as u32;
        char::from_u32(256 + rank).unwrap_or(char::REPLACEMENT_CHARACTER)
    }
}

fn char_to_byte_map() -> HashMap<char, u8> {
    (0..=255u8).map(|b| (byte_to_char(b), b)).collect()
}

/// A token's text back to bytes; a character outside the byte alphabet keeps its UTF-8.
fn text_to_bytes(text: &str, map: &HashMap<char, u8>) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(text.len());
    for ch in text.chars() {
        match map.get(&ch) {
            Some(&b) => bytes.push(b),
            None => {
                let mut buf = [0u8; 4];
                bytes.extend_from_slice(ch.encode_utf8(&mut buf).as_bytes());
            }
        }
    }
    bytes
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// All 256 byte tokens, three specials, and merges for "he", "hel", "hello", " w",
    /// " wo", "ll".
    fn synthetic() -> Tokenizer {
        let mut tokens: Vec<String> = vec![
            "<|endoftext|>".into(),
            "<|im_start|>".into(),
            "<|im_end|>".into(),
        ];
        tokens.extend((0..=255u8).map(|b| byte_to_char(b).to_string()));
        let merges: Vec<String> = ["h e", "l l", "he ll", "hell o", "Ġ w", "Ġw o"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for m in &merges {
            tokens.push(m.replace(' ', ""));
        }
        Tokenizer::new(&tokens, &merges, &[0, 1, 2], 1, 2).unwrap()
    }

    #[test]
    fn byte_map_is_gpt2s() {
        assert_eq!(byte_to_char(b'a'), 'a');
        assert_eq!(byte_to_char(b' '), 'Ġ');
        assert_eq!(byte_to_char(b'\n'), 'Ċ');
        assert_eq!(byte_to_char(0), 'Ā');
        assert_eq!(byte_to_char(0xAD), 'Ń');
        let all: std::collections::HashSet<char> = (0..=255u8).map(byte_to_char).collect();
        assert_eq!(all.len(), 256);
    }

    #[test]
    fn pre_tokenizer_splits_like_gpt2_with_single_digits() {
        assert_eq!(
            pre_tokenize("Hello world, it's 2024!"),
            vec!["Hello", " world", ",", " it", "'s", " ", "2", "0", "2", "4", "!"]
        );
        assert_eq!(
            pre_tokenize("a  b\n\nc  "),
            vec!["a", " ", " b", "\n", "\n", "c", "  "]
        );
        assert_eq!(pre_tokenize(" \na"), vec![" ", "\n", "a"]);
        assert_eq!(
            pre_tokenize("{\"x\": -1.5}"),
            vec!["{\"", "x", "\":", " -", "1", ".", "5", "}"]
        );
        assert_eq!(
            pre_tokenize("we'll they're"),
            vec!["we", "'ll", " they", "'re"]
        );
        assert_eq!(pre_tokenize(""), Vec::<&str>::new());
    }

    #[test]
    fn merges_apply_by_rank() {
        let t = synthetic();
        let ids = t.encode("hello world");
        let texts: Vec<String> = ids.iter().map(|&i| t.decode(&[i])).collect();
        assert_eq!(texts, vec!["hello", " wo", "r", "l", "d"]);
    }

    #[test]
    fn specials_are_single_ids_unless_ordinary() {
        let t = synthetic();
        let ids = t.encode("<|im_start|>user\nhello<|im_end|>");
        assert_eq!(ids.first(), Some(&1));
        assert_eq!(ids.last(), Some(&2));
        assert_eq!(t.special_id("<|im_end|>"), Some(2));
        assert!(t.is_special(1) && !t.is_special(100));
        assert!(!t.encode_ordinary("<|im_start|>").contains(&1));
        assert_eq!(t.decode(&ids), "<|im_start|>user\nhello<|im_end|>");
    }

    #[test]
    fn round_trips_unicode_split_across_tokens() {
        let t = synthetic();
        for text in [
            "héllo wörld ✓ 🚁",
            "tab\tnew\nline\r\n",
            "\u{0}\u{7f}\u{ad}",
        ] {
            let ids = t.encode(text);
            assert_eq!(t.decode(&ids), text);
        }
        // A 4-byte character is four single-byte tokens here: each alone is not UTF-8.
        let ids = t.encode("🚁");
        assert_eq!(ids.len(), 4);
        assert_eq!(t.decode(&ids[..1]), "\u{fffd}");
    }

    #[test]
    fn skips_bytes_without_a_token_and_rejects_bad_ids() {
        let tokens = vec!["a".to_string(), "b".to_string()];
        let t = Tokenizer::new(&tokens, &[], &[], 0, 0).unwrap();
        assert_eq!(t.encode("xaby"), vec![0, 1]);
        assert!(Tokenizer::new(&tokens, &[], &[], 5, 0).is_err());
        assert!(Tokenizer::new(&tokens, &[], &[7], 0, 0).is_err());
    }
}
