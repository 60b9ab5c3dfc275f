//! `trajectory.csv`: `t,agent,x,y,z,vx,vy,vz`, the **true** state of every agent at every
//! recorded instant, agents in id order within an instant.
//! Not for: what is recorded when (the world's recorder decides).

use crate::error::RunDirError;
use crate::rows::{count, data_lines, number, read_text, row_error};
use crate::time::TimeFormat;
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use swarm_model::Vec3;

/// The header line.
pub const HEADER: &str = "t,agent,x,y,z,vx,vy,vz";

/// One agent at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    pub t: f64,
    pub agent: u32,
    pub pos: [f64; 3],
    pub vel: [f64; 3],
}

/// Writes the header line.
pub fn write_header(w: &mut impl Write) -> std::io::Result<()> {
    writeln!(w, "{HEADER}")
}

/// Writes the rows of one instant `t`: agent `i` at `pos[i]` with `vel[i]`.
pub fn write_instant(
    w: &mut impl Write,
    time: TimeFormat,
    t: f64,
    pos: &[Vec3],
    vel: &[Vec3],
) -> std::io::Result<()> {
    let d = time.decimals();
    for (i, (p, v)) in pos.iter().zip(vel).enumerate() {
        writeln!(
            w,
            "{t:.d$},{i},{},{},{},{},{},{}",
            p.x, p.y, p.z, v.x, v.y, v.z
        )?;
    }
    Ok(())
}

/// One data line (`n`, 1-based) split into its fields.
fn row(path: &Path, n: usize, f: &[&str]) -> Result<TrajectoryRow, RunDirError> {
    let agent = count(path, n, "agent", f[1])?;
    let agent = u32::try_from(agent)
        .map_err(|_| row_error(path, n, format!("agent {agent} is not an id")))?;
    let mut x = [0.0; 6];
    for (k, name) in ["x", "y", "z", "vx", "vy", "vz"].iter().enumerate() {
        x[k] = number(path, n, name, f[2 + k])?;
    }
    Ok(TrajectoryRow {
        t: number(path, n, "t", f[0])?,
        agent,
        pos: [x[0], x[1], x[2]],
        vel: [x[3], x[4], x[5]],
    })
}

/// Every row of `text` (the contents of `path`, named in errors).
pub fn parse(path: &Path, text: &str) -> Result<Vec<TrajectoryRow>, RunDirError> {
    data_lines(path, text, HEADER)?
        .into_iter()
        .map(|(n, f)| row(path, n, &f))
        .collect()
}

/// Reads `path` whole.
pub fn read(path: &Path) -> Result<Vec<TrajectoryRow>, RunDirError> {
    parse(path, &read_text(path)?)
}

/// The rows of a trajectory file one at a time, for files too large to hold (a long run
/// of many agents): the same checks and the same tolerance of a cut last line as
/// [`parse`], which it agrees with row for row.
pub struct Rows<R> {
    path: PathBuf,
    lines: std::io::Lines<R>,
    /// The next non-blank line and its number, read ahead to know which line is last.
    ahead: Option<(usize, String)>,
    n: usize,
}

/// Opens `path` and checks its header.
pub fn rows(path: &Path) -> Result<Rows<BufReader<File>>, RunDirError> {
    let f = File::open(path).map_err(RunDirError::io(path))?;
    let mut lines = BufReader::with_capacity(1 << 16, f).lines();
    let first = lines.next().transpose().map_err(RunDirError::io(path))?;
    let first = first.unwrap_or_default();
    if first.trim() != HEADER {
        return Err(RunDirError::Header {
            path: path.to_path_buf(),
            found: first,
            expected: HEADER,
        });
    }
    let mut r = Rows {
        path: path.to_path_buf(),
        lines,
        ahead: None,
        n: 1,
    };
    r.ahead = r.read_ahead().transpose().ok().flatten();
    Ok(r)
}

impl<R: BufRead> Rows<R> {
    fn read_ahead(&mut self) -> Option<Result<(usize, String), RunDirError>> {
        loop {
            let line = match self.lines.next()? {
                Ok(l) => l,
                Err(e) => return Some(Err(RunDirError::io(&self.path)(e))),
            };
            self.n += 1;
            if !line.trim().is_empty() {
                return Some(Ok((self.n, line)));
            }
        }
    }
}

