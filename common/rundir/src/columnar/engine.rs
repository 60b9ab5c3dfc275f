//! The Parquet table engine under the files of `swarm export`: a table is a list of
//! named, typed columns ([`Values`]): `f64` (nullable or not), `i64`, `bool` and UTF-8
//! strings, stored as Parquet `DOUBLE`, `INT64`, `BOOLEAN` and `BYTE_ARRAY` (String), one
//! column chunk per row group of up to [`ROW_GROUP_ROWS`] rows. Floats that change every
//! row are stored `BYTE_STREAM_SPLIT` (their bytes regrouped by significance, which
//! Snappy then compresses: 2.9× against the CSV text of a 3D trajectory instead of 2.0×
//! plain); repeating columns (times, ids, keys) use dictionaries. Every page is
//! Snappy-compressed. Written row group by row group ([`TableWriter`]) through a
//! temporary file, read back whole ([`read_table`]) with the file's key–value metadata.
//! Not for: which columns a file has (each file's schema is a module of its own beside
//! this one), or reading Parquet files of other programs (only the column types above
//! are read).

use crate::error::RunDirError;
use ::parquet::basic::{Compression, Encoding, LogicalType, Repetition, Type as PhysicalType};
use ::parquet::column::reader::ColumnReader;
use ::parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::reader::{FileReader, SerializedFileReader};
use ::parquet::file::writer::SerializedFileWriter;
use ::parquet::schema::types::{ColumnPath, Type};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Rows per row group: a trajectory of 1000 agents over 600 s (6 million rows) is six
/// groups, and a writer holds at most one group's columns in memory.
pub const ROW_GROUP_ROWS: usize = 1 << 20;

/// The key–value metadata of a file, in the order written.
pub type Metadata = Vec<(String, String)>;

/// The type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    F64,
    /// `f64` or null (an empty CSV field).
    OptF64,
    I64,
    Bool,
    Str,
}

/// The values of one column.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    F64(Vec<f64>),
    OptF64(Vec<Option<f64>>),
    I64(Vec<i64>),
    Bool(Vec<bool>),
    Str(Vec<String>),
}

impl Values {
    pub fn kind(&self) -> Kind {
        match self {
            Values::F64(_) => Kind::F64,
            Values::OptF64(_) => Kind::OptF64,
            Values::I64(_) => Kind::I64,
            Values::Bool(_) => Kind::Bool,
            Values::Str(_) => Kind::Str,
        }
    }

    /// An empty column of `kind`.
    pub fn empty(kind: Kind) -> Values {
        match kind {
            Kind::F64 => Values::F64(Vec::new()),
            Kind::OptF64 => Values::OptF64(Vec::new()),
            Kind::I64 => Values::I64(Vec::new()),
            Kind::Bool => Values::Bool(Vec::new()),
            Kind::Str => Values::Str(Vec::new()),
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::OptF64(v) => v.len(),
            Values::I64(v) => v.len(),
            Values::Bool(v) => v.len(),
            Values::Str(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends `other` (of the same kind).
    pub(super) fn extend(&mut self, other: &Values) {
        match (self, other) {
            (Values::F64(a), Values::F64(b)) => a.extend_from_slice(b),
            (Values::OptF64(a), Values::OptF64(b)) => a.extend_from_slice(b),
            (Values::I64(a), Values::I64(b)) => a.extend_from_slice(b),
            (Values::Bool(a), Values::Bool(b)) => a.extend_from_slice(b),
            (Values::Str(a), Values::Str(b)) => a.extend(b.iter().cloned()),
            (a, b) => unreachable!("{:?} extended with {:?}", a.kind(), b.kind()),
        }
    }

    /// `n` copies of one value: a run's id, key or seed beside each of its rows.
    pub fn repeat(cell: &Cell, n: usize) -> Values {
        match cell {
            Cell::F64(x) => Values::F64(vec![*x; n]),
            Cell::I64(x) => Values::I64(vec![*x; n]),
            Cell::Bool(x) => Values::Bool(vec![*x; n]),
            Cell::Str(x) => Values::Str(vec![x.clone(); n]),
        }
    }
}

/// One value of a typed column: a varied key of a sweep as the key's type.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    F64(f64),
    I64(i64),
    Bool(bool),
    Str(String),
}

impl Cell {
    pub fn kind(&self) -> Kind {
        match self {
            Cell::F64(_) => Kind::F64,
            Cell::I64(_) => Kind::I64,
            Cell::Bool(_) => Kind::Bool,
            Cell::Str(_) => Kind::Str,
        }
    }
}

/// A column read back: its name and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub name: String,
    pub values: Values,
}

impl Column {
    pub fn new(name: &str, values: Values) -> Column {
        Column {
            name: name.to_string(),
            values,
        }
    }
}

/// A whole table read back, with its file's key–value metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub columns: Vec<Column>,
    pub metadata: Metadata,
}

