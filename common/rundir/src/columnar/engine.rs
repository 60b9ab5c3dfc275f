//! The Parquet files of `swarm export`, written **and** read here: `trajectory.parquet`
//! and `metrics.parquet` of a run directory (the columns of `trajectory.csv` and
//! `metrics.csv`, values bit for bit; a 2D run without `z` and `vz`), and of a sweep
//! directory `runs.parquet` (one row per run: its id, the varied keys as typed columns,
//! seed, status, error, agents and every summary metric of [`METRICS`]) and
//! `metrics.parquet` (every run's metrics rows, led by its id, varied keys and seed).
//! The run's `config.toml`, its `summary.json` (and the provenance in it) or the sweep's
//! `sweep.toml` ride along as key–value metadata of the file ([`CONFIG_KEY`],
//! [`SUMMARY_KEY`], [`PROVENANCE_KEY`], [`SWEEP_KEY`]).
//!
//! A table is a list of named, typed columns ([`Values`]): `f64` (nullable or not),
//! `i64`, `bool` and UTF-8 strings, stored as Parquet `DOUBLE`, `INT64`, `BOOLEAN` and
//! `BYTE_ARRAY` (String), one column chunk per row group of up to [`ROW_GROUP_ROWS`]
//! rows. Floats that change every row are stored `BYTE_STREAM_SPLIT` (their bytes
//! regrouped by significance, which Snappy then compresses: 2.9× against the CSV text of
//! a 3D trajectory instead of 2.0× plain); repeating columns (times, ids, keys) use
//! dictionaries. Every page is Snappy-compressed.
//!
//! Not for: the CSV files (see [`trajectory`](crate::trajectory),
//! [`metrics`](crate::metrics)), finding the runs of a sweep or what goes in the rows
//! (the `swarm export` command decides), or reading Parquet files of other programs
//! (only the column types above are read).

use crate::error::RunDirError;
use crate::metrics::MetricsRow;
use crate::summary::METRICS;
use crate::trajectory::TrajectoryRow;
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

/// Metadata key: the run's `config.toml`, as text.
pub const CONFIG_KEY: &str = "swarm.config";
/// Metadata key: the `provenance` object of the run's `summary.json`, as JSON text
/// (present only when the summary has one).
pub const PROVENANCE_KEY: &str = "swarm.provenance";
/// Metadata key: the run's whole `summary.json`, as text.
pub const SUMMARY_KEY: &str = "swarm.summary";
/// Metadata key: the sweep's `sweep.toml`, as text.
pub const SWEEP_KEY: &str = "swarm.sweep";
/// Column of the sweep tables: the run's directory relative to the sweep directory
/// (`<point>/seed=<seed>`).
pub const RUN_ID: &str = "run";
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
    fn extend(&mut self, other: &Values) {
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

fn bad(path: &Path, detail: String) -> RunDirError {
    RunDirError::Columnar {
        path: path.to_path_buf(),
        detail,
    }
}

/// Writes a Parquet file row group by row group, through `<path>.tmp` renamed over
/// `path` by [`TableWriter::finish`], so that a reader never sees half a file.
pub struct TableWriter {
    path: PathBuf,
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
            return Err(bad(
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
                return Err(bad(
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
                return Err(bad(&path, "the schema has fewer columns".into()));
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
                return Err(bad(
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
                bad(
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
                                bad(path, format!("column {name} holds a string not in UTF-8"))
                            })?;
                            out.push(s);
                        }
                    }
                }
                _ => {
                    return Err(bad(
                        path,
                        format!("column {name}: reader and schema disagree"),
                    ))
                }
            }
        }
    }
    Ok(Table { columns, metadata })
}

/// The columns of `trajectory.parquet`: those of `trajectory.csv`, without `z` and `vz`
/// in 2D (`dims` = 2).
pub fn trajectory_specs(dims: usize) -> Vec<Spec> {
    let mut s = vec![Spec::new("t", Kind::F64), Spec::new("agent", Kind::I64)];
    for name in ["x", "y", "z", "vx", "vy", "vz"] {
        if dims == 2 && name.ends_with('z') {
            continue;
        }
        s.push(Spec::split(name, Kind::F64));
    }
    s
}