impl<R: BufRead> Iterator for Rows<R> {
    type Item = Result<TrajectoryRow, RunDirError>;

    fn next(&mut self) -> Option<Self::Item> {
        let (n, line) = self.ahead.take()?;
        match self.read_ahead() {
            Some(Ok(next)) => self.ahead = Some(next),
            Some(Err(e)) => return Some(Err(e)),
            None => {}
        }
        let last = self.ahead.is_none();
        let f: Vec<&str> = line.split(',').collect();
        let width = HEADER.split(',').count();
        if f.len() != width {
            if last {
                return None; // a write cut short by a kill
            }
            let what = format!("{} fields, expected {width}", f.len());
            return Some(Err(row_error(&self.path, n, what)));
        }
        Some(row(&self.path, n, &f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_rows_read_back_exactly() {
        let pos = [Vec3::new(0.1, -2.5, 0.0), Vec3::new(1e-17, 3.0, 7.25)];
        let vel = [Vec3::new(1.0 / 3.0, 0.0, -0.0), Vec3::new(2.0, -1.5, 0.5)];
        let mut buf = Vec::new();
        write_header(&mut buf).unwrap();
        write_instant(&mut buf, TimeFormat::for_step(0.01), 0.3, &pos, &vel).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(
            text.starts_with("t,agent,x,y,z,vx,vy,vz\n0.30,0,0.1,-2.5,0,"),
            "{text}"
        );
        let rows = parse(Path::new("trajectory.csv"), &text).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].agent, 1);
        assert_eq!(rows[1].pos, [1e-17, 3.0, 7.25]);
        assert_eq!(rows[0].vel[0], 1.0 / 3.0);
        assert_eq!(rows[0].t, 0.3);
    }

    #[test]
    fn streamed_rows_agree_with_the_whole_file_and_drop_a_cut_last_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("trajectory.csv");
        let text = "t,agent,x,y,z,vx,vy,vz\n0.0,0,1,2,3,4,5,6\n\n0.0,1,1e-3,2,3,4,5,-6\n0.1,0,1,2";
        std::fs::write(&p, text).unwrap();
        let streamed: Vec<TrajectoryRow> = rows(&p).unwrap().map(|r| r.unwrap()).collect();
        assert_eq!(streamed, parse(&p, text).unwrap());
        assert_eq!(streamed.len(), 2);
        assert_eq!(streamed[1].vel[2], -6.0);
        std::fs::write(&p, "t,agent,x,y,z,vx,vy,vz\n0.0,0,1\n0.1,0,1,2,3,4,5,6\n").unwrap();
        let e = rows(&p).unwrap().next().unwrap().unwrap_err().to_string();
        assert!(
            e.contains("line 2") && e.contains("3 fields, expected 8"),
            "{e}"
        );
        std::fs::write(&p, "t,x\n").unwrap();
        assert!(rows(&p).is_err());
    }

    #[test]
    fn a_cut_last_line_is_dropped_a_cut_middle_line_is_an_error() {
        let p = Path::new("trajectory.csv");
        let ok = "t,agent,x,y,z,vx,vy,vz\n0.0,0,1,2,3,4,5,6\n0.1,0,1,2";
        assert_eq!(parse(p, ok).unwrap().len(), 1);
        let bad = "t,agent,x,y,z,vx,vy,vz\n0.0,0,1,2\n0.1,0,1,2,3,4,5,6\n";
        let e = parse(p, bad).unwrap_err().to_string();
        assert!(
            e.contains("line 2") && e.contains("4 fields, expected 8"),
            "{e}"
        );
        let e = parse(p, "t,x\n").unwrap_err().to_string();
        assert!(e.contains("t,agent,x,y,z,vx,vy,vz"), "{e}");
        let e = parse(
            p,
            "t,agent,x,y,z,vx,vy,vz\n0.0,zero,1,2,3,4,5,6\n1,1,1,1,1,1,1,1\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("agent \"zero\""), "{e}");
    }
}
