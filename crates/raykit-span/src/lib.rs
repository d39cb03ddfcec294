//! Source files and byte spans.
//!
//! Every position in raykit is a byte offset into one [`SourceFile`]; line
//! and column numbers (UTF-8 or UTF-16) are computed only at the edges, from
//! the file's [`LineIndex`].

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// Identifies a file inside a [`SourceDb`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug, Default)]
pub struct FileId(pub u32);

/// A byte range `start..end` inside one file.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Default)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    #[inline]
    pub fn new(file: FileId, start: u32, end: u32) -> Self {
        debug_assert!(start <= end);
        Span { file, start, end }
    }

    #[inline]
    pub fn len(&self) -> u32 {
        self.end - self.start
    }

    pub fn is_empty(&self) -> bool {
        self.start == self.end
    }

    #[inline]
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }

    /// The smallest span covering both; when they lie in different files
    /// (a node that starts in an include and ends outside it) `self` wins.
    #[inline]
    pub fn join(self, other: Span) -> Span {
        if self.file != other.file {
            return self;
        }
        Span::new(
            self.file,
            self.start.min(other.start),
            self.end.max(other.end),
        )
    }

    pub fn contains(&self, offset: u32) -> bool {
        self.start <= offset && offset < self.end
    }
}

/// A value together with the span it was read from.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Spanned<T> {
    pub node: T,
    pub span: Span,
}

impl<T> Spanned<T> {
    pub fn new(node: T, span: Span) -> Self {
        Spanned { node, span }
    }
}

/// Where invalid UTF-8 was found when a file was loaded.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct InvalidByte {
    pub offset: u32,
    pub byte: u8,
}

/// A file's bytes as they were loaded: read into memory, or, for a large
/// scene read once, the file's pages mapped.
pub enum FileBytes {
    Read(Vec<u8>),
    /// Reading a file copies it into memory the process has not touched
    /// yet, which the kernel first fills with zeros: for the 3.2 MB sphere
    /// benchmark scene 4 ms of a 57 ms check, against under 1 ms to map it.
    /// The price: a file cut short while it is mapped raises SIGBUS when
    /// a lost page is read; the binary turns that into an error message.
    Mapped(memmap2::Mmap),
}

impl FileBytes {
    /// Maps `file`, with every page made present at once (one system
    /// call instead of a page fault every 4 KiB).
    pub fn map(file: &std::fs::File) -> std::io::Result<FileBytes> {
        // SAFETY: the mapping is read-only and private; the file changing
        // while it is read is the risk described on `Mapped`.
        unsafe { memmap2::MmapOptions::new().populate().map(file) }.map(FileBytes::Mapped)
    }

    pub fn as_slice(&self) -> &[u8] {
        match self {
            FileBytes::Read(bytes) => bytes,
            FileBytes::Mapped(map) => map,
        }
    }
}

impl From<Vec<u8>> for FileBytes {
    fn from(bytes: Vec<u8>) -> Self {
        FileBytes::Read(bytes)
    }
}

/// A file's text, shared by the stages that read it: a `String`, or
/// mapped bytes known to be UTF-8. Never an `Arc<str>` made of text just
/// read: that copies all of it, and a scene's text is the largest thing
/// raykit reads.
#[derive(Clone)]
pub struct SourceText(Arc<TextStorage>);

enum TextStorage {
    Owned(String),
    /// Checked to be UTF-8 when it was made.
    Mapped(memmap2::Mmap),
}

impl SourceText {
    /// `map`'s bytes as text, if they are UTF-8.
    fn from_map(map: memmap2::Mmap) -> Result<SourceText, memmap2::Mmap> {
        if std::str::from_utf8(&map).is_ok() {
            Ok(SourceText(Arc::new(TextStorage::Mapped(map))))
        } else {
            Err(map)
        }
    }
}

impl From<String> for SourceText {
    fn from(text: String) -> Self {
        SourceText(Arc::new(TextStorage::Owned(text)))
    }
}

impl std::ops::Deref for SourceText {
    type Target = str;

    #[inline]
    fn deref(&self) -> &str {
        match &*self.0 {
            TextStorage::Owned(text) => text,
            // SAFETY: checked to be UTF-8 in `from_map`; the mapping is
            // read-only.
            TextStorage::Mapped(map) => unsafe { std::str::from_utf8_unchecked(map) },
        }
    }
}

impl fmt::Debug for SourceText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&**self, f)
    }
}

/// One loaded file. Its text is always valid UTF-8 with the same byte
/// offsets as the bytes on disk: each invalid byte is replaced by one `?`
/// and remembered in `invalid_bytes`, so spans stay exact and the original
/// bytes can be restored.
#[derive(Clone, Debug)]
pub struct SourceFile {
    pub name: String,
    pub path: Option<PathBuf>,
    pub text: SourceText,
    pub invalid_bytes: Vec<InvalidByte>,
    /// Built on first use: most files of a large check never need it.
    lines: OnceLock<LineIndex>,
}

impl SourceFile {
    pub fn from_text(
        name: impl Into<String>,
        path: Option<PathBuf>,
        text: impl Into<String>,
    ) -> Self {
        Self::with_text(name, path, SourceText::from(text.into()))
    }

