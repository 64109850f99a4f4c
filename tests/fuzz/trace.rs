//! The operation trace of a fuzzer: one line per operation (what was drawn, what it was applied
//! to, what the FMU answered), hashed as it grows. The hash goes into the fuzzer's summary, so two
//! runs with the same seed and budget, on two platforms, can be compared by a number: equal hashes
//! mean the same draws on the same bytes with the same outcomes (tests/python/test_platforms.py
//! compares the win64 and aarch64-linux summaries with linux64's). With `DCT_FUZZ_TRACE` set the
//! lines are also written to `<results_dir>/trace/<fuzzer>_<Model>.txt`, to find the first
//! operation at which two runs part (`diff`).
//!
//! A line holds no message text: messages may quote paths, which are spelled per platform.

use super::*;

pub struct Trace {
    hash: u64,
    lines: Option<Vec<String>>,
    attachments: Vec<(String, String)>,
}

impl Trace {
    pub fn new() -> Trace {
        Trace {
            hash: FNV_OFFSET,
            lines: std::env::var_os("DCT_FUZZ_TRACE").map(|_| Vec::new()),
            attachments: Vec::new(),
        }
    }

    pub fn add(&mut self, line: String) {
        self.hash = fnv1a(self.hash, line.as_bytes());
        self.hash = fnv1a(self.hash, b"\n");
        if let Some(lines) = &mut self.lines {
            lines.push(line);
        }
    }

    /// FNV-1a (64 bit) of every line so far, each ended by '\n'.
    pub fn hash(&self) -> u64 {
        self.hash
    }

    /// Keep `bytes` beside the lines, as hex, 32 bytes a line (when `DCT_FUZZ_TRACE` is set): the
    /// valid states the mutations start from, to compare them byte by byte.
    pub fn attach(&mut self, name: String, bytes: &[u8]) {
        if self.lines.is_some() {
            let hex: Vec<String> = bytes.chunks(32).map(|c| c.iter().map(|b| format!("{b:02x}")).collect()).collect();
            self.attachments.push((name, hex.join("\n") + "\n"));
        }
    }

    /// Write the lines and the attachments (when `DCT_FUZZ_TRACE` is set).
    pub fn write(&self, fuzzer: &str, model: &str) {
        if let Some(lines) = &self.lines {
            let dir = results_dir().join("trace");
            std::fs::create_dir_all(&dir).expect("create the trace folder");
            let text: String = lines.iter().map(|l| format!("{l}\n")).collect();
            std::fs::write(dir.join(format!("{fuzzer}_{model}.txt")), text).expect("write the trace");
            for (name, text) in &self.attachments {
                std::fs::write(dir.join(format!("{fuzzer}_{model}_{name}.hex")), text).expect("write the trace");
            }
        }
    }
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a, 64 bit: fixed by its definition, so the hash is the same on every platform and build.
pub fn fnv1a(mut hash: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        hash = (hash ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// The FNV-1a hash of `bytes` alone.
pub fn digest(bytes: &[u8]) -> u64 {
    fnv1a(FNV_OFFSET, bytes)
}
