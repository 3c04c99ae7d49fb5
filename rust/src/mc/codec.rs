//! Self-describing binary codec of the checkpoint files: every item is written as
//! (name, type tag, value); the file is `MAGIC`, a format version, the payload length, the
//! payload and an FNV-1a 64-bit checksum of the payload. Little-endian throughout.

use crate::error::{HeteroaggError, Result};

/// File magic of engine checkpoints.
pub const MAGIC: &[u8; 8] = b"HAGGMCCK";

const TAG_U64: u8 = b'u';
const TAG_F64: u8 = b'f';
const TAG_STR: u8 = b's';
const TAG_VU64: u8 = b'U';
const TAG_VF64: u8 = b'F';
const TAG_VU8: u8 = b'B';

/// FNV-1a 64-bit hash.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Appends named, typed items to a byte buffer.
#[derive(Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    fn head(&mut self, name: &str, tag: u8) {
        self.buf
            .extend_from_slice(&(name.len() as u16).to_le_bytes());
        self.buf.extend_from_slice(name.as_bytes());
        self.buf.push(tag);
    }
    pub fn u64(&mut self, name: &str, v: u64) {
        self.head(name, TAG_U64);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, name: &str, v: f64) {
        self.head(name, TAG_F64);
        self.buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    pub fn str(&mut self, name: &str, v: &str) {
        self.head(name, TAG_STR);
        self.buf.extend_from_slice(&(v.len() as u64).to_le_bytes());
        self.buf.extend_from_slice(v.as_bytes());
    }
    pub fn vu64(&mut self, name: &str, v: &[u64]) {
        self.head(name, TAG_VU64);
        self.buf.extend_from_slice(&(v.len() as u64).to_le_bytes());
        for x in v {
            self.buf.extend_from_slice(&x.to_le_bytes());
        }
    }
    pub fn vf64(&mut self, name: &str, v: &[f64]) {
        self.head(name, TAG_VF64);
        self.buf.extend_from_slice(&(v.len() as u64).to_le_bytes());
        for x in v {
            self.buf.extend_from_slice(&x.to_bits().to_le_bytes());
        }
    }
    pub fn vu8(&mut self, name: &str, v: &[u8]) {
        self.head(name, TAG_VU8);
        self.buf.extend_from_slice(&(v.len() as u64).to_le_bytes());
        self.buf.extend_from_slice(v);
    }
    /// Frame the payload: magic, version, length, payload, checksum.
    pub fn finish(self, version: u32) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.buf.len() + 28);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&version.to_le_bytes());
        out.extend_from_slice(&(self.buf.len() as u64).to_le_bytes());
        out.extend_from_slice(&self.buf);
        out.extend_from_slice(&fnv1a64(&self.buf).to_le_bytes());
        out
    }
}

/// Reads items written by [`Writer`], checking names and tags.
#[derive(Debug)]
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

fn corrupt(msg: impl Into<String>) -> HeteroaggError {
    HeteroaggError::invalid("checkpoint", format!("corrupt checkpoint: {}", msg.into()))
}