/// Writes `trajectory.parquet` from the rows of a trajectory (as
/// [`trajectory::rows`](crate::trajectory::rows) gives them, one row group at a time in
/// memory). In 2D every `z` and `vz` must be zero, and is not stored. `source` names the
/// CSV in errors. Returns the rows written.
pub fn write_trajectory(
    path: &Path,
    source: &Path,
    rows: impl Iterator<Item = Result<TrajectoryRow, RunDirError>>,
    dims: usize,
    metadata: &[(String, String)],
) -> Result<u64, RunDirError> {
    let specs = trajectory_specs(dims);
    let width = specs.len();
    let mut w = TableWriter::create(path, specs, metadata)?;
    let mut chunk: Vec<TrajectoryRow> = Vec::new();
    let emit = |w: &mut TableWriter, chunk: &mut Vec<TrajectoryRow>| {
        let mut cols = vec![
            Values::F64(chunk.iter().map(|r| r.t).collect()),
            Values::I64(chunk.iter().map(|r| i64::from(r.agent)).collect()),
        ];
        for k in 0..6 {
            if dims == 2 && k % 3 == 2 {
                continue;
            }
            let v = chunk
                .iter()
                .map(|r| if k < 3 { r.pos[k] } else { r.vel[k - 3] })
                .collect();
            cols.push(Values::F64(v));
        }
        debug_assert_eq!(cols.len(), width);
        chunk.clear();
        w.append(&cols)
    };
    for (i, row) in rows.enumerate() {
        let row = row?;
        if dims == 2 && (row.pos[2] != 0.0 || row.vel[2] != 0.0) {
            return Err(bad(
                source,
                format!(
                    "data row {} (t = {}, agent {}) has z = {}, vz = {} in a 2D run",
                    i + 1,
                    row.t,
                    row.agent,
                    row.pos[2],
                    row.vel[2]
                ),
            ));
        }
        chunk.push(row);
        if chunk.len() >= ROW_GROUP_ROWS {
            emit(&mut w, &mut chunk)?;
        }
    }
    emit(&mut w, &mut chunk)?;
    w.finish()
}

fn f64_column<'a>(path: &Path, t: &'a Table, name: &str) -> Result<&'a [f64], RunDirError> {
    match t.column(name) {
        Some(Values::F64(v)) => Ok(v),
        Some(other) => Err(bad(path, format!("column {name} is {:?}", other.kind()))),
        None => Err(bad(path, format!("no column {name}"))),
    }
}

fn opt_column<'a>(path: &Path, t: &'a Table, name: &str) -> Result<&'a [Option<f64>], RunDirError> {
    match t.column(name) {
        Some(Values::OptF64(v)) => Ok(v),
        Some(other) => Err(bad(path, format!("column {name} is {:?}", other.kind()))),
        None => Err(bad(path, format!("no column {name}"))),
    }
}

fn i64_column<'a>(path: &Path, t: &'a Table, name: &str) -> Result<&'a [i64], RunDirError> {
    match t.column(name) {
        Some(Values::I64(v)) => Ok(v),
        Some(other) => Err(bad(path, format!("column {name} is {:?}", other.kind()))),
        None => Err(bad(path, format!("no column {name}"))),
    }
}

/// Reads `trajectory.parquet` back into the rows of `trajectory.csv` (`z` and `vz` are
/// zero when the file has no such columns, as in a 2D run), with the file's metadata.
pub fn read_trajectory(path: &Path) -> Result<(Vec<TrajectoryRow>, Metadata), RunDirError> {
    let t = read_table(path)?;
    let ts = f64_column(path, &t, "t")?;
    let agents = i64_column(path, &t, "agent")?;
    let zero = vec![0.0; ts.len()];
    let get = |name: &str| -> Result<&[f64], RunDirError> {
        match t.column(name) {
            None if name.ends_with('z') => Ok(&zero),
            _ => f64_column(path, &t, name),
        }
    };
    let c = [
        get("x")?,
        get("y")?,
        get("z")?,
        get("vx")?,
        get("vy")?,
        get("vz")?,
    ];
    let mut rows = Vec::with_capacity(ts.len());
    for i in 0..ts.len() {
        let agent = u32::try_from(agents[i])
            .map_err(|_| bad(path, format!("row {i}: agent {} is not an id", agents[i])))?;
        rows.push(TrajectoryRow {
            t: ts[i],
            agent,
            pos: [c[0][i], c[1][i], c[2][i]],
            vel: [c[3][i], c[4][i], c[5][i]],
        });
    }
    Ok((rows, t.metadata))
}

/// The columns of `metrics.csv` as Parquet columns.
pub fn metrics_specs() -> Vec<Spec> {
    vec![
        Spec::new("t", Kind::F64),
        Spec::split("psi_scal", Kind::F64),
        Spec::split("psi_vel", Kind::F64),
        Spec::split("min_dist", Kind::OptF64),
        Spec::split("mean_nn_dist", Kind::OptF64),
        Spec::new("collisions", Kind::I64),
    ]
}

