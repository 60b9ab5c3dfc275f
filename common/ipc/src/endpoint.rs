//! The zenoh endpoint a bridge listens on and a remote agent connects to:
//! `tcp/HOST:PORT` or `tls/HOST:PORT` (TLS needs its certificates in a
//! `--zenoh-config` file), the two transports built in, checked without zenoh so that a
//! bad `--listen` or `--connect` is bad input found before anything starts.
//! Not for: opening a session on it (see `swarm-remote`).

/// The endpoint `swarm run --listen` takes by default: nothing beyond this machine.
pub const DEFAULT_LISTEN: &str = "tcp/127.0.0.1:7447";

/// Why an endpoint was refused (bad input); each names what is valid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EndpointError {
    /// Neither `tcp/…` nor `tls/…`: the only transports this build carries.
    #[error("{0:?}: only tcp and tls endpoints are built in; give tcp/HOST:PORT (e.g. tcp/127.0.0.1:7447) or tls/HOST:PORT")]
    NotTcp(String),
    /// `tcp/` or `tls/` without `HOST:PORT`.
    #[error("{0:?}: no HOST:PORT after the transport; give tcp/HOST:PORT, e.g. tcp/127.0.0.1:7447 (IPv6: tcp/[::1]:7447)")]
    NoHostPort(String),
    /// The port is not a number in 1..=65535.
    #[error("{0:?}: the port must be a number from 1 to 65535, e.g. tcp/127.0.0.1:7447")]
    BadPort(String),
}

/// A zenoh endpoint: `tcp/HOST:PORT` or `tls/HOST:PORT`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    tls: bool,
    host: String,
    port: u16,
}

impl Endpoint {
    /// Parses `tcp/HOST:PORT` or `tls/HOST:PORT` (HOST an address, `[v6 address]` or
    /// a name).
    pub fn parse(s: &str) -> Result<Endpoint, EndpointError> {
        let (tls, rest) = match (s.strip_prefix("tcp/"), s.strip_prefix("tls/")) {
            (Some(rest), _) => (false, rest),
            (_, Some(rest)) => (true, rest),
            _ => return Err(EndpointError::NotTcp(s.to_string())),
        };
        let Some((host, port)) = rest.rsplit_once(':') else {
            return Err(EndpointError::NoHostPort(s.to_string()));
        };
        if host.is_empty() || host == "[]" || host.contains('/') {
            return Err(EndpointError::NoHostPort(s.to_string()));
        }
        match port.parse::<u16>() {
            Ok(port) if port > 0 => Ok(Endpoint {
                tls,
                host: host.to_string(),
                port,
            }),
            _ => Err(EndpointError::BadPort(s.to_string())),
        }
    }

    /// The port.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Whether its traffic is encrypted (`tls/`).
    pub fn is_tls(&self) -> bool {
        self.tls
    }

    /// Whether only this machine can reach it (127.0.0.0/8, `[::1]`, `localhost`).
    pub fn is_loopback(&self) -> bool {
        self.host == "localhost"
            || self.host == "[::1]"
            || self
                .host
                .parse::<std::net::Ipv4Addr>()
                .is_ok_and(|a| a.is_loopback())
    }
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let transport = if self.tls { "tls" } else { "tcp" };
        write!(f, "{transport}/{}:{}", self.host, self.port)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_are_tcp_host_port_and_each_mistake_is_named() {
        let e = Endpoint::parse(DEFAULT_LISTEN).unwrap();
        assert_eq!((e.to_string().as_str(), e.port()), (DEFAULT_LISTEN, 7447));
        assert!(e.is_loopback());
        assert!(Endpoint::parse("tcp/[::1]:9").unwrap().is_loopback());
        assert!(Endpoint::parse("tcp/localhost:9").unwrap().is_loopback());
        assert!(!Endpoint::parse("tcp/0.0.0.0:7447").unwrap().is_loopback());
        assert!(!Endpoint::parse("tcp/board.local:7447")
            .unwrap()
            .is_loopback());
        let tls = Endpoint::parse("tls/board.local:7447").unwrap();
        assert!(tls.is_tls() && !tls.is_loopback());
        assert_eq!(tls.to_string(), "tls/board.local:7447");
        assert!(!e.is_tls());
        for (bad, kind) in [
            ("udp/127.0.0.1:7447", "only tcp and tls"),
            ("127.0.0.1:7447", "only tcp"),
            ("quic/127.0.0.1:7447", "only tcp and tls"),
            ("tls/127.0.0.1", "no HOST:PORT"),
            ("tcp/127.0.0.1", "no HOST:PORT"),
            ("tcp/:7447", "no HOST:PORT"),
            ("tcp/127.0.0.1:0", "the port must be"),
            ("tcp/127.0.0.1:70000", "the port must be"),
            ("tcp/127.0.0.1:x", "the port must be"),
        ] {
            let msg = Endpoint::parse(bad).unwrap_err().to_string();
            assert!(msg.contains(kind) && msg.contains("tcp/"), "{bad}: {msg}");
        }
    }
}
