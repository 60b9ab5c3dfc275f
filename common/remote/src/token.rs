//! The run's token: 128 random bits as 32 hex digits, in a file only its owner can read
//! (mode 0600), which the supervisor writes into the run directory (or the user gives
//! with `swarm run --token-file`) and every remote agent is given too. Read back with
//! surrounding white space trimmed; compared in constant time.
//! Not for: checking a hello (see `gate`).

use crate::error::RemoteError;
use std::path::Path;

/// The token in `path` (its first line, trimmed); an empty one is refused.
pub fn read(path: &Path) -> Result<String, RemoteError> {
    let text = std::fs::read_to_string(path).map_err(|source| RemoteError::ReadToken {
        path: path.to_path_buf(),
        source,
    })?;
    let token = text.lines().next().unwrap_or("").trim().to_string();
    if token.is_empty() {
        return Err(RemoteError::EmptyToken(path.to_path_buf()));
    }
    Ok(token)
}

/// Whether two tokens are equal, in a time that does not depend on where they differ.
pub fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// A fresh random value as `bytes` bytes of hex (the session key of an admitted agent).
pub fn random_hex(bytes: usize) -> String {
    (0..bytes)
        .map(|_| format!("{:02x}", rand::random::<u8>()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_token_file_is_read_trimmed_and_an_empty_one_is_refused() {
        let dir = std::env::temp_dir().join(format!("swarm-token-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t");
        std::fs::write(&p, "  abc123 \nrest\n").unwrap();
        assert_eq!(read(&p).unwrap(), "abc123");
        std::fs::write(&p, "\n").unwrap();
        assert!(matches!(read(&p), Err(RemoteError::EmptyToken(_))));
        assert!(matches!(
            read(&dir.join("missing")),
            Err(RemoteError::ReadToken { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(same("abc", "abc") && !same("abc", "abd") && !same("abc", "abcd"));
        let (a, b) = (random_hex(16), random_hex(16));
        assert_eq!(a.len(), 32);
        assert_ne!(a, b);
    }
}
