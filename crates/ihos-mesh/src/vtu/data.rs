//! Decoding one `<DataArray>`: ascii, inline base64 binary, or appended (raw or base64) data;
//! optional zlib compression; UInt32 or UInt64 headers; every numeric type; either byte order.
//!
//! Sizes declared in headers are checked against the bytes actually present before anything is
//! allocated: uncompressed data must fit in what the file holds, compressed blocks may expand
//! at most by zlib's maximal ratio (1032:1).

use std::io::Read as _;

use base64::Engine as _;

use super::xml::Element;

/// Where an array's data lies and how the file encodes it.
pub struct Encoding<'a> {
    /// The whole file.
    pub bytes: &'a [u8],
    /// `header_type="UInt64"` (else UInt32).
    pub header64: bool,
    /// `compressor="vtkZLibDataCompressor"`.
    pub zlib: bool,
    /// `byte_order="BigEndian"`.
    pub big_endian: bool,
    /// The `<AppendedData>` encoding and byte range, if any.
    pub appended: Option<(&'a str, usize, usize)>,
}

/// An error at a byte offset of the file.
pub type Located = (usize, String);

/// The element type of an array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "Int8" => Scalar::I8,
            "UInt8" => Scalar::U8,
            "Int16" => Scalar::I16,
            "UInt16" => Scalar::U16,
            "Int32" => Scalar::I32,
            "UInt32" => Scalar::U32,
            "Int64" => Scalar::I64,
            "UInt64" => Scalar::U64,
            "Float32" => Scalar::F32,
            "Float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    fn decode(self, b: &[u8], be: bool) -> f64 {
        macro_rules! num {
            ($t:ty) => {{
                let a = b.try_into().expect("chunk of the type's size");
                (if be {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match self {
            Scalar::I8 => num!(i8),
            Scalar::U8 => num!(u8),
            Scalar::I16 => num!(i16),
            Scalar::U16 => num!(u16),
            Scalar::I32 => num!(i32),
            Scalar::U32 => num!(u32),
            Scalar::I64 => num!(i64),
            Scalar::U64 => num!(u64),
            Scalar::F32 => num!(f32),
            Scalar::F64 => num!(f64),
        }
    }
}

/// The number of components (`NumberOfComponents`, where an empty or missing value means 1).
pub fn components(el: &Element) -> Result<usize, Located> {
    match el.attr("NumberOfComponents").map(str::trim) {
        None | Some("") => Ok(1),
        Some(s) => s
            .parse::<usize>()
            .ok()
            .filter(|&n| (1..=1024).contains(&n))
            .ok_or((el.offset, format!("bad NumberOfComponents=\"{s}\""))),
    }
}

/// Decodes the array `el` as f64 values; `expected` is the number of values its context
/// requires (tuples × components).
pub fn read(enc: &Encoding<'_>, el: &Element, expected: usize) -> Result<Vec<f64>, Located> {
    let name = el.attr("Name").unwrap_or("");
    let at = el.offset;
    let label = if name.is_empty() {
        "DataArray".to_owned()
    } else {
        format!("DataArray \"{name}\"")
    };
    let ty = el
        .attr("type")
        .ok_or((at, format!("{label} has no type")))?;
    let scalar = Scalar::parse(ty).ok_or((at, format!("{label}: unknown type \"{ty}\"")))?;
    let format = el.attr("format").unwrap_or("ascii");
    let values = match format {
        "ascii" => ascii(enc.bytes, el, expected)?,
        "binary" => {
            let text = compact_base64(&enc.bytes[el.text.0..el.text.1]);
            let payload =
                base64_payload(enc, &text, expected * scalar.size()).map_err(|m| (el.text.0, m))?;
            decode_all(&payload, scalar, enc.big_endian)
        }
        "appended" => {
            let (encoding, start, end) = enc.appended.ok_or((
                at,
                format!("{label} is appended but the file has no <AppendedData>"),
            ))?;
            let offset: usize = el
                .attr("offset")
                .and_then(|o| o.trim().parse().ok())
                .ok_or((at, format!("{label}: missing or bad offset")))?;
            let begin = start.checked_add(offset).filter(|&b| b <= end).ok_or((
                at,
                format!(
                    "{label}: offset {offset} lies past the end of the appended data ({} bytes)",
                    end - start
                ),
            ))?;
            let payload = match encoding {
                "raw" => raw_payload(enc, &enc.bytes[begin..end], expected * scalar.size())
                    .map_err(|m| (begin, m))?,
                "base64" => {
                    let text = compact_base64(&enc.bytes[begin..end]);
                    base64_payload(enc, &text, expected * scalar.size()).map_err(|m| (begin, m))?
                }
                other => return Err((at, format!("unknown AppendedData encoding \"{other}\""))),
            };
            decode_all(&payload, scalar, enc.big_endian)
        }
        other => {
            return Err((at, format!("{label}: unknown format \"{other}\"")));
        }
    };
    if values.len() != expected {
        return Err((
            at,
            format!("{label} holds {} values, expected {expected}", values.len()),
        ));
    }
    Ok(values)
}

fn ascii(bytes: &[u8], el: &Element, expected: usize) -> Result<Vec<f64>, Located> {
    let text = &bytes[el.text.0..el.text.1];
    let mut out = Vec::with_capacity(expected.min(text.len() / 2 + 1));
    let mut pos = el.text.0;
    for tok in text.split(|c| c.is_ascii_whitespace()) {
        if !tok.is_empty() {
            let s = std::str::from_utf8(tok).ok();
            let v = s.and_then(|s| s.parse::<f64>().ok()).ok_or((
                pos,
                format!("not a number: \"{}\"", String::from_utf8_lossy(tok)),
            ))?;
            out.push(v);
        }
        pos += tok.len() + 1;
    }
    Ok(out)
}

fn decode_all(payload: &[u8], scalar: Scalar, be: bool) -> Vec<f64> {
    payload
        .chunks_exact(scalar.size())
        .map(|c| scalar.decode(c, be))
        .collect()
}

fn compact_base64(text: &[u8]) -> Vec<u8> {
    text.iter()
        .copied()
        .filter(|c| !c.is_ascii_whitespace())
        .collect()
}

fn header_size(enc: &Encoding<'_>) -> usize {
    if enc.header64 { 8 } else { 4 }
}

/// Reads `count` header integers from `b`.
fn header_ints(enc: &Encoding<'_>, b: &[u8], count: usize) -> Result<Vec<u64>, String> {
    let h = header_size(enc);
    if b.len() < count * h {
        return Err(format!(
            "truncated data header ({} of {} bytes)",
            b.len(),
            count * h
        ));
    }
    Ok(b[..count * h]
        .chunks_exact(h)
        .map(|c| {
            if h == 8 {
                let a = c.try_into().expect("8 bytes");
                if enc.big_endian {
                    u64::from_be_bytes(a)
                } else {
                    u64::from_le_bytes(a)
                }
            } else {
                let a = c.try_into().expect("4 bytes");
                u64::from(if enc.big_endian {
                    u32::from_be_bytes(a)
                } else {
                    u32::from_le_bytes(a)
                })
            }
        })
        .collect())
}

fn to_usize(v: u64, what: &str) -> Result<usize, String> {
    usize::try_from(v).map_err(|_| format!("{what} {v} is too large"))
}

/// Raw binary: header then data (or compressed blocks), directly from `src`.
fn raw_payload(enc: &Encoding<'_>, src: &[u8], expected_bytes: usize) -> Result<Vec<u8>, String> {
    let h = header_size(enc);
    if !enc.zlib {
        let n = to_usize(header_ints(enc, src, 1)?[0], "byte count")?;
        let data = src.get(h..).unwrap_or(&[]);
        if n > data.len() {
            return Err(format!(
                "declares {n} bytes but only {} remain in the file",
                data.len()
            ));
        }
        check_expected(n, expected_bytes)?;
        return Ok(data[..n].to_vec());
    }
    let head = header_ints(enc, src, 3)?;
    let nb = to_usize(head[0], "block count")?;
    if nb.checked_mul(h).is_none_or(|b| b > src.len()) {
        return Err(format!(
            "declares {nb} compressed blocks, more than the file can hold"
        ));
    }
    let all = header_ints(enc, src, 3 + nb)?;
    let blocks = &src[(3 + nb) * h..];
    inflate_blocks(&all, blocks, expected_bytes)
}

/// Base64 text: header and data encoded separately (as VTK writes them) or, for uncompressed
/// data, as one stream.
fn base64_payload(
    enc: &Encoding<'_>,
    text: &[u8],
    expected_bytes: usize,
) -> Result<Vec<u8>, String> {
    let h = header_size(enc);
    let chars = |bytes: usize| bytes.div_ceil(3) * 4;
    let decode = |t: &[u8]| {
        base64::engine::general_purpose::STANDARD
            .decode(t)
            .map_err(|e| format!("invalid base64: {e}"))
    };
    let take = |n: usize| {
        text.get(..n)
            .ok_or_else(|| "truncated base64 data header".to_owned())
    };
    if !enc.zlib {
        let first = take(chars(h))?;
        let head = decode(first)?;
        let n = to_usize(header_ints(enc, &head, 1)?[0], "byte count")?;
        let rest = &text[first.len()..];
        if n > rest.len() / 4 * 3 + 3 {
            return Err(format!(
                "declares {n} bytes but the base64 text holds at most {}",
                rest.len() / 4 * 3
            ));
        }
        check_expected(n, expected_bytes)?;
        let mut data = if first.ends_with(b"=") {
            Vec::new()
        } else {
            head[h..].to_vec()
        };
        data.extend(decode(rest)?);
        if data.len() < n {
            return Err(format!("declares {n} bytes but holds {}", data.len()));
        }
        data.truncate(n);
        return Ok(data);
    }
    let prefix = decode(take(chars(3 * h))?)?;
    let nb = to_usize(header_ints(enc, &prefix, 1)?[0], "block count")?;
    if nb.checked_mul(h).is_none_or(|b| b > text.len()) {
        return Err(format!(
            "declares {nb} compressed blocks, more than the file can hold"
        ));
    }
    let head_chars = chars((3 + nb) * h);
    let head = decode(take(head_chars)?)?;
    let all = header_ints(enc, &head, 3 + nb)?;
    let blocks = decode(&text[head_chars..])?;
    inflate_blocks(&all, &blocks, expected_bytes)
}

fn check_expected(n: usize, expected: usize) -> Result<(), String> {
    if n == expected {
        Ok(())
    } else {
        Err(format!("holds {n} bytes, expected {expected}"))
    }
}

/// Decompresses zlib blocks described by the header `[nb, block, last, sizes…]`.
fn inflate_blocks(head: &[u64], blocks: &[u8], expected_bytes: usize) -> Result<Vec<u8>, String> {
    let nb = head.len() - 3;
    let block = to_usize(head[1], "block size")?;
    let last = to_usize(head[2], "last block size")?;
    let total = match nb {
        0 => 0,
        _ => (nb - 1)
            .checked_mul(block)
            .and_then(|t| t.checked_add(if last == 0 { block } else { last }))
            .ok_or("uncompressed size overflows")?,
    };
    check_expected(total, expected_bytes)?;
    let sizes: Vec<usize> = head[3..]
        .iter()
        .map(|&s| to_usize(s, "compressed size"))
        .collect::<Result<_, _>>()?;
    let compressed: usize = sizes.iter().sum();
    if compressed > blocks.len() {
        return Err(format!(
            "declares {compressed} compressed bytes but only {} remain",
            blocks.len()
        ));
    }
    if total / 1032 > compressed {
        return Err(format!(
            "declares {total} bytes from {compressed} compressed bytes, beyond zlib's maximal ratio"
        ));
    }
    let mut out = Vec::with_capacity(total);
    let mut at = 0;
    for (i, &size) in sizes.iter().enumerate() {
        let want = if i + 1 == nb && last != 0 {
            last
        } else {
            block
        };
        let before = out.len();
        flate2::read::ZlibDecoder::new(&blocks[at..at + size])
            .take(want as u64 + 1)
            .read_to_end(&mut out)
            .map_err(|e| format!("zlib block {i}: {e}"))?;
        if out.len() - before != want {
            return Err(format!(
                "zlib block {i} inflates to {} bytes, header says {want}",
                out.len() - before
            ));
        }
        at += size;
    }
    Ok(out)
}
