//! `trajectory.parquet` of a run directory: the columns of `trajectory.csv`, values bit
//! for bit, without `z` and `vz` in a 2D run; written from the CSV's rows a row group at
//! a time, and read back into them.
//! Not for: `trajectory.csv` itself (see [`trajectory`](crate::trajectory)).

use super::engine::{
    f64_column, i64_column, read_table, Kind, Metadata, Spec, TableWriter, Values, ROW_GROUP_ROWS,
};
use crate::error::RunDirError;
use crate::trajectory::TrajectoryRow;
use std::path::Path;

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
            return Err(RunDirError::columnar(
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
        let agent = u32::try_from(agents[i]).map_err(|_| {
            RunDirError::columnar(path, format!("row {i}: agent {} is not an id", agents[i]))
        })?;
        rows.push(TrajectoryRow {
            t: ts[i],
            agent,
            pos: [c[0][i], c[1][i], c[2][i]],
            vel: [c[3][i], c[4][i], c[5][i]],
        });
    }
    Ok((rows, t.metadata))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::columnar::test_data::{awkward, bits, meta};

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
}
