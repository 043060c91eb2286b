//! Embedded SmolLM2-135M-Instruct (helper A).