impl Table {
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Values> {
        self.columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| &c.values)
    }

    /// The metadata value of `key`.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Rows (the length of the first column; every column has the same).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }
}

/// One column of a table being written: name, type, and whether its values change every
/// row (stored byte-stream-split, no dictionary).
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub name: String,
    pub kind: Kind,
    pub split: bool,
}

impl Spec {
    pub fn new(name: &str, kind: Kind) -> Spec {
        Spec {
            name: name.to_string(),
            kind,
            split: false,
        }
    }

    /// A float column whose values change every row.
    pub fn split(name: &str, kind: Kind) -> Spec {
        Spec {
            name: name.to_string(),
            kind,
            split: true,
        }
    }
}

fn pq_error(path: &Path) -> impl Fn(::parquet::errors::ParquetError) -> RunDirError + '_ {
    move |e| RunDirError::Columnar {
        path: path.to_path_buf(),
        detail: e.to_string(),
    }
}

/// Writes a Parquet file row group by row group, through `<path>.tmp` renamed over
/// `path` by [`TableWriter::finish`], so that a reader never sees half a file.
pub struct TableWriter {
    pub(super) path: PathBuf,
    tmp: PathBuf,
    specs: Vec<Spec>,
    inner: Option<SerializedFileWriter<File>>,
    buffer: Vec<Values>,
    rows: u64,
}

