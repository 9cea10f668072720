//! The Host-header check both servers share. A page on loopback is still reachable from any web
//! site a browser opens: its name can be made to resolve to 127.0.0.1 (DNS rebinding), and the
//! browser then sends that name as the Host. So a loopback server answers only to loopback names;
//! with `--public` it answers to any.

use axum::Router;
use axum::extract::{Request, State};
use axum::http::{StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::net::{IpAddr, SocketAddr};

/// Which Host headers a server answers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hosts {
    /// Only loopback names; `at` is where it listens, for the refusal's advice.
    Loopback { at: SocketAddr },
    /// Any (`--public`).
    Any,
}

impl Hosts {
    pub fn new(public: bool, at: SocketAddr) -> Self {
        if public { Self::Any } else { Self::Loopback { at } }
    }
}

/// Whether `host` (a Host header: a name or IP, with or without `:port`) names this machine's
/// loopback: `localhost`, `127.0.0.1` (any of 127/8), `[::1]`.
pub(crate) fn is_loopback_host(host: &str) -> bool {
    let name = if let Some(rest) = host.strip_prefix('[') {
        // [v6] or [v6]:port
        match rest.split_once(']') {
            Some((v6, tail)) if tail.is_empty() || tail.starts_with(':') => v6,
            _ => return false,
        }
    } else {
        match host.rsplit_once(':') {
            Some((n, port)) if port.bytes().all(|b| b.is_ascii_digit()) => n,
            Some(_) => return false,
            None => host,
        }
    };
    name.eq_ignore_ascii_case("localhost") || name.parse::<IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// The one-line refusal of a request whose Host is `host`, or `None` if it is answered.
pub fn refusal(hosts: Hosts, host: Option<&str>) -> Option<String> {
    let Hosts::Loopback { at } = hosts else { return None };
    match host {
        Some(h) if is_loopback_host(h) => None,
        _ => Some(format!(
            "refused: Host {} is not a loopback name and this server listens on loopback only; fix: open http://{at}/ (or localhost), or restart soda with --public to answer any host name\n",
            host.map_or("(none)".into(), |h| format!("`{h}`"))
        )),
    }
}

/// `router` with every request's Host checked first.
pub(crate) fn guarded(router: Router, hosts: Hosts) -> Router {
    router.layer(axum::middleware::from_fn_with_state(hosts, check))
}

async fn check(State(hosts): State<Hosts>, req: Request, next: Next) -> Response {
    // HTTP/1.1 puts it in the Host header; an absolute-form request line carries it in the URI.
    let host = req.headers().get(header::HOST).and_then(|h| h.to_str().ok()).or_else(|| req.uri().host());
    match refusal(hosts, host) {
        None => next.run(req).await,
        Some(why) => {
            (StatusCode::FORBIDDEN, [(header::CONTENT_TYPE, "text/plain; charset=utf-8")], why).into_response()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_names_with_or_without_a_port() {
        for h in ["localhost", "LocalHost:8080", "127.0.0.1", "127.0.0.1:43121", "127.1.2.3:80", "[::1]", "[::1]:8080"]
        {
            assert!(is_loopback_host(h), "{h}");
        }
        for h in [
            "evil.example",
            "evil.example:8080",
            "localhost.evil.example",
            "10.0.0.1:8080",
            "0.0.0.0",
            "[::2]:80",
            "[::1]x",
            "::1",
            "127.0.0.1:80x",
            "",
        ] {
            assert!(!is_loopback_host(h), "{h}");
        }
    }

    #[test]
    fn a_loopback_server_refuses_other_names_and_says_what_to_do() {
        let lo = Hosts::new(false, "127.0.0.1:8123".parse().unwrap());
        assert_eq!(refusal(lo, Some("127.0.0.1:8123")), None);
        let why = refusal(lo, Some("rebind.example:8123")).unwrap();
        assert!(why.contains("`rebind.example:8123`") && why.contains("http://127.0.0.1:8123/"), "{why}");
        assert!(why.contains("--public") && why.ends_with('\n') && why.lines().count() == 1, "{why}");
        assert!(refusal(lo, None).unwrap().contains("(none)"));
        let v6 = refusal(Hosts::new(false, "[::1]:8123".parse().unwrap()), Some("rebind.example")).unwrap();
        assert!(v6.contains("http://[::1]:8123/"), "{v6}");
        let any = Hosts::new(true, "127.0.0.1:8123".parse().unwrap());
        assert_eq!(refusal(any, Some("rebind.example")), None);
        assert_eq!(refusal(any, None), None);
    }
}