/// The columns of [`metrics_specs`] holding `rows`.
pub fn metrics_values(rows: &[MetricsRow]) -> Vec<Values> {
    vec![
        Values::F64(rows.iter().map(|r| r.t).collect()),
        Values::F64(rows.iter().map(|r| r.psi_scal).collect()),
        Values::F64(rows.iter().map(|r| r.psi_vel).collect()),
        Values::OptF64(rows.iter().map(|r| r.min_dist).collect()),
        Values::OptF64(rows.iter().map(|r| r.mean_nn_dist).collect()),
        Values::I64(
            rows.iter()
                .map(|r| i64::try_from(r.collisions).unwrap_or(i64::MAX))
                .collect(),
        ),
    ]
}

/// Writes a run's `metrics.parquet`. Returns the rows written.
pub fn write_metrics(
    path: &Path,
    rows: &[MetricsRow],
    metadata: &[(String, String)],
) -> Result<u64, RunDirError> {
    write_table(path, metrics_specs(), &metrics_values(rows), metadata)
}

/// The metrics rows of a table that holds the columns of [`metrics_specs`] (a run's
/// `metrics.parquet`, or a sweep's, whose other columns are ignored).
pub fn metrics_rows(path: &Path, t: &Table) -> Result<Vec<MetricsRow>, RunDirError> {
    let ts = f64_column(path, t, "t")?;
    let scal = f64_column(path, t, "psi_scal")?;
    let vel = f64_column(path, t, "psi_vel")?;
    let min = opt_column(path, t, "min_dist")?;
    let nn = opt_column(path, t, "mean_nn_dist")?;
    let coll = i64_column(path, t, "collisions")?;
    (0..ts.len())
        .map(|i| {
            Ok(MetricsRow {
                t: ts[i],
                psi_scal: scal[i],
                psi_vel: vel[i],
                min_dist: min[i],
                mean_nn_dist: nn[i],
                collisions: u64::try_from(coll[i])
                    .map_err(|_| bad(path, format!("row {i}: collisions {} < 0", coll[i])))?,
            })
        })
        .collect()
}

/// Reads a run's `metrics.parquet` back into the rows of `metrics.csv`, with the file's
/// metadata.
pub fn read_metrics(path: &Path) -> Result<(Vec<MetricsRow>, Metadata), RunDirError> {
    let t = read_table(path)?;
    Ok((metrics_rows(path, &t)?, t.metadata))
}

/// The columns that lead every row of a sweep's tables: the run id, each varied key with
/// its type, and the seed.
pub fn sweep_key_specs(keys: &[(String, Kind)]) -> Vec<Spec> {
    let mut s = vec![Spec::new(RUN_ID, Kind::Str)];
    s.extend(keys.iter().map(|(k, kind)| Spec::new(k, *kind)));
    s.push(Spec::new("seed", Kind::I64));
    s
}

/// One run of a sweep as `runs.parquet` holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// Its directory relative to the sweep directory.
    pub id: String,
    /// The value of each varied key, in the order of the keys.
    pub values: Vec<Cell>,
    pub seed: u64,
    /// `completed`, `failed` (or `interrupted`), as `sweep.csv` says.
    pub status: String,
    /// Why it failed (empty otherwise).
    pub error: String,
    pub agents: u32,
    /// Each of [`METRICS`], in order (`None` where the run has none).
    pub metrics: Vec<Option<f64>>,
}

/// The columns of `runs.parquet` for these varied keys: [`sweep_key_specs`], `status`,
/// `error`, `agents` (unless `agents` is itself a varied key), then every metric of
/// [`METRICS`].
pub fn runs_specs(keys: &[(String, Kind)]) -> Vec<Spec> {
    let mut s = sweep_key_specs(keys);
    s.push(Spec::new("status", Kind::Str));
    s.push(Spec::new("error", Kind::Str));
    if !keys.iter().any(|(k, _)| k == "agents") {
        s.push(Spec::new("agents", Kind::I64));
    }
    s.extend(METRICS.iter().map(|m| Spec::new(m.key, Kind::OptF64)));
    s
}

fn seed_i64(seed: u64) -> i64 {
    // Seeds are at most 2^63 - 1 (the configuration's range).
    i64::try_from(seed).unwrap_or(i64::MAX)
}