impl<'a> Reader<'a> {
    /// Check the frame and return a reader over the payload.
    /// Open a file whose format version lies in `versions`; checks magic, length and checksum.
    pub fn open(bytes: &'a [u8], versions: std::ops::RangeInclusive<u32>) -> Result<Self> {
        if bytes.len() < 28 || &bytes[..8] != MAGIC {
            return Err(corrupt(
                "not a heteroagg Monte Carlo checkpoint (bad magic)",
            ));
        }
        let v = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if !versions.contains(&v) {
            let reads = if versions.start() == versions.end() {
                format!("version {}", versions.start())
            } else {
                format!("versions {} to {}", versions.start(), versions.end())
            };
            return Err(HeteroaggError::invalid(
                "checkpoint",
                format!("checkpoint format version {v}, this build reads {reads}"),
            ));
        }
        let len = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
        if bytes.len() != 20 + len + 8 {
            return Err(corrupt(format!(
                "length mismatch (header says {} payload bytes, file has {})",
                len,
                bytes.len().saturating_sub(28)
            )));
        }
        let payload = &bytes[20..20 + len];
        let sum = u64::from_le_bytes(bytes[20 + len..].try_into().unwrap());
        if sum != fnv1a64(payload) {
            return Err(corrupt("checksum mismatch"));
        }
        Ok(Self {
            buf: payload,
            pos: 0,
        })
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if self.pos + n > self.buf.len() {
            return Err(corrupt("truncated payload"));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    /// True if the next item is named `name` (an optional item that may be absent).
    pub fn next_is(&self, name: &str) -> bool {
        let rest = &self.buf[self.pos..];
        rest.len() >= 2 + name.len() && {
            let n = u16::from_le_bytes([rest[0], rest[1]]) as usize;
            n == name.len() && &rest[2..2 + n] == name.as_bytes()
        }
    }
    fn head(&mut self, name: &str, tag: u8) -> Result<()> {
        let n = u16::from_le_bytes(self.take(2)?.try_into().unwrap()) as usize;
        let got = self.take(n)?;
        let t = self.take(1)?[0];
        if got != name.as_bytes() || t != tag {
            return Err(corrupt(format!(
                "expected item {name:?}, found {:?}",
                String::from_utf8_lossy(got)
            )));
        }
        Ok(())
    }
    fn len(&mut self, elem: usize) -> Result<usize> {
        let n = u64::from_le_bytes(self.take(8)?.try_into().unwrap()) as usize;
        if n.checked_mul(elem)
            .is_none_or(|b| b > self.buf.len() - self.pos)
        {
            return Err(corrupt("array length beyond end of payload"));
        }
        Ok(n)
    }
    pub fn u64(&mut self, name: &str) -> Result<u64> {
        self.head(name, TAG_U64)?;
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn f64(&mut self, name: &str) -> Result<f64> {
        self.head(name, TAG_F64)?;
        Ok(f64::from_bits(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap(),
        )))
    }
    pub fn str(&mut self, name: &str) -> Result<String> {
        self.head(name, TAG_STR)?;
        let n = self.len(1)?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| corrupt("invalid utf-8"))
    }
    pub fn vu64(&mut self, name: &str) -> Result<Vec<u64>> {
        self.head(name, TAG_VU64)?;
        let n = self.len(8)?;
        let b = self.take(8 * n)?;
        Ok(b.chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
            .collect())
    }
    pub fn vf64(&mut self, name: &str) -> Result<Vec<f64>> {
        self.head(name, TAG_VF64)?;
        let n = self.len(8)?;
        let b = self.take(8 * n)?;
        Ok(b.chunks_exact(8)
            .map(|c| f64::from_bits(u64::from_le_bytes(c.try_into().unwrap())))
            .collect())
    }
    pub fn vu8(&mut self, name: &str) -> Result<Vec<u8>> {
        self.head(name, TAG_VU8)?;
        let n = self.len(1)?;
        Ok(self.take(n)?.to_vec())
    }
    /// Error unless the whole payload was consumed.
    pub fn end(&self) -> Result<()> {
        if self.pos != self.buf.len() {
            return Err(corrupt("trailing bytes"));
        }
        Ok(())
    }
}

/// Column element types of the output tables.
pub trait ColumnElem: Sized + Copy {
    fn write(w: &mut Writer, name: &str, v: &[Self]);
    fn read(r: &mut Reader, name: &str) -> Result<Vec<Self>>;
    fn column(v: &[Self]) -> ColumnRef<'_>;
}

/// Borrowed view of one table column (for the binding layer).
#[derive(Clone, Copy, Debug)]
pub enum ColumnRef<'a> {
    U64(&'a [u64]),
    F64(&'a [f64]),
    U8(&'a [u8]),
}

impl ColumnElem for u64 {
    fn write(w: &mut Writer, name: &str, v: &[Self]) {
        w.vu64(name, v)
    }
    fn read(r: &mut Reader, name: &str) -> Result<Vec<Self>> {
        r.vu64(name)
    }
    fn column(v: &[Self]) -> ColumnRef<'_> {
        ColumnRef::U64(v)
    }
}
impl ColumnElem for f64 {
    fn write(w: &mut Writer, name: &str, v: &[Self]) {
        w.vf64(name, v)
    }
    fn read(r: &mut Reader, name: &str) -> Result<Vec<Self>> {
        r.vf64(name)
    }
    fn column(v: &[Self]) -> ColumnRef<'_> {
        ColumnRef::F64(v)
    }
}
impl ColumnElem for u8 {
    fn write(w: &mut Writer, name: &str, v: &[Self]) {
        w.vu8(name, v)
    }
    fn read(r: &mut Reader, name: &str) -> Result<Vec<Self>> {
        r.vu8(name)
    }
    fn column(v: &[Self]) -> ColumnRef<'_> {
        ColumnRef::U8(v)
    }
}