    fn with_text(name: impl Into<String>, path: Option<PathBuf>, text: SourceText) -> Self {
        SourceFile {
            name: name.into(),
            path,
            text,
            invalid_bytes: Vec::new(),
            lines: OnceLock::new(),
        }
    }

    pub fn from_bytes(
        name: impl Into<String>,
        path: Option<PathBuf>,
        bytes: impl Into<FileBytes>,
    ) -> Self {
        let invalid = match bytes.into() {
            FileBytes::Read(bytes) => match String::from_utf8(bytes) {
                Ok(text) => return Self::from_text(name, path, text),
                Err(err) => err.into_bytes(),
            },
            FileBytes::Mapped(map) => match SourceText::from_map(map) {
                Ok(text) => return Self::with_text(name, path, text),
                Err(map) => map.to_vec(),
            },
        };
        let (text, invalid) = replace_invalid_utf8(&invalid);
        let mut file = Self::from_text(name, path, text);
        file.invalid_bytes = invalid;
        file
    }

    /// The original bytes: the text with every replaced byte put back.
    pub fn original_bytes(&self) -> Vec<u8> {
        let mut bytes = self.text.as_bytes().to_vec();
        for invalid in &self.invalid_bytes {
            bytes[invalid.offset as usize] = invalid.byte;
        }
        bytes
    }

    #[inline]
    pub fn slice(&self, span: Span) -> &str {
        &self.text[span.range()]
    }

    pub fn lines(&self) -> &LineIndex {
        self.lines.get_or_init(|| LineIndex::new(&self.text))
    }

    pub fn line_col(&self, offset: u32) -> LineCol {
        self.lines().line_col(&self.text, offset, Encoding::Utf8)
    }
}

fn replace_invalid_utf8(bytes: &[u8]) -> (String, Vec<InvalidByte>) {
    let mut text = String::with_capacity(bytes.len());
    let mut invalid = Vec::new();
    let mut rest = bytes;
    let mut offset = 0usize;
    loop {
        match std::str::from_utf8(rest) {
            Ok(valid) => {
                text.push_str(valid);
                break;
            }
            Err(err) => {
                let valid_len = err.valid_up_to();
                // The prefix was just checked to be valid UTF-8.
                text.push_str(std::str::from_utf8(&rest[..valid_len]).unwrap_or_default());
                let bad_len = err.error_len().unwrap_or(rest.len() - valid_len);
                for (i, &byte) in rest[valid_len..valid_len + bad_len].iter().enumerate() {
                    invalid.push(InvalidByte {
                        offset: (offset + valid_len + i) as u32,
                        byte,
                    });
                    text.push('?');
                }
                offset += valid_len + bad_len;
                rest = &rest[valid_len + bad_len..];
            }
        }
    }
    (text, invalid)
}

/// How columns are counted.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Encoding {
    Utf8,
    Utf16,
}

/// A zero-based line and column.
#[derive(Clone, Copy, PartialEq, Eq, Debug, PartialOrd, Ord)]
pub struct LineCol {
    pub line: u32,
    pub col: u32,
}

/// The byte offsets at which lines start. A line ends at `\n`, at `\r\n`,
/// or at a lone `\r` (old Mac files), the same as editors count them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LineIndex {
    starts: Vec<u32>,
    len: u32,
}

impl LineIndex {
    pub fn new(text: &str) -> Self {
        let bytes = text.as_bytes();
        let mut starts = vec![0];
        let mut i = 0;
        while i < bytes.len() {
            match bytes[i] {
                b'\n' => starts.push(i as u32 + 1),
                b'\r' if bytes.get(i + 1) != Some(&b'\n') => starts.push(i as u32 + 1),
                _ => {}
            }
            i += 1;
        }
        LineIndex {
            starts,
            len: bytes.len() as u32,
        }
    }

    pub fn line_count(&self) -> usize {
        self.starts.len()
    }

    pub fn line_start(&self, line: u32) -> Option<u32> {
        self.starts.get(line as usize).copied()
    }

    /// The line and column of a byte offset; offsets past the end clamp to
    /// the end, offsets inside a multi-byte character to its start.
    pub fn line_col(&self, text: &str, offset: u32, encoding: Encoding) -> LineCol {
        let offset = offset.min(self.len);
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line] as usize;
        let mut end = offset as usize;
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        let prefix = &text[start..end];
        let col = match encoding {
            Encoding::Utf8 => prefix.len(),
            Encoding::Utf16 => prefix.encode_utf16().count(),
        };
        LineCol {
            line: line as u32,
            col: col as u32,
        }
    }

    /// The byte offset of a line and column; a column past the line's end
    /// clamps to the end of the line, a line past the file to its end.
    pub fn offset(&self, text: &str, pos: LineCol, encoding: Encoding) -> u32 {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return self.len;
        };
        let line_end = self
            .starts
            .get(pos.line as usize + 1)
            .copied()
            .unwrap_or(self.len);
        let line_text = &text[start as usize..line_end as usize];
        let content = line_text.trim_end_matches(['\n', '\r']);
        let mut units = 0u32;
        for (i, ch) in content.char_indices() {
            if units >= pos.col {
                return start + i as u32;
            }
            units += match encoding {
                Encoding::Utf8 => ch.len_utf8() as u32,
                Encoding::Utf16 => ch.len_utf16() as u32,
            };
        }
        start + content.len() as u32
    }
}