/// Writes `runs.parquet`: one row per run, in the order given. Returns the rows written.
pub fn write_runs(
    path: &Path,
    keys: &[(String, Kind)],
    runs: &[SweepRun],
    metadata: &[(String, String)],
) -> Result<u64, RunDirError> {
    let specs = runs_specs(keys);
    let mut cols = vec![Values::Str(runs.iter().map(|r| r.id.clone()).collect())];
    for (k, (name, kind)) in keys.iter().enumerate() {
        let mut v = Values::empty(*kind);
        for r in runs {
            let cell = r
                .values
                .get(k)
                .filter(|c| c.kind() == *kind)
                .ok_or_else(|| bad(path, format!("run {}: no {kind:?} value of {name}", r.id)))?;
            v.extend(&Values::repeat(cell, 1));
        }
        cols.push(v);
    }
    cols.push(Values::I64(runs.iter().map(|r| seed_i64(r.seed)).collect()));
    cols.push(Values::Str(runs.iter().map(|r| r.status.clone()).collect()));
    cols.push(Values::Str(runs.iter().map(|r| r.error.clone()).collect()));
    if !keys.iter().any(|(k, _)| k == "agents") {
        cols.push(Values::I64(
            runs.iter().map(|r| i64::from(r.agents)).collect(),
        ));
    }
    for i in 0..METRICS.len() {
        cols.push(Values::OptF64(
            runs.iter()
                .map(|r| r.metrics.get(i).copied().flatten())
                .collect(),
        ));
    }
    write_table(path, specs, &cols, metadata)
}

/// Writes a sweep's `metrics.parquet`: every run's metrics rows, each led by the run's
/// id, varied keys and seed ([`sweep_key_specs`]).
pub struct SweepMetricsWriter {
    keys: Vec<(String, Kind)>,
    w: TableWriter,
}

impl SweepMetricsWriter {
    pub fn create(
        path: &Path,
        keys: &[(String, Kind)],
        metadata: &[(String, String)],
    ) -> Result<SweepMetricsWriter, RunDirError> {
        let mut specs = sweep_key_specs(keys);
        specs.extend(metrics_specs());
        Ok(SweepMetricsWriter {
            keys: keys.to_vec(),
            w: TableWriter::create(path, specs, metadata)?,
        })
    }

    /// Appends the metrics rows of one run.
    pub fn append(&mut self, run: &SweepRun, rows: &[MetricsRow]) -> Result<(), RunDirError> {
        let n = rows.len();
        let mut cols = vec![Values::repeat(&Cell::Str(run.id.clone()), n)];
        for (k, (name, kind)) in self.keys.iter().enumerate() {
            let cell = run
                .values
                .get(k)
                .filter(|c| c.kind() == *kind)
                .ok_or_else(|| {
                    bad(
                        &self.w.path,
                        format!("run {}: no {kind:?} value of {name}", run.id),
                    )
                })?;
            cols.push(Values::repeat(cell, n));
        }
        cols.push(Values::I64(vec![seed_i64(run.seed); n]));
        cols.extend(metrics_values(rows));
        self.w.append(&cols)
    }

    /// Finishes the file; returns the rows written.
    pub fn finish(self) -> Result<u64, RunDirError> {
        self.w.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta() -> Vec<(String, String)> {
        vec![
            (
                CONFIG_KEY.to_string(),
                "agents = 3\n[space]\ndims = 2\n".into(),
            ),
            (PROVENANCE_KEY.to_string(), "{\"host\":\"h\"}".into()),
        ]
    }

    /// Awkward floats: a NaN with a payload, both zeros, the smallest subnormal, 0.1 + 0.2.
    fn awkward() -> Vec<f64> {
        vec![
            f64::from_bits(0x7ff8_0000_0000_1234),
            -0.0,
            0.0,
            5e-324,
            0.1 + 0.2,
            f64::INFINITY,
            -1.0 / 3.0,
        ]
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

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
    fn a_2d_trajectory_has_no_z_columns_and_reads_back_with_zeros() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("trajectory.parquet");
        let rows: Vec<TrajectoryRow> = (0..5)
            .map(|i| TrajectoryRow {
                t: i as f64 * 0.1,
                agent: i % 2,
                pos: [awkward()[i as usize], 1.0 / (i as f64 + 3.0), 0.0],
                vel: [-2.5, awkward()[6 - i as usize], 0.0],
            })
            .collect();
        let src = Path::new("trajectory.csv");
        write_trajectory(&p, src, rows.iter().map(|r| Ok(*r)), 2, &meta()).unwrap();
        let t = read_table(&p).unwrap();
        let names: Vec<&str> = t.columns.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["t", "agent", "x", "y", "vx", "vy"]);
        let (back, m) = read_trajectory(&p).unwrap();
        assert_eq!(m, meta());
        assert_eq!(back.len(), rows.len());
        for (a, b) in back.iter().zip(&rows) {
            assert_eq!(bits(&a.pos), bits(&b.pos));
            assert_eq!(bits(&a.vel), bits(&b.vel));
            assert_eq!((a.t.to_bits(), a.agent), (b.t.to_bits(), b.agent));
        }
        // In 3D the z columns are kept.
        write_trajectory(&p, src, rows.iter().map(|r| Ok(*r)), 3, &[]).unwrap();
        assert_eq!(read_table(&p).unwrap().columns.len(), 8);
        // A 2D run with a z off the plane is refused, naming the row.
        let mut off = rows.clone();
        off[3].pos[2] = 1e-9;
        let e = write_trajectory(&p, src, off.iter().map(|r| Ok(*r)), 2, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("data row 4") && e.contains("2D"), "{e}");
        assert!(!dir.path().join("trajectory.parquet.tmp").exists());
    }

