//! `soda view DIR`: a finished experiment folder served the same way: its figures, its
//! learning curves (from `episodes.csv`) and its summary. Only the folder's own top-level files
//! of the kinds below are served, each by its name as listed.

use crate::WebError;
use axum::Router;
use axum::extract::{Path as UrlPath, State};
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// The content type of a file the folder page may show, by its extension; `None`: not served.
pub(crate) fn content_type(name: &str) -> Option<&'static str> {
    let ext = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase())?;
    Some(match ext.as_str() {
        "svg" => "image/svg+xml",
        "png" => "image/png",
        "csv" => "text/csv; charset=utf-8",
        "md" => "text/markdown; charset=utf-8",
        "json" => "application/json",
        _ => return None,
    })
}

/// The files of `dir` the page may show, sorted by name.
pub fn listing(dir: &Path) -> Result<Vec<String>, WebError> {
    let mut names = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|source| WebError::Folder { dir: dir.to_owned(), source })?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if e.file_type().is_ok_and(|t| t.is_file()) && !name.starts_with('.') && content_type(&name).is_some() {
            names.push(name);
        }
    }
    names.sort();
    Ok(names)
}

#[derive(Clone)]
struct Folder {
    dir: Arc<PathBuf>,
}

/// Serves the page of experiment folder `dir` on `addr` until `quit` is set; unless `public`,
/// only to a loopback host name ([`crate::host`]).
pub fn serve(
    dir: &Path,
    addr: SocketAddr,
    public: bool,
    quit: &'static AtomicBool,
    on_listen: impl FnOnce(SocketAddr),
) -> Result<(), WebError> {
    listing(dir)?;
    let app = Router::new()
        .route("/", get(|| async { Html(include_str!("../static/view.html")) }))
        .route(
            "/view.js",
            get(|| async { ([(header::CONTENT_TYPE, "text/javascript")], include_str!("../static/view.js")) }),
        )
        .route("/canvas.js", get(crate::canvas_js))
        .route("/api/files", get(files))
        .route("/api/summary", get(summary))
        .route("/files/{name}", get(file))
        .with_state(Folder { dir: Arc::new(dir.to_owned()) });
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build()?;
    let listener =
        rt.block_on(tokio::net::TcpListener::bind(addr)).map_err(|source| WebError::Bind { addr, source })?;
    let at = listener.local_addr()?;
    let app = crate::host::guarded(app, crate::host::Hosts::new(public, at));
    on_listen(at);
    rt.block_on(async move { axum::serve(listener, app).with_graceful_shutdown(crate::until(quit)).await })?;
    Ok(())
}

async fn files(State(f): State<Folder>) -> Response {
    match listing(&f.dir) {
        Ok(names) => axum::Json(serde_json::json!({ "dir": *f.dir, "files": names })).into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response(),
    }
}

/// `summary.md` rendered as HTML (tables included); raw HTML in it is shown as text, since a
/// folder may come from anyone.
pub(crate) fn summary_html(markdown: &str) -> String {
    use pulldown_cmark::{Event, Options, Parser};
    let events = Parser::new_ext(markdown, Options::ENABLE_TABLES | Options::ENABLE_STRIKETHROUGH).map(|e| match e {
        Event::Html(t) | Event::InlineHtml(t) => Event::Text(t),
        e => e,
    });
    let mut html = String::with_capacity(markdown.len() * 3 / 2);
    pulldown_cmark::html::push_html(&mut html, events);
    html
}

async fn summary(State(f): State<Folder>) -> Response {
    let listed = listing(&f.dir).is_ok_and(|l| l.iter().any(|n| n == "summary.md"));
    if !listed {
        return (StatusCode::NOT_FOUND, "no summary.md in this folder").into_response();
    }
    match std::fs::read_to_string(f.dir.join("summary.md")) {
        Ok(md) => (
            [(header::CONTENT_TYPE, "text/html; charset=utf-8"), (header::CACHE_CONTROL, "no-store")],
            summary_html(&md),
        )
            .into_response(),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response(),
    }
}

async fn file(State(f): State<Folder>, UrlPath(name): UrlPath<String>) -> Response {
    // Only a listed name: no other folder, no hidden or other kind of file.
    let listed = listing(&f.dir).is_ok_and(|l| l.contains(&name));
    match (listed, content_type(&name)) {
        (true, Some(ct)) => match std::fs::read(f.dir.join(&name)) {
            Ok(bytes) => ([(header::CONTENT_TYPE, ct), (header::CACHE_CONTROL, "no-store")], bytes).into_response(),
            Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()).into_response(),
        },
        _ => (StatusCode::NOT_FOUND, format!("{name}: not a file of this folder's page")).into_response(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_figures_tables_and_notes_are_listed() {
        let d = std::env::temp_dir().join(format!("soda-web-folder-{}", std::process::id()));
        std::fs::create_dir_all(d.join("gng")).unwrap();
        for n in ["fig6.svg", "fig6.png", "episodes.csv", "summary.md", "manifest.json", "x.gng", ".tmp.csv"] {
            std::fs::write(d.join(n), "x").unwrap();
        }
        let l = listing(&d).unwrap();
        assert_eq!(l, ["episodes.csv", "fig6.png", "fig6.svg", "manifest.json", "summary.md"]);
        assert_eq!(content_type("a.SVG"), Some("image/svg+xml"));
        assert_eq!(content_type("a.gng"), None);
        std::fs::remove_dir_all(&d).unwrap();
        assert!(listing(&d).unwrap_err().to_string().contains("cannot read"));
    }

    #[test]
    fn a_summary_becomes_html_with_its_tables_and_no_raw_html() {
        let md = "# tmaze\n\n| agent | steps |\n|---|---:|\n| options | 2046 ± 639 |\n\n**bold** <script>x</script>\n";
        let h = summary_html(md);
        assert!(h.contains("<h1>tmaze</h1>"), "{h}");
        assert!(h.contains("<table>") && h.contains("<th>agent</th>") && h.contains("<td>options</td>"), "{h}");
        assert!(h.contains("<td style=\"text-align: right\">2046 ± 639</td>"), "{h}");
        assert!(h.contains("<strong>bold</strong>"), "{h}");
        assert!(!h.contains("<script>") && h.contains("&lt;script&gt;"), "{h}");
    }
}
