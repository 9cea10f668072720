//! What the commands that write files or print errors share: pictures are written whole or not
//! at all, their formats are checked by name first, and an error is one line whose causes each
//! appear once.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

/// Fails unless `out` ends in one of `exts` (lower case), naming `flag`.
pub(crate) fn picture_format(out: &Path, exts: &[&str], flag: &str) -> Result<String> {
    let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if !exts.contains(&ext.as_str()) {
        let want: Vec<String> = exts.iter().map(|e| format!(".{e}")).collect();
        bail!(
            "{flag} {}: {}; fix: end the file name in {}",
            out.display(),
            if ext.is_empty() {
                "the file name has no extension".to_owned()
            } else {
                format!("cannot write .{ext} pictures")
            },
            want.join(" or ")
        );
    }
    Ok(ext)
}

/// Writes a file through a temporary file in the same folder, renamed to `out` once `write`
/// succeeds: a failed write leaves neither. The temporary name keeps `out`'s extension (plotters
/// picks the image format by it).
pub(crate) fn write_whole(out: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let Some(name) = out.file_name().and_then(|n| n.to_str()) else {
        bail!("{}: not a file name; fix: name the file to write", out.display());
    };
    if out.is_dir() {
        bail!("{} is a folder; fix: name a file inside it", out.display());
    }
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create folder {}", dir.display()))?;
    let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("tmp");
    let tmp = dir.join(format!(".{name}.{}.tmp.{ext}", std::process::id()));
    let done = write(&tmp)
        .and_then(|()| std::fs::rename(&tmp, out).with_context(|| format!("cannot write {}", out.display())));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// The error as one message whose causes each appear once ([`soda_shared::error::one_line`]).
pub fn one_line(e: anyhow::Error) -> anyhow::Error {
    anyhow::anyhow!(soda_shared::error::one_line(e.as_ref()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("w.svg");
        let e = write_whole(&out, |tmp| {
            std::fs::write(tmp, "<svg")?;
            bail!("drawing failed")
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "drawing failed");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "neither the picture nor its temporary file");
        let e = write_whole(dir.path(), |_| Ok(())).unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
    }

    #[test]
    fn causes_already_in_the_message_are_not_repeated() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file");
        #[derive(Debug, thiserror::Error)]
        #[error("cannot read m.toml: {source}")]
        struct Read {
            source: std::io::Error,
        }
        let e = anyhow::Error::new(Read { source: io }).context("--map m.toml");
        assert_eq!(format!("{:#}", one_line(e)), "--map m.toml: cannot read m.toml: No such file");
        let e = anyhow::anyhow!("inner").context("outer");
        assert_eq!(format!("{:#}", one_line(e)), "outer: inner");
    }

    #[test]
    fn picture_formats_are_checked_by_name() {
        assert_eq!(picture_format(Path::new("a/B.SVG"), &["svg"], "--svg").unwrap(), "svg");
        let e = picture_format(Path::new("r.png"), &["svg"], "--svg").unwrap_err().to_string();
        assert_eq!(e, "--svg r.png: cannot write .png pictures; fix: end the file name in .svg");
        let e = picture_format(Path::new("w"), &["svg", "png"], "--out").unwrap_err().to_string();
        assert!(e.contains("no extension") && e.contains(".svg or .png"), "{e}");
    }
}