    #[test]
    fn metrics_with_empty_distances_read_back_and_sweep_rows_carry_their_keys() {
        let dir = tempfile::tempdir().unwrap();
        let rows = vec![
            MetricsRow {
                t: 0.0,
                psi_scal: -0.07,
                psi_vel: 2.0,
                min_dist: None,
                mean_nn_dist: None,
                collisions: 0,
            },
            MetricsRow {
                t: 0.1,
                psi_scal: 0.1 + 0.2,
                psi_vel: 1.0 / 3.0,
                min_dist: Some(5e-324),
                mean_nn_dist: Some(7.5),
                collisions: 12,
            },
        ];
        let p = dir.path().join("metrics.parquet");
        write_metrics(&p, &rows, &meta()).unwrap();
        assert_eq!(read_metrics(&p).unwrap(), (rows.clone(), meta()));

        let keys = vec![
            ("flocking.friction".to_string(), Kind::F64),
            ("agents".to_string(), Kind::I64),
            ("clock.phase".to_string(), Kind::Str),
        ];
        let run = |id: &str, friction: f64, seed: u64| SweepRun {
            id: id.into(),
            values: vec![Cell::F64(friction), Cell::I64(10), Cell::Str("sync".into())],
            seed,
            status: "completed".into(),
            error: String::new(),
            agents: 10,
            metrics: (0..METRICS.len())
                .map(|i| (i != 2).then_some(i as f64))
                .collect(),
        };
        let runs = [run("a/seed=1", 20.0, 1), run("b/seed=2", 0.5, 2)];
        let rp = dir.path().join("runs.parquet");
        write_runs(&rp, &keys, &runs, &[]).unwrap();
        let t = read_table(&rp).unwrap();
        assert_eq!(
            t.column("flocking.friction"),
            Some(&Values::F64(vec![20.0, 0.5]))
        );
        assert_eq!(t.column("agents"), Some(&Values::I64(vec![10, 10])));
        assert_eq!(
            t.column("clock.phase"),
            Some(&Values::Str(vec!["sync".into(), "sync".into()]))
        );
        assert_eq!(t.column("seed"), Some(&Values::I64(vec![1, 2])));
        // `agents` is a varied key here, so it is not repeated.
        assert_eq!(t.columns.iter().filter(|c| c.name == "agents").count(), 1);
        assert_eq!(
            t.column("mean_nn_dist_mean"),
            Some(&Values::OptF64(vec![None, None]))
        );
        assert_eq!(
            t.column("collisions"),
            Some(&Values::OptF64(vec![Some(4.0); 2]))
        );

        let mp = dir.path().join("sweep-metrics.parquet");
        let mut w = SweepMetricsWriter::create(&mp, &keys, &[]).unwrap();
        w.append(&runs[0], &rows).unwrap();
        w.append(&runs[1], &rows[1..]).unwrap();
        assert_eq!(w.finish().unwrap(), 3);
        let t = read_table(&mp).unwrap();
        assert_eq!(
            t.column(RUN_ID),
            Some(&Values::Str(vec![
                "a/seed=1".into(),
                "a/seed=1".into(),
                "b/seed=2".into()
            ]))
        );
        assert_eq!(
            t.column("flocking.friction"),
            Some(&Values::F64(vec![20.0, 20.0, 0.5]))
        );
        let back = metrics_rows(&mp, &t).unwrap();
        assert_eq!(back, [rows.clone(), rows[1..].to_vec()].concat());
        // A run whose key has another type is refused.
        let mut w = SweepMetricsWriter::create(&mp, &keys, &[]).unwrap();
        let mut wrong = runs[0].clone();
        wrong.values[1] = Cell::F64(10.0);
        let e = w.append(&wrong, &rows).unwrap_err().to_string();
        assert!(e.contains("agents"), "{e}");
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
