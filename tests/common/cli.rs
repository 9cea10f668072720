//! Helpers of the CLI tests: the `soda` binary in a folder, its output, small inputs.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

pub fn soda(dir: &Path) -> Command {
    let mut c = Command::cargo_bin("soda").unwrap();
    c.current_dir(dir);
    c
}

/// The names in `dir`, sorted (hidden temporary files included).
pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// `a` then `b`.
pub fn with<'a>(a: &[&'a str], b: &[&'a str]) -> Vec<&'a str> {
    [a, b].concat()
}

/// The help paragraph of `flag`: from it to the next flag.
pub fn flag_help<'h>(help: &'h str, flag: &str) -> &'h str {
    let start = help.find(&format!("  {flag} ")).unwrap_or_else(|| panic!("{flag} not in:\n{help}"));
    let rest = &help[start + 2..];
    let end = rest.find("\n  -").map_or(rest.len(), |e| e + 1);
    &rest[..end]
}

pub fn stderr_of(a: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&a.get_output().stderr).into_owned()
}

pub fn stdout_of(a: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&a.get_output().stdout).into_owned()
}

/// A binary PGM of `w × h` pixels.
pub fn write_pgm(path: &Path, w: usize, h: usize, px: impl Fn(usize, usize) -> u8) {
    let mut bytes = format!("P5\n{w} {h}\n255\n").into_bytes();
    for r in 0..h {
        for c in 0..w {
            bytes.push(px(c, r));
        }
    }
    std::fs::write(path, bytes).unwrap();
}

/// A bare map_server grid: a 4 m × 3 m room (0.1 m cells, a black border), no start, no goal.
pub fn bare_grid(dir: &Path) -> PathBuf {
    write_pgm(&dir.join("room.pgm"), 40, 30, |c, r| if c == 0 || r == 0 || c == 39 || r == 29 { 0 } else { 255 });
    let p = dir.join("room.yaml");
    std::fs::write(
        &p,
        "image: room.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    p
}

/// A CSV of `n` points of the unit square, with a header.
pub fn square_csv(dir: &Path, n: usize) -> PathBuf {
    let mut text = String::from("x,y\n");
    for i in 0..n {
        text += &format!("{},{}\n", (i * 7 % 13) as f32 / 13.0, (i * 5 % 11) as f32 / 11.0);
    }
    let p = dir.join("sq.csv");
    std::fs::write(&p, text).unwrap();
    p
}

/// Fits a small 2-D model in `dir` as `name` with `extra` flags; returns its bytes.
pub fn fit(dir: &Path, name: &str, extra: &[&str]) -> Vec<u8> {
    square_csv(dir, 60);
    soda(dir)
        .args(["gng", "fit", "--input", "sq.csv", "--header", "--out", name, "--epochs", "3"])
        .args(extra)
        .assert()
        .success();
    std::fs::read(dir.join(name)).unwrap()
}