impl TableWriter {
    /// Creates `<path>.tmp` with the columns `specs` and the key–value `metadata`.
    pub fn create(
        path: &Path,
        specs: Vec<Spec>,
        metadata: &[(String, String)],
    ) -> Result<TableWriter, RunDirError> {
        let mut fields = Vec::new();
        for s in &specs {
            let (physical, repetition) = match s.kind {
                Kind::F64 => (PhysicalType::DOUBLE, Repetition::REQUIRED),
                Kind::OptF64 => (PhysicalType::DOUBLE, Repetition::OPTIONAL),
                Kind::I64 => (PhysicalType::INT64, Repetition::REQUIRED),
                Kind::Bool => (PhysicalType::BOOLEAN, Repetition::REQUIRED),
                Kind::Str => (PhysicalType::BYTE_ARRAY, Repetition::REQUIRED),
            };
            let logical = (s.kind == Kind::Str).then_some(LogicalType::String);
            let field = Type::primitive_type_builder(&s.name, physical)
                .with_repetition(repetition)
                .with_logical_type(logical)
                .build()
                .map_err(pq_error(path))?;
            fields.push(Arc::new(field));
        }
        let schema = Type::group_type_builder("schema")
            .with_fields(fields)
            .build()
            .map_err(pq_error(path))?;
        let kv: Vec<KeyValue> = metadata
            .iter()
            .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
            .collect();
        let mut props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            .set_key_value_metadata(Some(kv));
        for s in specs.iter().filter(|s| s.split) {
            let col = ColumnPath::from(s.name.as_str());
            props = props
                .set_column_dictionary_enabled(col.clone(), false)
                .set_column_encoding(col, Encoding::BYTE_STREAM_SPLIT);
        }
        let tmp = path.with_extension("parquet.tmp");
        let file = File::create(&tmp).map_err(RunDirError::io(&tmp))?;
        let inner = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props.build()))
            .map_err(pq_error(path))?;
        let buffer = specs.iter().map(|s| Values::empty(s.kind)).collect();
        Ok(TableWriter {
            path: path.to_path_buf(),
            tmp,
            specs,
            inner: Some(inner),
            buffer,
            rows: 0,
        })
    }

    /// Appends rows: one [`Values`] per column, in the order and of the kinds of the
    /// specs, all of one length. Writes a row group whenever [`ROW_GROUP_ROWS`] are held.
    pub fn append(&mut self, columns: &[Values]) -> Result<(), RunDirError> {
        if columns.len() != self.specs.len() {
            return Err(RunDirError::columnar(
                &self.path,
                format!(
                    "{} columns appended to a table of {}",
                    columns.len(),
                    self.specs.len()
                ),
            ));
        }
        let n = columns.first().map_or(0, Values::len);
        for (c, s) in columns.iter().zip(&self.specs) {
            if c.kind() != s.kind || c.len() != n {
                return Err(RunDirError::columnar(
                    &self.path,
                    format!(
                        "column {} given {} {:?} values, expected {n} {:?}",
                        s.name,
                        c.len(),
                        c.kind(),
                        s.kind
                    ),
                ));
            }
        }
        for (b, c) in self.buffer.iter_mut().zip(columns) {
            b.extend(c);
        }
        self.rows += n as u64;
        if self.buffer.first().map_or(0, Values::len) >= ROW_GROUP_ROWS {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes the held rows as one row group.
    fn flush(&mut self) -> Result<(), RunDirError> {
        let path = self.path.clone();
        let err = pq_error(&path);
        if self.buffer.first().is_none_or(Values::is_empty) {
            return Ok(());
        }
        let Some(w) = self.inner.as_mut() else {
            return Ok(());
        };
        let mut rg = w.next_row_group().map_err(&err)?;
        for values in &mut self.buffer {
            let Some(mut col) = rg.next_column().map_err(&err)? else {
                return Err(RunDirError::columnar(
                    &path,
                    "the schema has fewer columns".into(),
                ));
            };
            match &*values {
                Values::F64(v) => {
                    col.typed::<DoubleType>()
                        .write_batch(v, None, None)
                        .map_err(&err)?;
                }
                Values::OptF64(v) => {
                    let defs: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                    let present: Vec<f64> = v.iter().flatten().copied().collect();
                    col.typed::<DoubleType>()
                        .write_batch(&present, Some(&defs), None)
                        .map_err(&err)?;
                }
                Values::I64(v) => {
                    col.typed::<Int64Type>()
                        .write_batch(v, None, None)
                        .map_err(&err)?;
                }
                Values::Bool(v) => {
                    col.typed::<BoolType>()
                        .write_batch(v, None, None)
                        .map_err(&err)?;
                }
                Values::Str(v) => {
                    let bytes: Vec<ByteArray> =
                        v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                    col.typed::<ByteArrayType>()
                        .write_batch(&bytes, None, None)
                        .map_err(&err)?;
                }
            }
            col.close().map_err(&err)?;
            *values = Values::empty(values.kind());
        }
        rg.close().map_err(&err)?;
        Ok(())
    }

    /// Writes the last row group and the footer, and renames the file into place.
    /// Returns the rows written.
    pub fn finish(mut self) -> Result<u64, RunDirError> {
        self.flush()?;
        if let Some(w) = self.inner.take() {
            w.close().map_err(pq_error(&self.path))?;
        }
        std::fs::rename(&self.tmp, &self.path).map_err(RunDirError::io(&self.path))?;
        Ok(self.rows)
    }
}

impl Drop for TableWriter {
    /// A writer dropped without [`TableWriter::finish`] (an error on the way) leaves no
    /// temporary file behind.
    fn drop(&mut self) {
        if self.inner.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes a whole table (a column of `columns` per spec) in one go.
pub fn write_table(
    path: &Path,
    specs: Vec<Spec>,
    columns: &[Values],
    metadata: &[(String, String)],
) -> Result<u64, RunDirError> {
    let mut w = TableWriter::create(path, specs, metadata)?;
    w.append(columns)?;
    w.finish()
}

/// Reads a Parquet file this module wrote: every column and the key–value metadata.
pub fn read_table(path: &Path) -> Result<Table, RunDirError> {
    let err = pq_error(path);
    let file = File::open(path).map_err(RunDirError::io(path))?;
    let reader = SerializedFileReader::new(file).map_err(&err)?;
    let meta = reader.metadata();
    let metadata = meta
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|e| (e.key.clone(), e.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    let schema = meta.file_metadata().schema_descr();
    let mut columns: Vec<Column> = Vec::new();
    for i in 0..schema.num_columns() {
        let c = schema.column(i);
        let optional = c.max_def_level() > 0;
        let kind = match (c.physical_type(), optional) {
            (PhysicalType::DOUBLE, false) => Kind::F64,
            (PhysicalType::DOUBLE, true) => Kind::OptF64,
            (PhysicalType::INT64, false) => Kind::I64,
            (PhysicalType::BOOLEAN, false) => Kind::Bool,
            (PhysicalType::BYTE_ARRAY, false) => Kind::Str,
            (t, o) => {
                let what = if o { "nullable " } else { "" };
                return Err(RunDirError::columnar(
                    path,
                    format!(
                        "column {} is {what}{t}, which swarm does not write",
                        c.name()
                    ),
                ));
            }
        };
        columns.push(Column::new(c.name(), Values::empty(kind)));
    }
    const BATCH: usize = 1 << 16;
    for g in 0..reader.num_row_groups() {
        let rg = reader.get_row_group(g).map_err(&err)?;
        let rows = usize::try_from(rg.metadata().num_rows()).unwrap_or(0);
        for (i, column) in columns.iter_mut().enumerate() {
            let name = column.name.clone();
            let short = |got: usize| {
                RunDirError::columnar(
                    path,
                    format!("column {name} of row group {g} holds {got} of {rows} rows"),
                )
            };
            match (rg.get_column_reader(i).map_err(&err)?, &mut column.values) {
                (ColumnReader::DoubleColumnReader(mut r), Values::F64(out)) => {
                    let start = out.len();
                    while out.len() - start < rows {
                        let (n, _, _) = r.read_records(BATCH, None, None, out).map_err(&err)?;
                        if n == 0 {
                            return Err(short(out.len() - start));
                        }
                    }
                }
                (ColumnReader::DoubleColumnReader(mut r), Values::OptF64(out)) => {
                    let start = out.len();
                    while out.len() - start < rows {
                        let (mut defs, mut vals) = (Vec::new(), Vec::new());
                        let (n, _, _) = r
                            .read_records(BATCH, Some(&mut defs), None, &mut vals)
                            .map_err(&err)?;
                        if n == 0 {
                            return Err(short(out.len() - start));
                        }
                        let mut vals = vals.into_iter();
                        for d in defs {
                            out.push(if d > 0 { vals.next() } else { None });
                        }
                    }
                }
                (ColumnReader::Int64ColumnReader(mut r), Values::I64(out)) => {
                    let start = out.len();
                    while out.len() - start < rows {
                        let (n, _, _) = r.read_records(BATCH, None, None, out).map_err(&err)?;
                        if n == 0 {
                            return Err(short(out.len() - start));
                        }
                    }
                }
                (ColumnReader::BoolColumnReader(mut r), Values::Bool(out)) => {
                    let start = out.len();
                    while out.len() - start < rows {
                        let (n, _, _) = r.read_records(BATCH, None, None, out).map_err(&err)?;
                        if n == 0 {
                            return Err(short(out.len() - start));
                        }
                    }
                }
                (ColumnReader::ByteArrayColumnReader(mut r), Values::Str(out)) => {
                    let start = out.len();
                    while out.len() - start < rows {
                        let mut vals: Vec<ByteArray> = Vec::new();
                        let (n, _, _) =
                            r.read_records(BATCH, None, None, &mut vals).map_err(&err)?;
                        if n == 0 {
                            return Err(short(out.len() - start));
                        }
                        for v in vals {
                            let s = String::from_utf8(v.data().to_vec()).map_err(|_| {
                                RunDirError::columnar(
                                    path,
                                    format!("column {name} holds a string not in UTF-8"),
                                )
                            })?;
                            out.push(s);
                        }
                    }
                }
                _ => {
                    return Err(RunDirError::columnar(
                        path,
                        format!("column {name}: reader and schema disagree"),
                    ))
                }
            }
        }
    }
    Ok(Table { columns, metadata })
}

/// The `f64` column `name` of `t` (read from `path`), or an error naming both.
pub(super) fn f64_column<'a>(
    path: &Path,
    t: &'a Table,
    name: &str,
) -> Result<&'a [f64], RunDirError> {
    match t.column(name) {
        Some(Values::F64(v)) => Ok(v),
        Some(other) => Err(RunDirError::columnar(
            path,
            format!("column {name} is {:?}", other.kind()),
        )),
        None => Err(RunDirError::columnar(path, format!("no column {name}"))),
    }
}

/// The nullable `f64` column `name` of `t`, likewise.
pub(super) fn opt_column<'a>(
    path: &Path,
    t: &'a Table,
    name: &str,
) -> Result<&'a [Option<f64>], RunDirError> {
    match t.column(name) {
        Some(Values::OptF64(v)) => Ok(v),
        Some(other) => Err(RunDirError::columnar(
            path,
            format!("column {name} is {:?}", other.kind()),
        )),
        None => Err(RunDirError::columnar(path, format!("no column {name}"))),
    }
}