/// All files that one analysis has read, addressed by [`FileId`].
#[derive(Clone, Debug, Default)]
pub struct SourceDb {
    files: Vec<Arc<SourceFile>>,
}

impl SourceDb {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn add(&mut self, file: SourceFile) -> FileId {
        self.files.push(Arc::new(file));
        FileId(self.files.len() as u32 - 1)
    }

    #[inline]
    pub fn get(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    pub fn find_path(&self, path: &Path) -> Option<FileId> {
        self.files
            .iter()
            .position(|f| f.path.as_deref() == Some(path))
            .map(|i| FileId(i as u32))
    }

    pub fn iter(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files
            .iter()
            .enumerate()
            .map(|(i, f)| (FileId(i as u32), f.as_ref()))
    }

    pub fn len(&self) -> usize {
        self.files.len()
    }

    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }

    #[inline]
    pub fn text(&self, span: Span) -> &str {
        self.get(span.file).slice(span)
    }

    /// As [`SourceDb::text`], without checking that the span's ends fall on
    /// character boundaries: for readers of ASCII tokens such as numbers,
    /// where the check is a fifth of the cost.
    #[inline]
    pub fn bytes(&self, span: Span) -> &[u8] {
        &self.get(span.file).text.as_bytes()[span.range()]
    }
}

impl fmt::Display for LineCol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line + 1, self.col + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_utf8_keeps_offsets() {
        let file = SourceFile::from_bytes("t", None, b"/* caf\xe9 */ sphere".to_vec());
        assert_eq!(&*file.text, "/* caf? */ sphere");
        assert_eq!(
            file.invalid_bytes,
            vec![InvalidByte {
                offset: 6,
                byte: 0xe9
            }]
        );
        assert_eq!(file.original_bytes(), b"/* caf\xe9 */ sphere");
    }

    /// The same file, mapped and read, whether its bytes are UTF-8 or not.
    #[test]
    fn mapped_bytes_load_as_read_bytes_do() {
        let dir = std::env::temp_dir().join(format!("raykit-span-map-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, bytes) in [
            ("valid.ray", "/* café */ sphere 1 0 0 0\n".as_bytes()),
            ("latin1.ray", b"/* caf\xe9 */ sphere\n\xff".as_slice()),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, bytes).unwrap();
            let mapped = FileBytes::map(&std::fs::File::open(&path).unwrap()).unwrap();
            assert!(matches!(mapped, FileBytes::Mapped(_)));
            assert_eq!(mapped.as_slice(), bytes);
            let from_map = SourceFile::from_bytes(name, None, mapped);
            let from_read = SourceFile::from_bytes(name, None, bytes.to_vec());
            assert_eq!(&*from_map.text, &*from_read.text);
            assert_eq!(from_map.invalid_bytes, from_read.invalid_bytes);
            assert_eq!(from_map.original_bytes(), bytes);
            let clone = from_map.text.clone();
            drop(from_map);
            assert_eq!(&*clone, &*from_read.text, "a clone keeps the mapping");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn line_index_counts_crlf_and_lone_cr() {
        let text = "a\r\nb\rc\nd";
        let index = LineIndex::new(text);
        assert_eq!(index.line_count(), 4);
        assert_eq!(
            index.line_col(text, 3, Encoding::Utf8),
            LineCol { line: 1, col: 0 }
        );
        assert_eq!(
            index.line_col(text, 5, Encoding::Utf8),
            LineCol { line: 2, col: 0 }
        );
        assert_eq!(
            index.line_col(text, 7, Encoding::Utf8),
            LineCol { line: 3, col: 0 }
        );
    }

    #[test]
    fn utf16_columns_and_round_trip() {
        let text = "/* é😀 */ x";
        let index = LineIndex::new(text);
        let x = text.find('x').unwrap() as u32;
        let utf16 = index.line_col(text, x, Encoding::Utf16);
        assert_eq!(utf16.col, 3 + 1 + 2 + 4);
        assert_eq!(index.offset(text, utf16, Encoding::Utf16), x);
        let utf8 = index.line_col(text, x, Encoding::Utf8);
        assert_eq!(index.offset(text, utf8, Encoding::Utf8), x);
    }

    #[test]
    fn offsets_clamp() {
        let text = "ab\ncd";
        let index = LineIndex::new(text);
        assert_eq!(
            index.offset(text, LineCol { line: 0, col: 99 }, Encoding::Utf8),
            2
        );
        assert_eq!(
            index.offset(text, LineCol { line: 9, col: 0 }, Encoding::Utf8),
            5
        );
        assert_eq!(
            index.line_col(text, 99, Encoding::Utf8),
            LineCol { line: 1, col: 2 }
        );
    }
}
