//! `trajectory.csv`: `t,agent,x,y,z,vx,vy,vz`, the **true** state of every agent at every
//! recorded instant, agents in id order within an instant.
//! Not for: what is recorded when (the world's recorder decides).

use crate::rows::{count, data_lines, number, read_text};
use crate::{RunDirError, TimeFormat};
use std::io::Write;
use std::path::Path;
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

/// Every row of `text` (the contents of `path`, named in errors).
pub fn parse(path: &Path, text: &str) -> Result<Vec<TrajectoryRow>, RunDirError> {
    data_lines(path, text, HEADER)?
        .into_iter()
        .map(|(n, f)| {
            let agent = count(path, n, "agent", f[1])?;
            let agent = u32::try_from(agent).map_err(|_| {
                crate::rows::row_error(path, n, format!("agent {agent} is not an id"))
            })?;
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
        })
        .collect()
}

/// Reads `path`.
pub fn read(path: &Path) -> Result<Vec<TrajectoryRow>, RunDirError> {
    parse(path, &read_text(path)?)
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