/// The `i64` column `name` of `t`, likewise.
pub(super) fn i64_column<'a>(
    path: &Path,
    t: &'a Table,
    name: &str,
) -> Result<&'a [i64], RunDirError> {
    match t.column(name) {
        Some(Values::I64(v)) => Ok(v),
        Some(other) => Err(RunDirError::columnar(
            path,
            format!("column {name} is {:?}", other.kind()),
        )),
        None => Err(RunDirError::columnar(path, format!("no column {name}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::columnar::keys::{CONFIG_KEY, PROVENANCE_KEY};
    use crate::columnar::test_data::{awkward, bits, meta};

    #[test]
    fn every_kind_of_column_reads_back_bit_for_bit_with_its_metadata() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.parquet");
        let f = awkward();
        let n = f.len();
        let specs = vec![
            Spec::split("f", Kind::F64),
            Spec::new("o", Kind::OptF64),
            Spec::new("i", Kind::I64),
            Spec::new("b", Kind::Bool),
            Spec::new("s", Kind::Str),
        ];
        let opt: Vec<Option<f64>> = f
            .iter()
            .enumerate()
            .map(|(i, x)| (i % 2 == 0).then_some(*x))
            .collect();
        let cols = vec![
            Values::F64(f.clone()),
            Values::OptF64(opt.clone()),
            Values::I64((0..n as i64).map(|i| i64::MIN + i).collect()),
            Values::Bool((0..n).map(|i| i % 3 == 0).collect()),
            Values::Str((0..n).map(|i| format!("ψ,{i}\"")).collect()),
        ];
        assert_eq!(write_table(&p, specs, &cols, &meta()).unwrap(), n as u64);
        assert!(!dir.path().join("t.parquet.tmp").exists());
        let t = read_table(&p).unwrap();
        let names: Vec<&str> = t.columns.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["f", "o", "i", "b", "s"]);
        let Some(Values::F64(back)) = t.column("f") else {
            panic!("f is not f64")
        };
        assert_eq!(bits(back), bits(&f));
        let Some(Values::OptF64(o)) = t.column("o") else {
            panic!("o is not nullable f64")
        };
        let ob: Vec<Option<u64>> = o.iter().map(|x| x.map(f64::to_bits)).collect();
        let oe: Vec<Option<u64>> = opt.iter().map(|x| x.map(f64::to_bits)).collect();
        assert_eq!(ob, oe);
        assert_eq!(t.column("i"), Some(&cols[2]));
        assert_eq!(t.column("b"), Some(&cols[3]));
        assert_eq!(t.column("s"), Some(&cols[4]));
        assert_eq!(t.meta(CONFIG_KEY), Some("agents = 3\n[space]\ndims = 2\n"));
        assert_eq!(t.meta(PROVENANCE_KEY), Some("{\"host\":\"h\"}"));
    }

    #[test]
    fn a_table_larger_than_a_row_group_is_split_and_read_back_whole() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.parquet");
        let n = ROW_GROUP_ROWS + 1234;
        let mut w = TableWriter::create(&p, vec![Spec::split("x", Kind::F64)], &[]).unwrap();
        // In three appends, crossing the group boundary in the middle one.
        let xs: Vec<f64> = (0..n).map(|i| i as f64 * 0.37).collect();
        let (a, rest) = xs.split_at(1000);
        let (b, c) = rest.split_at(ROW_GROUP_ROWS);
        for part in [a, b, c] {
            w.append(&[Values::F64(part.to_vec())]).unwrap();
        }
        assert_eq!(w.finish().unwrap(), n as u64);
        let t = read_table(&p).unwrap();
        assert_eq!(t.column("x"), Some(&Values::F64(xs)));
    }

    #[test]
    fn a_file_that_is_not_parquet_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.parquet");
        std::fs::write(&p, "t,agent\n0,1\n").unwrap();
        let e = read_table(&p).unwrap_err().to_string();
        assert!(e.contains("x.parquet"), "{e}");
    }
}
