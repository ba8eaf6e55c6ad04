//! The glTF 2.0 binary container (GLB): a 12-byte header, a JSON chunk and a BIN chunk
//! (glTF 2.0 specification, section 4.4 "Binary glTF Layout").
//!
//! [`Bin`] lays out the binary chunk as a list of pieces, one buffer view each, so that the large
//! animation arrays are written straight from where they are held instead of being copied into
//! one big buffer first.

use serde_json::{json, Value};
use std::io::{self, Write};

/// `glTF` as a little-endian u32 (spec 4.4.2).
pub const MAGIC: u32 = 0x4654_6C67;
/// Chunk type of the JSON chunk (`JSON`).
pub const CHUNK_JSON: u32 = 0x4E4F_534A;
/// Chunk type of the binary chunk (`BIN\0`).
pub const CHUNK_BIN: u32 = 0x004E_4942;
/// `bufferView.target` for vertex attributes.
pub const ARRAY_BUFFER: u32 = 34962;
/// `bufferView.target` for vertex indices.
pub const ELEMENT_ARRAY_BUFFER: u32 = 34963;

enum Piece<'a> {
    Bytes(Vec<u8>),
    F32(&'a [f32]),
    Zeros(usize),
}

/// The BIN chunk being laid out, and its buffer views.
pub struct Bin<'a> {
    pieces: Vec<Piece<'a>>,
    len: usize,
    /// The `bufferViews` array of the JSON.
    pub views: Vec<Value>,
}

impl<'a> Bin<'a> {
    /// An empty chunk.
    pub fn new() -> Bin<'a> {
        Bin { pieces: Vec::new(), len: 0, views: Vec::new() }
    }

    /// True when nothing was added.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    fn push(&mut self, piece: Piece<'a>, byte_len: usize, target: Option<u32>) -> usize {
        // Every view starts on a 4-byte boundary: accessors of 4-byte components need it (spec 3.6.2.4).
        let pad = (4 - self.len % 4) % 4;
        if pad > 0 {
            self.pieces.push(Piece::Zeros(pad));
            self.len += pad;
        }
        let mut view = json!({ "buffer": 0, "byteOffset": self.len, "byteLength": byte_len });
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.pieces.push(piece);
        self.len += byte_len;
        self.views.push(view);
        self.views.len() - 1
    }

    /// Add a view holding `bytes`; returns its index.
    pub fn bytes(&mut self, bytes: Vec<u8>, target: Option<u32>) -> usize {
        let n = bytes.len();
        self.push(Piece::Bytes(bytes), n, target)
    }

    /// Add a view holding `data` as little-endian f32, written from the slice itself.
    pub fn f32s(&mut self, data: &'a [f32], target: Option<u32>) -> usize {
        self.push(Piece::F32(data), data.len() * 4, target)
    }

    /// Length of the chunk with its end padded to 4 bytes.
    pub fn padded_len(&self) -> usize {
        self.len.div_ceil(4) * 4
    }

    fn write_to<W: Write>(&self, w: &mut W) -> io::Result<()> {
        let mut buf = Vec::with_capacity(1 << 16);
        for p in &self.pieces {
            match p {
                Piece::Bytes(b) => w.write_all(b)?,
                Piece::Zeros(n) => w.write_all(&[0u8; 4][..*n])?,
                Piece::F32(d) => {
                    for chunk in d.chunks(1 << 14) {
                        buf.clear();
                        buf.extend(chunk.iter().flat_map(|v| v.to_le_bytes()));
                        w.write_all(&buf)?;
                    }
                }
            }
        }
        w.write_all(&[0u8; 4][..self.padded_len() - self.len])
    }
}

impl Default for Bin<'_> {
    fn default() -> Self {
        Self::new()
    }
}

/// Total size of the GLB file of this JSON text and binary chunk, bytes.
pub fn glb_len(json_len: usize, bin: &Bin) -> u64 {
    let json_padded = json_len.div_ceil(4) * 4;
    12 + 8 + json_padded as u64 + if bin.is_empty() { 0 } else { 8 + bin.padded_len() as u64 }
}

/// Write a GLB file: header, JSON chunk (padded with spaces), BIN chunk (padded with zeros).
/// The JSON's `buffers[0].byteLength` must be `bin.padded_len()`. Fails when the file would
/// exceed the format's 4 GiB limit (lengths are u32).
pub fn write_glb<W: Write>(w: &mut W, json_text: &[u8], bin: &Bin) -> io::Result<u64> {
    let total = glb_len(json_text.len(), bin);
    if total > u32::MAX as u64 {
        return Err(io::Error::other(format!(
            "the scene needs {:.2} GiB, but a GLB file holds at most 4 GiB: keep fewer frames (--every N)",
            total as f64 / (1u64 << 30) as f64
        )));
    }
    let json_padded = json_text.len().div_ceil(4) * 4;
    w.write_all(&MAGIC.to_le_bytes())?;
    w.write_all(&2u32.to_le_bytes())?;
    w.write_all(&(total as u32).to_le_bytes())?;
    w.write_all(&(json_padded as u32).to_le_bytes())?;
    w.write_all(&CHUNK_JSON.to_le_bytes())?;
    w.write_all(json_text)?;
    w.write_all(&b"   "[..json_padded - json_text.len()])?;
    if !bin.is_empty() {
        w.write_all(&(bin.padded_len() as u32).to_le_bytes())?;
        w.write_all(&CHUNK_BIN.to_le_bytes())?;
        bin.write_to(w)?;
    }
    Ok(total)
}