/// Declare a column-oriented table: a struct of `Vec` columns with codec and column views.
/// A column declared `name: type = value` may be absent from a file (written by an older
/// format); it is then read as `value` in every row.
#[macro_export]
#[doc(hidden)]
macro_rules! mc_table {
    (@read $r:ident, $key:expr, $ty:ty) => {
        Some(<$ty as $crate::mc::codec::ColumnElem>::read($r, $key)?)
    };
    (@read $r:ident, $key:expr, $ty:ty, $absent:expr) => {
        if $r.next_is($key) {
            Some(<$ty as $crate::mc::codec::ColumnElem>::read($r, $key)?)
        } else {
            None
        }
    };
    (@fill $n:ident) => {{
        let _ = $n; // a column without a default is never absent (read above or an error)
        Vec::new()
    }};
    (@fill $n:ident, $absent:expr) => {
        vec![$absent; $n]
    };
    ($(#[$m:meta])* $name:ident {
        $($(#[$fm:meta])* $field:ident : $ty:ty $(= $absent:expr)?),* $(,)?
    }) => {
        $(#[$m])*
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct $name { $($(#[$fm])* pub $field: Vec<$ty>),* }
        impl $name {
            /// Column names in order.
            pub const COLUMNS: &'static [&'static str] = &[$(stringify!($field)),*];
            /// Borrowed views of all columns, in order.
            pub fn columns(&self) -> Vec<(&'static str, $crate::mc::codec::ColumnRef<'_>)> {
                vec![$((stringify!($field),
                    <$ty as $crate::mc::codec::ColumnElem>::column(&self.$field))),*]
            }
            /// Number of rows.
            pub fn len(&self) -> usize {
                let lens = [$(self.$field.len()),*];
                lens[0]
            }
            /// True if the table has no rows.
            pub fn is_empty(&self) -> bool {
                self.len() == 0
            }
            /// Keep the first `n` rows.
            pub(crate) fn truncate(&mut self, n: usize) {
                $(self.$field.truncate(n);)*
            }
            pub(crate) fn write(&self, w: &mut $crate::mc::codec::Writer) {
                $(<$ty as $crate::mc::codec::ColumnElem>::write(
                    w, concat!(stringify!($name), ".", stringify!($field)), &self.$field);)*
            }
            pub(crate) fn read(r: &mut $crate::mc::codec::Reader) -> $crate::error::Result<Self> {
                $(let $field: Option<Vec<$ty>> = $crate::mc_table!(@read r,
                    concat!(stringify!($name), ".", stringify!($field)), $ty $(, $absent)?);)*
                let rows = [$($field.as_ref().map(|c| c.len())),*]
                    .into_iter()
                    .flatten()
                    .next()
                    .unwrap_or(0);
                let t = Self { $($field: $field.unwrap_or_else(
                    || $crate::mc_table!(@fill rows $(, $absent)?))),* };
                let lens = [$(t.$field.len()),*];
                if lens.iter().any(|&l| l != lens[0]) {
                    return Err($crate::error::HeteroaggError::invalid(
                        "checkpoint", concat!("corrupt checkpoint: ragged table ", stringify!($name))));
                }
                Ok(t)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_corruption() {
        let mut w = Writer::default();
        w.u64("a", 7);
        w.f64("b", -0.1);
        w.str("c", "hé");
        w.vf64("d", &[1.0, f64::MIN_POSITIVE]);
        w.vu8("e", &[1, 2]);
        let bytes = w.finish(3);
        let mut r = Reader::open(&bytes, 3..=3).unwrap();
        assert_eq!(r.u64("a").unwrap(), 7);
        assert_eq!(r.f64("b").unwrap().to_bits(), (-0.1f64).to_bits());
        assert_eq!(r.str("c").unwrap(), "hé");
        assert_eq!(r.vf64("d").unwrap(), vec![1.0, f64::MIN_POSITIVE]);
        assert!(r.vu64("e").is_err()); // wrong tag
        assert!(Reader::open(&bytes, 4..=5).is_err());
        assert!(Reader::open(&bytes, 2..=3).is_ok());
        let mut bad = bytes.clone();
        bad[25] ^= 1;
        assert!(Reader::open(&bad, 3..=3)
            .unwrap_err()
            .to_string()
            .contains("checksum"));
        assert!(Reader::open(&bytes[..bytes.len() - 1], 3..=3).is_err());
    }
}
